// The map's length scales (what auto lengths are multiples of) and the coordinates a build
// supports.
#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/format_internal.h"
#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/primitives.h"
#include "navspace/core/error.h"
#include "navspace/pipeline/build.h"
#include "core/path_internal.h"
#include "pipeline/pipeline_internal.h"

namespace navspace {
namespace {

Eigen::AlignedBox3d BoxOf(const Points& points) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  return box;
}

// The element with the largest coordinate (for the message), and that coordinate.
std::string LargestCoordinate(const Points& points, const Trajectory& trajectory, double* largest) {
  std::string where;
  *largest = -1.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double a = points[i].cwiseAbs().maxCoeff();
    if (a > *largest) {
      *largest = a;
      where = "map point " + std::to_string(i);
    }
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const double a = trajectory[i].position.cwiseAbs().maxCoeff();
    if (a > *largest) {
      *largest = a;
      where = "trajectory pose " + std::to_string(i);
    }
  }
  return where;
}

}  // namespace

void CheckMapExtent(const Points& points, const Trajectory& trajectory) {
  Eigen::AlignedBox3d box = BoxOf(points);
  for (const Pose& p : trajectory) box.extend(p.position);
  const double extent = (box.max() - box.min()).cwiseAbs().maxCoeff();
  if (!(extent <= kMaxMapExtent)) {
    double largest = 0.0;
    const std::string where = LargestCoordinate(points, trajectory, &largest);
    throw InputError(
        "the map spans " + internal::ShortNumber(extent) +
        " map units (points and trajectory), beyond the " + internal::ShortNumber(kMaxMapExtent) +
        " navspace supports; the largest coordinate is " + internal::ShortNumber(largest) + " (" +
        where + "): other units, or a far outlier or broken pose?");
  }
  // A broken pose, before anything is sampled along the path (a jump of 1e5 took 4 s there, and
  // one of 1e14, within the extent, would not fit in memory).
  const double points_extent = BoxOf(points).diagonal().norm();
  if (trajectory.size() >= 3) {
    std::vector<double> steps;
    for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
      steps.push_back((trajectory[i + 1].position - trajectory[i].position).norm());
    }
    const double median_step = Median(steps);
    for (size_t i = 0; i < steps.size(); ++i) {
      if (steps[i] > points_extent && steps[i] > 100.0 * median_step) {
        throw InputError(
            "trajectory pose " + std::to_string(i + 1) + " lies " +
            internal::ShortNumber(steps[i]) + " map units from pose " + std::to_string(i) +
            ": beyond the map points' extent (" + internal::ShortNumber(points_extent) + ") and " +
            internal::ShortNumber(steps[i] / std::max(median_step, 1e-300)) +
            " times the median step; a broken pose? Remove it, or split the trajectory there");
      }
    }
  }
}

void CheckMapScale(const Points& points, const Trajectory& trajectory, const MapScale& scale) {
  const double points_extent = BoxOf(points).diagonal().norm();
  if (!(scale.local >= kMinLocalScale)) {
    throw InputError(
        "map too small for navspace's tolerances: its local scale (median distance from a pose to "
        "its 10th nearest point) is " +
        internal::ShortNumber(scale.local) + " map units, below " +
        internal::ShortNumber(kMinLocalScale) +
        ": give the coordinates in smaller units (metres rather than kilometres)");
  }
  double largest = 0.0;
  const std::string where = LargestCoordinate(points, trajectory, &largest);
  if (!(largest <= kMaxCoordinateOverScale * scale.local)) {
    throw InputError(
        "map too large for its detail: coordinates reach " + internal::ShortNumber(largest) +
        " map units (" + where + ") against a local scale of " +
        internal::ShortNumber(scale.local) + ", more than " +
        internal::ShortNumber(kMaxCoordinateOverScale) +
        " times it: subtract an offset (the first pose, say) from points and trajectory");
  }
  if (points_extent > 0.0 && scale.local > points_extent) {
    throw InputError("the trajectory lies far from the map points: its poses are typically " +
                     internal::ShortNumber(scale.local) +
                     " map units from their 10th nearest point, beyond the points' whole extent (" +
                     internal::ShortNumber(points_extent) +
                     "): are points and trajectory in the same frame and units?");
  }
}

namespace internal {

std::vector<std::string> InputWarnings(const Points& points, const Trajectory& trajectory) {
  std::vector<std::string> warnings;
  if (points.empty() || trajectory.empty()) return warnings;
  // A robust box: a few far outliers (the statistical filter's job) would stretch the plain one.
  Vec3 lo, hi;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> c(points.size());
    for (size_t i = 0; i < points.size(); ++i) c[i] = points[i](axis);
    const size_t a = c.size() / 50, b = c.size() - 1 - c.size() / 50;
    std::nth_element(c.begin(), c.begin() + a, c.end());
    lo(axis) = c[a];
    std::nth_element(c.begin(), c.begin() + b, c.end());
    hi(axis) = c[b];
  }
  const double grow = 0.1 * (hi - lo).norm();
  lo.array() -= grow;
  hi.array() += grow;
  size_t outside = 0;
  for (const Pose& p : trajectory) {
    if ((p.position.array() < lo.array()).any() || (p.position.array() > hi.array()).any()) {
      ++outside;
    }
  }
  if (2 * outside > trajectory.size()) {
    warnings.push_back(std::to_string(outside) + " of " + std::to_string(trajectory.size()) +
                       " trajectory poses lie outside the map points' box (2nd to 98th "
                       "percentile per axis, grown by a tenth of its diagonal): are points and "
                       "trajectory in the same frame and units?");
  }
  return warnings;
}

}  // namespace internal

MapScale EstimateScale(const Points& points, const Trajectory& trajectory) {
  return internal::EstimateScale(points, trajectory, 1, nullptr);
}

namespace internal {

namespace {

constexpr size_t kNeighbour = 10;

// Puts the squared distance from pose q to point p among the pose's kNeighbour smallest, as the
// kd-tree's search computes it.
void Insert(std::array<double, kNeighbour>* list, const Vec3& q, const Vec3& p) {
  InsertSmallest(list->data(), kNeighbour, TreeSquaredDistance(q, p));
}

}  // namespace

MapScale EstimateScale(const Points& points, const Trajectory& trajectory, int num_threads,
                       ScaleState* state, bool measure_spread) {
  if (points.empty()) throw InputError("no map points");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  CheckMapExtent(points, trajectory);
  const Eigen::AlignedBox3d box = BoxOf(points);
  const double fallback = std::max(box.diagonal().norm() * 0.05, 1e-6);
  MapScale scale;
  {
    // The median over poses (at most kMaxSamples, evenly) of the distance to their 10th
    // nearest point.
    constexpr size_t kMaxSamples = 256;
    const size_t stride = std::max<size_t>(1, trajectory.size() / kMaxSamples);
    std::vector<double> d;
    const size_t count = std::min(kNeighbour, points.size());
    if (state != nullptr && state->points <= points.size() &&
        state->nearest.size() <= trajectory.size() && state->points * 8 >= points.size() * 7) {
      // A live map's poses keep their nearest squared distances: the new points update them,
      // a new pose scans every point. The same values as the tree's search.
      const size_t old_poses = state->nearest.size();
      ParallelFor(old_poses, num_threads, [&](size_t i) {
        for (size_t j = state->points; j < points.size(); ++j) {
          Insert(&state->nearest[i], trajectory[i].position, points[j]);
        }
      });
      state->nearest.resize(trajectory.size());
      ParallelFor(trajectory.size() - old_poses, num_threads, [&](size_t t) {
        std::array<double, kNeighbour>& list = state->nearest[old_poses + t];
        list.fill(std::numeric_limits<double>::infinity());
        const Vec3& q = trajectory[old_poses + t].position;
        for (const Vec3& p : points) Insert(&list, q, p);
      });
      state->points = points.size();
      for (size_t i = 0; i < trajectory.size(); i += stride) {
        d.push_back(std::sqrt(state->nearest[i][count - 1]));
      }
    } else {
      const internal::KdTree tree(points);
      if (state != nullptr) {
        state->points = points.size();
        state->nearest.assign(trajectory.size(), {});
      }
      std::vector<double> d2;
      for (size_t i = 0; i < trajectory.size(); ++i) {
        if (state == nullptr && i % stride != 0) continue;
        tree.Nearest(trajectory[i].position, kNeighbour, &d2);
        if (i % stride == 0) d.push_back(std::sqrt(d2.back()));
        if (state != nullptr) {
          state->nearest[i].fill(std::numeric_limits<double>::infinity());
          std::copy(d2.begin(), d2.end(), state->nearest[i].begin());
        }
      }
    }
    scale.local = Median(std::move(d));
  }
  if (!measure_spread && state != nullptr && state->spread > 0.0) {
    scale.spread = state->spread;
  } else {
    const Points path = internal::PathPositions(trajectory);
    const double step = std::max(1e-9, 0.25 * scale.local);
    const internal::PathSamples samples = internal::DensifyPath(path, step);
    const internal::KdTree sample_tree(samples.points);
    constexpr size_t kMaxPoints = 4096;
    const size_t stride = std::max<size_t>(1, points.size() / kMaxPoints);
    std::vector<double> d((points.size() + stride - 1) / stride);
    ParallelFor(d.size(), num_threads, [&](size_t i) {
      d[i] = internal::DistanceToPath(path, sample_tree, samples, points[i * stride]);
    });
    scale.spread = Median(std::move(d));
    if (state != nullptr) state->spread = scale.spread;
  }
  // Degenerate maps (the path runs through coincident points): fall back to the cloud's extent.
  if (!(scale.local > 0.0)) scale.local = fallback;
  if (!(scale.spread > 0.0)) scale.spread = fallback;
  scale.extent = std::max(box.diagonal().norm(), scale.local);
  return scale;
}

}  // namespace internal

}  // namespace navspace
