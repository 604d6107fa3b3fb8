#pragma once
/// @file
/// A map's evidence as an OctoMap (.bt), so OctoMap and MoveIt users can load it in their tools
/// (octovis, MoveIt's occupancy map monitor): voxels inside the certified regions free, voxels
/// holding a kept point occupied, everything else unknown.

#include <cstddef>
#include <optional>
#include <string>

#include "navspace/pipeline/free_space_map.h"

namespace navspace::fcl {

struct FreeSpaceOctoMapOptions {
  /// Leaf size, map units; nullopt: auto (AutoExportResolution, output/export.h).
  std::optional<double> resolution;
  /// At most this many voxels in the regions' bounding box, [1, 1e9]: an OptionError beyond.
  long max_voxels = 50000000;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

struct FreeSpaceOctoMapReport {
  double resolution = 0.0;
  /// Leaves set free (the whole voxel inside a region: its centre in the regions eroded by half
  /// the voxel's diagonal) and occupied (a kept point in it; wins over free), before pruning.
  std::size_t free_voxels = 0;
  std::size_t occupied_voxels = 0;
  /// Leaves after pruning (what the file holds).
  std::size_t leaves = 0;
};

/// Writes the OctoMap binary file (.bt, octomap::OcTree::writeBinary) atomically.
/// @throws InputError for a map without regions, OptionError for invalid options, OutputError
///         where the file cannot be written.
FreeSpaceOctoMapReport WriteFreeSpaceOctoMap(const FreeSpaceMap& map, const std::string& path,
                                             const FreeSpaceOctoMapOptions& options = {});

}  // namespace navspace::fcl
