#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "navspace/core/primitives.h"
#include "navspace/core/error.h"
#include "core/path_internal.h"

namespace navspace::internal {

Points PathPositions(const Trajectory& trajectory) {
  Points out;
  out.reserve(trajectory.size());
  for (const Pose& p : trajectory) {
    if (out.empty() || (out.back() - p.position).norm() > 0.0) out.push_back(p.position);
  }
  return out;
}

PathSamples DensifyPath(const Points& path, double step) {
  PathSamples s;
  if (path.empty()) return s;
  if (path.size() == 1) {
    s.points.push_back(path[0]);
    s.segment.push_back(0);
    return s;
  }
  // At most kMaxPathSamples samples, whatever the path's length against the step.
  constexpr double kMaxPathSamples = 1e8;
  double total = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i)
    total += std::ceil((path[i + 1] - path[i]).norm() / step);
  if (!(total <= kMaxPathSamples)) {
    throw InputError("the trajectory is too long for its sampling step: it needs " +
                     std::to_string(total) + " samples at " + std::to_string(step) +
                     " map units, more than " + std::to_string(kMaxPathSamples));
  }
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 0; k < n; ++k) {
      s.points.push_back(path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n));
      s.segment.push_back(static_cast<int>(i));
    }
  }
  s.points.push_back(path.back());
  s.segment.push_back(static_cast<int>(path.size()) - 2);
  return s;
}

double DistanceToPath(const Points& path, const KdTree& sample_tree, const PathSamples& samples,
                      const Vec3& x) {
  if (path.size() == 1) return (x - path[0]).norm();
  double best = std::numeric_limits<double>::infinity();
  unsigned idx[4];
  double d2[4];
  const size_t found = sample_tree.Nearest(x, 4, idx, d2);
  for (size_t n = 0; n < found; ++n) {
    const int seg = samples.segment[idx[n]];
    for (int j = std::max(0, seg - 1); j <= std::min<int>(seg + 1, path.size() - 2); ++j) {
      best = std::min(best, DistanceToSegment(x, path[j], path[j + 1]));
    }
  }
  return best;
}

}  // namespace navspace::internal
