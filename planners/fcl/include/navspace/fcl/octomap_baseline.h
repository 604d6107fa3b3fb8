#pragma once
/// @file
/// The usual OctoMap + FCL pipeline (MoveIt's way) built from the same map points navspace
/// keeps, as the baseline navspace's planning is compared with (navspace_planning_benchmark).
///
/// Two variants of what unseen space counts as:
/// - kFree: only the cells holding points are occupied; everything else, seen or not, is free.
///   This is what MoveIt's FCL OcTree collision does with a map of hits.
/// - kOccupied: free space is carved by rays from the poses to the points they saw
///   (octomap::OcTree::insertPointCloud per pose, clipped at max_range), and every cell within
///   `bounds` that no ray made free counts as occupied.
/// A sphere robot is checked against the resulting occupied cells with fcl::OcTree. Queries are
/// const and thread safe.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "navspace/core/types.h"

namespace navspace::fcl {

struct OctoMapBaselineOptions {
  enum class Unknown { kFree, kOccupied };
  Unknown unknown = Unknown::kFree;
  /// Leaf size, map units.
  double resolution = 0.1;
  /// kOccupied: rays longer than this are cut there (the end is not marked occupied), map
  /// units; 0 for no limit.
  double max_range = 0.0;
  /// kOccupied: the box in which unseen cells are occupied (the planning bounds). Required
  /// there, and at most 5e7 cells of `resolution` (an OptionError beyond).
  Eigen::AlignedBox3d bounds;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

struct OctoMapBaselineStats {
  std::size_t rays = 0;            ///< rays cast (kOccupied)
  std::size_t occupied_cells = 0;  ///< occupied leaves the robot is checked against
  std::size_t free_cells = 0;      ///< leaves known free (kOccupied, before the complement)
  double build_s = 0.0;            ///< wall time to build the trees
};

class OctoMapBaseline {
 public:
  /// `observations` (pose, point) give each pose the points its rays go to (kOccupied); where
  /// they are empty, every point within max_range of a pose is taken as seen from it (max_range
  /// must then be set). @throws InputError on empty or non-finite points, observations that
  /// name missing poses or points; OptionError on invalid options.
  OctoMapBaseline(const Points& points, const Trajectory& poses,
                  const std::vector<Observation>& observations,
                  const OctoMapBaselineOptions& options);
  ~OctoMapBaseline();
  OctoMapBaseline(const OctoMapBaseline&) = delete;
  OctoMapBaseline& operator=(const OctoMapBaseline&) = delete;

  /// True iff a sphere of `radius` at `centre` touches no occupied cell (fcl::collide).
  bool SphereFree(const Vec3& centre, double radius) const;
  /// The occupancy tree checked against, as OctoMap's binary .bt (octovis reads it).
  /// @throws OutputError if it cannot be written.
  void WriteBinary(const std::string& path) const;

  const OctoMapBaselineOptions& options() const { return options_; }
  const OctoMapBaselineStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  OctoMapBaselineOptions options_;
  OctoMapBaselineStats stats_;
};

}  // namespace navspace::fcl
