#pragma once
/// @file
/// Top-view pictures (SVG) like the paper's figures: map points, hull outlines, trajectory, seeds.
/// The view looks down the z axis of the map frame onto the x-y plane.

#include <array>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"

namespace navspace {

struct TopViewOptions {
  /// Picture width in pixels; the height follows the data's aspect ratio.
  int width_px = 1000;
  std::string title;
  /// Points outside this percentile box of the raw points are left out of the framing (they are
  /// far outliers that would shrink everything else to a dot). (50, 100].
  double frame_percentile = 99.0;
  /// Optional 2-D line segments drawn in red (e.g. the true walls): x0 y0 x1 y1 each.
  std::vector<std::array<double, 4>> reference_segments;
  /// Optional planned paths (polylines), drawn in purple over everything, with the start as a
  /// ring and the goal as a filled dot.
  std::vector<Points> paths;
};

/// @param raw_points points drawn in grey (e.g. all input points); may be empty.
std::string RenderTopViewSvg(const FreeSpaceMap& map, const Points& raw_points,
                             const TopViewOptions& options = {});

/// Convex hull of 2-D points (x-y of the input), counter-clockwise, no repeated end point.
std::vector<Eigen::Vector2d> ConvexHull2d(const Points& points);

}  // namespace navspace
