#pragma once
/// @file
/// The result of the pipeline: convex regions of certified free space along the trajectory.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/geometry/ellipsoid.h"
#include "navspace/geometry/polytope.h"

namespace navspace {

/// How the growth of one region ended.
enum class RegionStatus {
  kConverged,       ///< Volume growth fell below the threshold.
  kIterationLimit,  ///< Stopped at max_iterations; the region is still valid and certified.
  kSeedBlocked,     ///< A kept point lies within `margin` of the seed: no region can hold the seed.
};
const char* ToString(RegionStatus status);

/// Result of checking one region against every kept point (and, later, other obstacles).
struct Certificate {
  /// Kept points checked (all those in the region's bounding box; the others are outside it).
  int points_checked = 0;
  /// Obstacle segments checked (the frontier walls of unknown space that can reach the region).
  int segments_checked = 0;
  /// Points inside the region grown by (margin - tolerance), and segments meeting it: each one
  /// is a bug, never silent.
  int violations = 0;
  /// min over checked points of max_i (a_i . p - b_i): the distance by which the nearest point
  /// stays outside a face plane. At least `margin - tolerance` when certified.
  double min_point_clearance = 0.0;
  bool certified() const { return violations == 0; }
};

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
};

}  // namespace navspace
