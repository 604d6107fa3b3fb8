#pragma once
/// @file
/// The result of the pipeline: convex regions of certified free space along the trajectory, and
/// which of them overlap.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/geometry/ellipsoid.h"
#include "navspace/geometry/polytope.h"
#include "navspace/inflation/iris.h"
#include "navspace/structure/vertical.h"

namespace navspace {

/// One convex region grown from one seed.
struct Region {
  int id = 0;
  /// Seed point on the trajectory; always inside `polytope`.
  Vec3 seed = Vec3::Zero();
  /// Arc length of the seed along the trajectory, map units.
  double path_length = 0.0;
  /// {x | A x <= b}, rows unit length, including the bounding-box faces.
  Polytope polytope;
  /// Maximum-volume ellipsoid inscribed in `polytope`.
  Ellipsoid ellipsoid;
  /// Vertices of `polytope` and its boundary as triangles (indices into `vertices`, outward
  /// counter-clockwise).
  Points vertices;
  std::vector<std::array<int, 3>> triangles;
  RegionStatus status = RegionStatus::kConverged;
  int iterations = 0;
  /// Obstacle points the inflation used (k nearest plus any added by certify-and-repair).
  int obstacle_points = 0;
  /// True where the segment to the next seed was kept inside this region.
  bool contains_next_seed = false;
  Certificate certificate;
  /// Wall time to grow and certify this region, seconds.
  double time_s = 0.0;
};

/// Certified regions, their adjacency and the obstacles they are certified against.
struct FreeSpaceMap {
  std::vector<Region> regions;
  /// Pairs (i, j), i < j, of regions with non-empty intersection.
  std::vector<std::pair<int, int>> adjacency;
  /// The kept map points: every region is certified against all of them.
  Points obstacles;
  /// Under the occupied policy, the frontier of unknown space as vertical walls from floor to
  /// ceiling on the edges between seen and unseen columns: regions are certified against these
  /// too (each whole segment).
  Segments frontier_walls;
  /// The driven trajectory, orientations in the camera convention (x right, y down, z forward)
  /// whatever body frame the input used (BuildReport::body_frame says which).
  Trajectory trajectory;
  /// The margin every kept point keeps outside every face, map units.
  double margin = 0.0;
  /// Up in the map frame (unit length), as the build estimated it or was given it
  /// (BuildReport::vertical.up_source says which): what top views, height bands and exports
  /// look along. Never assumed to be z: KITTI and ORB-SLAM maps have y down.
  Vec3 up = Vec3::UnitZ();
  /// Under the occupied policy, the floor and ceiling (global and per tile, heights along `up`)
  /// that bound the regions, with `vertical->up == up`; nullopt under the free policy.
  std::optional<VerticalEstimate> vertical;
};

}  // namespace navspace
