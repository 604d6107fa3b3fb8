#pragma once
/// @file
/// Filters that decide which map points are obstacles ("kept"). Each reports what it removed.
///  1. Statistical outlier removal (PCL): a point whose mean distance to its `sor_mean_k`
///     neighbours exceeds the cloud's mean by `sor_stddev_mul` standard deviations is noise.
///  2. Trajectory-aware (the paper): a point far from both its nearest trajectory sample and the
///     centroid of the points around that sample is noise.
///  3. Clearance: a point closer to the driven path than `swept_radius` cannot be an obstacle,
///     the robot was there.

#include <optional>
#include <string>
#include <vector>

#include "navspace/core/map_scale.h"
#include "navspace/core/types.h"

namespace navspace {

struct FilterOptions {
  bool statistical_outlier_removal = true;
  /// Neighbours for the statistical filter. [1, 1000].
  int sor_mean_k = 20;
  /// Standard deviations above the mean neighbour distance that make a point an outlier. > 0.
  double sor_stddev_mul = 2.0;

  bool trajectory_filter = true;
  /// Distance beyond which a point is far from the path sample and from the centroid (map units).
  /// nullopt: auto, 3 x MapScale::spread (so only evident outliers go).
  std::optional<double> trajectory_distance;
  /// Points around each trajectory sample that make up its centroid. [1, 10000].
  int trajectory_centroid_k = 50;

  bool clearance_filter = true;
  /// Radius of the body that drove the path (map units): the clearance filter drops points within
  /// it of the path. nullopt: auto, 0.25 x MapScale::local. (Not the planning robot's radius:
  /// that is RegionIndexOptions::robot_radius.)
  std::optional<double> swept_radius;

  void Validate() const;
};

/// What the filters did. Counts refer to the input order of stages: statistical, trajectory,
/// clearance; a point is counted by the first filter that removes it.
struct FilterReport {
  int input_points = 0;
  int removed_non_finite = 0;
  int removed_statistical = 0;
  int removed_trajectory = 0;
  int removed_clearance = 0;
  int kept_points = 0;
  /// The resolved lengths (auto replaced by values), map units.
  double trajectory_distance = 0.0;
  double swept_radius = 0.0;
};

/// `options` with the auto lengths as numbers for a map of `scale`, where the trajectory or the
/// clearance filter is on (both lengths set the path sampling of both): trajectory_distance
/// 3 x MapScale::spread, swept_radius 0.25 x MapScale::local. Given lengths stay; with both
/// filters off they stay nullopt.
FilterOptions ResolveFilterOptions(const FilterOptions& options, const MapScale& scale);

/// Filters `points` and returns the indices of the kept points, in input order. Auto lengths are
/// resolved as ResolveFilterOptions does.
/// @param scale the map's length scales (for auto lengths), both > 0.
/// @param num_threads threads for the per-point queries (0: every core the process may use);
///        the result does not depend on it.
/// @throws InputError if the trajectory is empty.
std::vector<int> FilterPoints(const Points& points, const Trajectory& trajectory,
                              const MapScale& scale, const FilterOptions& options,
                              FilterReport* report, int num_threads = 0);

/// Statistical outlier removal alone: PCL's StatisticalOutlierRemoval statistic (mean distance
/// to the k nearest neighbours, kept within mean + stddev_mul standard deviations), made robust
/// to gross outliers (beyond the median plus max(20, sqrt(n)) scaled median absolute deviations:
/// removed, and left out of the mean and deviation, so one far point cannot switch the filter
/// off). Returns kept indices. `num_threads` as for FilterPoints.
std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul,
                                           int num_threads = 0);

}  // namespace navspace
