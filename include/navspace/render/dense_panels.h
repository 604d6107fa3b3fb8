#pragma once
/// @file
/// The paper's four panels as one SVG, each a top view (looking down the map's up, as top_view.h):
/// (a) the raw map points, (b) the regions' outlines over the filtered points, (c) the regulated
/// points, (d) the refined points; (c) and (d) coloured by height, with the points at floor and
/// ceiling height pale underneath (seen from above they would hide the walls).

#include <array>
#include <cstdint>
#include <string>

#include "navspace/pipeline/free_space_map.h"

namespace navspace {

struct DensePanelsOptions {
  /// Width of one panel in pixels.
  int panel_px = 600;
  std::string title;
};

/// The height ramp of the panels (and of refined.ply): f in [0, 1], dark blue to yellow.
std::array<std::uint8_t, 3> HeightRgb(double f);

std::string RenderDensePanelsSvg(const FreeSpaceMap& map, const Points& raw,
                                 const Points& regulated, const Points& refined,
                                 const DensePanelsOptions& options = {});

}  // namespace navspace
