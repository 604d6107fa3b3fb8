#pragma once
/// @file
/// A map's free space in the formats navigation stacks and viewers load (`navspace export`):
/// - a 2-D occupancy grid in the ROS map_server format (PGM + YAML), which Nav2 and move_base
///   read as it is;
/// - every region's mesh as its own object (Wavefront OBJ with a material per region, or one PLY
///   per region);
/// - the region-adjacency graph as JSON (nodes, edges with the point deep in each overlap).
/// The OctoMap (.bt) export is in navspace::fcl (fcl/octomap_export.h), which links OctoMap.
///
/// Frames and units: map units. A grid looks along the map's up (FreeSpaceMap::up, never assumed
/// to be z): its frame has z = up and x the map's x (or y, where up is near x) made
/// perpendicular to up; where up is the map's z the grid frame is the map frame.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/pipeline/free_space_map.h"

namespace navspace {

class RegionGraph;

struct OccupancyGridOptions {
  /// Radius of the robot (a sphere), map units, >= 0. A free cell holds the robot anywhere on
  /// it within the height band.
  double robot_radius = 0.0;
  /// Cell side, map units; nullopt: auto (AutoExportResolution: the narrowest regions span about
  /// 16 cells).
  std::optional<double> resolution;
  /// The height band (along up, h = up . x, map units) the robot's centre moves in; nullopt:
  /// the trajectory's heights (its 5th to 95th percentile: the robot's height above the floor
  /// as it drove), the regions' seeds' where the map has no trajectory.
  std::optional<double> band_min, band_max;
  /// Heights of the kept points that mark cells occupied; nullopt: from halfway between the
  /// floor and the band (a robot stands on the floor: floor points are no obstacles, wall points
  /// are) to as far above the band, or the robot radius above it where that is more. The floor
  /// is the map's estimate (occupied policy), else the 2nd percentile of the kept points'
  /// heights.
  std::optional<double> obstacle_min, obstacle_max;
  /// At most this many cells, [1, 1e9]: an OptionError naming the grid's size beyond it.
  long max_cells = 100000000;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

/// ROS nav_msgs/OccupancyGrid semantics: cells row by row from the lower-left one (grid x, then
/// grid y), 0 free, 100 occupied, -1 unknown.
/// - free: the cell's whole footprint, at every height of the band, is the centre of a robot
///   sphere inside one certified region: the vertical segment over the cell's centre lies in the
///   regions eroded by robot_radius + the cell's half diagonal (exact segment cover).
/// - occupied: a kept point lies in the cell with its height in [obstacle_min, obstacle_max]
///   (it wins over free).
/// - unknown: the rest, space no region certifies and no point marks.
struct OccupancyGrid {
  static constexpr std::int8_t kFree = 0, kOccupied = 100, kUnknown = -1;
  int width = 0, height = 0;
  double resolution = 0.0;
  /// Rows are the grid frame's x, y and z (= up) axes in the map frame: grid coordinates of a
  /// map point are rotation * x.
  Mat3 rotation = Mat3::Identity();
  /// Grid x, y of the lower-left corner of cell (0, 0): map_server's `origin`.
  double origin_x = 0.0, origin_y = 0.0;
  /// The band the cells answer for, heights along up.
  double band_min = 0.0, band_max = 0.0;
  /// The heights of the points that mark cells occupied.
  double obstacle_min = 0.0, obstacle_max = 0.0;
  double robot_radius = 0.0;
  std::vector<std::int8_t> cells;
  int free_cells = 0, occupied_cells = 0;

  std::int8_t at(int col, int row) const { return cells[static_cast<size_t>(row) * width + col]; }
  /// Map-frame point at the centre of cell (col, row), at height h along up.
  Vec3 CellCentre(int col, int row, double h) const;
  /// The cell holding the map-frame point x (its height ignored); false outside the grid.
  bool CellOf(const Vec3& x, int* col, int* row) const;
};

/// The auto cell of the exports: an eighth of the median smallest semi-axis of the regions'
/// inscribed ellipsoids. @throws InputError for a map without regions.
double AutoExportResolution(const FreeSpaceMap& map);

/// @throws OptionError on invalid options (or a grid beyond max_cells); InputError for a map
/// without regions.
OccupancyGrid ComputeOccupancyGrid(const FreeSpaceMap& map,
                                   const OccupancyGridOptions& options = {});

/// Writes NAME.pgm (binary P5: free 254, occupied 0, unknown 205, the top row first),
/// NAME.yaml (image, mode trinary, resolution, origin [x, y, 0], negate 0, occupied_thresh
/// 0.65, free_thresh 0.196: map_server's and Nav2's keys) and NAME.json ("navspace.grid/1": the
/// grid frame's rotation, the band, the robot radius, the counts) into `dir`, which must exist.
/// Each file atomically. @returns the names written. @throws OutputError.
std::vector<std::string> WriteOccupancyGrid(const OccupancyGrid& grid, const std::string& dir,
                                            const std::string& name = "map");

/// Every region's mesh as its own object `region_N` (usemtl region_N, from MTL_NAME, coloured as
/// in hulls.ply): Wavefront OBJ text.
std::string RegionsToObj(const FreeSpaceMap& map, const std::string& mtl_name);
/// The materials RegionsToObj refers to (Kd = RegionColour).
std::string RegionsToMtl(const FreeSpaceMap& map);

/// The overlap graph for visualisers, "navspace.graph/1": nodes {id, seed, centre (the
/// ellipsoid's), volume (the ellipsoid's), box [lower, upper] (the vertices'), component,
/// status}, edges {a, b, point, radius, cost} as RegionGraph computed them (on the regions
/// eroded by its index's robot radius), and that radius.
std::string RegionGraphToJson(const FreeSpaceMap& map, const RegionGraph& graph);

}  // namespace navspace
