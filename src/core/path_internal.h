#pragma once
// Helpers over the driven path (the polyline through the trajectory positions).

#include <vector>

#include "core/kdtree_internal.h"
#include "navspace/core/types.h"

namespace navspace::internal {

/// Positions of the poses, consecutive duplicates removed.
Points PathPositions(const Trajectory& trajectory);

/// Points along the polyline at most `step` apart, each with the index of its segment.
struct PathSamples {
  Points points;
  std::vector<int> segment;
};
PathSamples DensifyPath(const Points& path, double step);

/// Distance from x to the polyline, exact over the segments next to the few nearest samples:
/// never below the true distance, and at most half a sample step above it.
double DistanceToPath(const Points& path, const KdTree& sample_tree, const PathSamples& samples,
                      const Vec3& x);

}  // namespace navspace::internal
