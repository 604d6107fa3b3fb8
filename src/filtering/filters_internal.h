#pragma once
// The filters as a live map runs them: the statistical filter keeps what it learnt of a cloud
// that only grows (points appended), so each call costs the new points' distances to the rest
// instead of a kd-tree pass over everything.

#include <vector>

#include "navspace/filtering/filters.h"

namespace navspace::internal {

/// What StatisticalOutlierRemoval keeps between calls on a growing cloud: the float cloud about
/// its origin, each point's k + 1 smallest squared distances (itself included, ascending, in
/// the kd-tree's float arithmetic) and its mean neighbour distance.
struct StatisticalState {
  Vec3 origin = Vec3::Zero();
  int k = 0;
  std::vector<Eigen::Vector3f> cloud;
  std::vector<float> nearest;  // (k + 1) per point
  std::vector<double> distance;
  /// Whether the last call brought the state up to date (rather than searching afresh).
  bool grown = false;
  /// The points whose nearest came from the grid (GridNearest) in the last call; 0 where it
  /// brought the state up to date (grown).
  size_t grid_settled = 0;
};

/// The origin the statistical filter subtracts before it works in float: the coordinate-wise
/// median, rounded to a multiple of the largest power of two at most a quarter of the widest
/// interquartile range (so it stays put while a live map grows, and far maps keep precision).
Vec3 StatisticalOrigin(const Points& points, int num_threads = 1);

/// StatisticalOutlierRemoval; with `state`, the result of the last call on a prefix of `points`
/// (same mean_k) is brought up to date where that is cheaper (few new points, the same origin),
/// and `state` describes `points` afterwards. The same result either way.
std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul,
                                           int num_threads, StatisticalState* state);

/// FilterPoints, the statistical filter with `state` as above.
std::vector<int> FilterPoints(const Points& points, const Trajectory& trajectory,
                              const MapScale& scale, const FilterOptions& options,
                              FilterReport* report, int num_threads, StatisticalState* state);

}  // namespace navspace::internal
