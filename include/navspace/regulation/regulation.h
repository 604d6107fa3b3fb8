#pragma once
/// @file
/// Point cloud regulation and refinement (the paper's second half): the noisy map points are
/// regulated onto the hull surfaces, then refined into a dense, smooth cloud.
///
/// Regulation (ours):
///   1. Projection: each region's seed sees its nearest kept points along visibility lines (seed
///      to point); each point is moved to where its line leaves the region, a point of the hull
///      surface, so the regulated cloud keeps the density of the map points.
///   2. Culling: a projected point whose visibility line from another region's seed lies fully
///      inside that region sits in the overlap of the two and is removed. A region's seed is
///      inside it, so by convexity that line lies inside exactly when the point does: culling
///      keeps the points that lie on the outer surface of the union of regions.
///   3. Support: a projection onto a face that rests on none of the seed's nearest points of a
///      surface (the seed box, the frontier of unseen space, a floor or ceiling limit, a face
///      resting on an isolated point: one without four others within 2 x `max_shift`) is dropped
///      where it moved its point farther than `max_shift`: such a face is no surface of the map.
///      Without this, maps whose seen-free space stops short of the walls (plain clouds with
///      inferred viewers) put part of the dense cloud on those frontiers, inside the free space.
///      Faces that rest on a point take every projection, however thick the noise behind them.
/// Refinement (PCL, as the paper does): voxel grid down-sampling, greedy projection
/// triangulation, interpolation on the mesh edges, moving least squares smoothing. Each step has
/// its options and can be switched off.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"

namespace navspace {

struct RegulationOptions {
  /// Nearest kept points per seed that are projected onto its region, [1, 1e6].
  int k_nearest = 300;
  /// A projected point is culled where it lies deeper than this inside another region
  /// (map units, >= 0); points within it of another region's boundary lie on the union's
  /// surface and are kept.
  double surface_tolerance = 1e-9;
  /// A projection onto a face that rests on no point, moving its point farther than this (map
  /// units, > 0), is dropped. nullopt: auto, the median distance from a kept point to its 4th
  /// nearest neighbour (how close together the points of a surface lie). Infinity keeps every
  /// projection.
  std::optional<double> max_shift;
  void Validate() const;
};

struct RegulatedCloud {
  Points points;
  /// Region whose surface each point lies on, and the kept point it was projected from.
  std::vector<int> region;
  std::vector<int> source;
  /// Outward unit normal of the face each point lies on.
  Points normals;
  int projected = 0;
  int culled = 0;
  /// Projections dropped for moving their point farther than `max_shift` onto a face resting on
  /// no point, and the value used.
  int unsupported = 0;
  double max_shift = 0.0;
};

/// Projection and culling over every region of `map` (against map.obstacles).
RegulatedCloud RegulatePoints(const FreeSpaceMap& map, const RegulationOptions& options = {});

struct RefinementOptions {
  /// Voxel grid down-sampling (pcl::VoxelGrid): leaf side, map units; nullopt: auto, the
  /// median distance from a regulated point to its 4th nearest neighbour (copies at one place
  /// counted once). Off: skipped (the auto lengths below still follow that leaf).
  bool voxel_grid = true;
  std::optional<double> leaf_size;
  /// Greedy projection triangulation (pcl::GreedyProjectionTriangulation): neighbourhood radius
  /// (nullopt: 3 x leaf), mu, nearest neighbours. The normals are the hull faces' own.
  bool triangulate = true;
  std::optional<double> search_radius;
  double mu = 2.5;
  int max_nearest_neighbors = 100;
  /// Interpolation: new points along each mesh edge, spaced at most this (nullopt: leaf / 2).
  /// Needs the triangulation.
  bool interpolate = true;
  std::optional<double> edge_spacing;
  /// Moving least squares smoothing (pcl::MovingLeastSquares): search radius (nullopt: 2 x leaf)
  /// and polynomial order.
  bool smooth = true;
  std::optional<double> mls_radius;
  int polynomial_order = 2;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

struct RefinementStepTimes {
  double voxel_grid_s = 0.0, triangulate_s = 0.0, interpolate_s = 0.0, smooth_s = 0.0;
};

struct RefinedCloud {
  Points points;
  /// The triangle mesh (indices into mesh_vertices), empty if triangulation was off.
  Points mesh_vertices;
  std::vector<std::array<int, 3>> triangles;
  /// The lengths the auto options resolved to.
  double leaf_size = 0.0, search_radius = 0.0, edge_spacing = 0.0, mls_radius = 0.0;
  int after_voxel_grid = 0, after_interpolation = 0;
  RefinementStepTimes times;
};

/// Bounds on the work lengths can ask for (RefinePoints throws OptionError beyond them): points
/// added on the mesh edges, and the mean number of points within the smoothing radius (measured
/// on a sample before smoothing; the default radius holds tens).
inline constexpr double kMaxRefinedPoints = 1e7;
inline constexpr double kMaxMlsNeighbours = 2000;

/// Refines a regulated cloud (positions and their face normals). Empty input gives empty output.
RefinedCloud RefinePoints(const RegulatedCloud& regulated, const RefinementOptions& options = {});

}  // namespace navspace
