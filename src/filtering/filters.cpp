#include "navspace/filtering/filters.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "core/path_internal.h"
#include "filtering/filters_internal.h"

namespace navspace {

void FilterOptions::Validate() const {
  if (sor_mean_k < 1 || sor_mean_k > 1000) {
    throw OptionError("filters.sor_mean_k", std::to_string(sor_mean_k), "1 <= sor_mean_k <= 1000");
  }
  if (!(sor_stddev_mul > 0.0) || !std::isfinite(sor_stddev_mul)) {
    throw OptionError("filters.sor_stddev_mul", std::to_string(sor_stddev_mul),
                      "sor_stddev_mul > 0 and finite");
  }
  if (trajectory_distance &&
      (!(*trajectory_distance > 0.0) || !std::isfinite(*trajectory_distance))) {
    throw OptionError("filters.trajectory_distance", std::to_string(*trajectory_distance),
                      "trajectory_distance > 0 and finite, or auto");
  }
  if (trajectory_centroid_k < 1 || trajectory_centroid_k > 10000) {
    throw OptionError("filters.trajectory_centroid_k", std::to_string(trajectory_centroid_k),
                      "1 <= trajectory_centroid_k <= 10000");
  }
  if (swept_radius && (!(*swept_radius >= 0.0) || !std::isfinite(*swept_radius))) {
    throw OptionError("filters.swept_radius", std::to_string(*swept_radius),
                      "swept_radius >= 0 and finite, or auto");
  }
}

FilterOptions ResolveFilterOptions(const FilterOptions& options, const MapScale& scale) {
  FilterOptions o = options;
  if (!o.trajectory_distance && (o.trajectory_filter || o.clearance_filter)) {
    o.trajectory_distance = 3.0 * scale.spread;
  }
  // Both set the path sampling step of both filters.
  if (!o.swept_radius && (o.trajectory_filter || o.clearance_filter))
    o.swept_radius = 0.25 * scale.local;
  return o;
}

std::vector<int> FilterPoints(const Points& points, const Trajectory& trajectory,
                              const MapScale& scale, const FilterOptions& given,
                              FilterReport* report, int num_threads) {
  return internal::FilterPoints(points, trajectory, scale, given, report, num_threads, nullptr);
}

std::vector<int> internal::FilterPoints(const Points& points, const Trajectory& trajectory,
                                        const MapScale& scale, const FilterOptions& given,
                                        FilterReport* report, int num_threads,
                                        StatisticalState* state) {
  given.Validate();
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  const FilterOptions options = ResolveFilterOptions(given, scale);
  FilterReport rep;
  rep.input_points = static_cast<int>(points.size());
  rep.trajectory_distance = options.trajectory_distance.value_or(0.0);
  rep.swept_radius = options.swept_radius.value_or(0.0);

  std::vector<char> keep(points.size(), 1);
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      keep[i] = 0;
      ++rep.removed_non_finite;
    }
  }
  auto surviving = [&]() {
    std::vector<int> idx;
    for (size_t i = 0; i < points.size(); ++i) {
      if (keep[i]) idx.push_back(static_cast<int>(i));
    }
    return idx;
  };

  if (options.statistical_outlier_removal) {
    const std::vector<int> idx = surviving();
    Points subset;
    subset.reserve(idx.size());
    for (int i : idx) subset.push_back(points[i]);
    std::vector<char> inlier(idx.size(), 0);
    for (int j : internal::StatisticalOutlierRemoval(subset, options.sor_mean_k,
                                                     options.sor_stddev_mul, num_threads, state)) {
      inlier[j] = 1;
    }
    for (size_t j = 0; j < idx.size(); ++j) {
      if (!inlier[j]) {
        keep[idx[j]] = 0;
        ++rep.removed_statistical;
      }
    }
  }

  auto finish = [&]() {
    std::vector<int> kept = surviving();
    rep.kept_points = static_cast<int>(kept.size());
    if (report) *report = rep;
    return kept;
  };
  if (!options.trajectory_filter && !options.clearance_filter) return finish();

  // Path samples: the trajectory densified so no sample is further than a fraction of the
  // filter lengths from the path.
  const Points path = internal::PathPositions(trajectory);
  // (From the resolved lengths alone, so explicit options give results independent of the data's
  // scale, as the incremental builder needs.)
  const double finest = rep.swept_radius > 0.0 ? std::min(rep.swept_radius, rep.trajectory_distance)
                                               : rep.trajectory_distance;
  // Never finer than a thousandth of the filter distance: a tiny swept radius must not ask for
  // billions of path samples.
  const double step = std::max(1e-3 * rep.trajectory_distance, 0.25 * finest);
  const internal::PathSamples samples = internal::DensifyPath(path, step);
  const internal::KdTree sample_tree(samples.points);

  // The nearest sample of every point still kept, once for both filters: the trajectory filter
  // compares it with its distance, the clearance filter needs the exact distance to the path
  // only where it can be under the swept radius (every point of the path lies within half a
  // step of a sample).
  std::vector<double> sample_d2(points.size(), 0.0);
  std::vector<unsigned> sample_of(points.size(), 0);
  if (options.trajectory_filter || (options.clearance_filter && rep.swept_radius > 0.0)) {
    const std::vector<int> idx = surviving();
    internal::ParallelFor(idx.size(), num_threads, [&](size_t j) {
      const int i = idx[j];
      unsigned s = 0;
      double d2 = 0.0;
      sample_tree.Nearest(points[i], 1, &s, &d2);
      sample_of[i] = s;
      sample_d2[i] = d2;
    });
  }

  if (options.trajectory_filter) {
    const std::vector<int> idx = surviving();
    // A point within the distance of the path stays; a far one is compared with the centroid of
    // the points around its nearest sample.
    const double limit2 = rep.trajectory_distance * rep.trajectory_distance;
    std::vector<int> nearest_sample(idx.size(), -1);  // -1: within the distance of the path
    std::vector<int> needed;  // samples whose centroid a far point is compared with
    {
      std::vector<char> marked(samples.points.size(), 0);
      for (size_t j = 0; j < idx.size(); ++j) {
        if (!(sample_d2[idx[j]] > limit2)) continue;
        const unsigned s = sample_of[idx[j]];
        nearest_sample[j] = static_cast<int>(s);
        if (!marked[s]) {
          marked[s] = 1;
          needed.push_back(static_cast<int>(s));
        }
      }
    }
    if (!needed.empty()) {
      Points subset;
      subset.reserve(idx.size());
      for (int i : idx) subset.push_back(points[i]);
      const size_t k = std::min(subset.size(), static_cast<size_t>(options.trajectory_centroid_k));
      std::vector<Vec3> centroid(samples.points.size(), Vec3::Zero());
      // The k nearest points of each needed sample, nearest first, ties by index: among every
      // point (a map with few far points needs a few samples, and a scan of the points for each
      // costs less than a tree), or among those of the tree's box that holds every point as near
      // as the tree's k-th nearest (ties included), so both ways choose the same points.
      constexpr size_t kScannedSamples = 32;
      std::unique_ptr<internal::KdTree> point_tree;
      if (needed.size() > kScannedSamples) point_tree = std::make_unique<internal::KdTree>(subset);
      internal::ParallelFor(needed.size(), num_threads, [&](size_t n) {
        const int s = needed[n];
        const Vec3& q = samples.points[s];
        std::vector<std::pair<double, int>> by_distance;
        if (point_tree) {
          std::vector<double> d2;
          point_tree->Nearest(q, k, &d2);
          const double r = std::sqrt(d2.back()) * (1.0 + 1e-9);
          thread_local std::vector<int> box;
          point_tree->WithinBox(q - Vec3::Constant(r), q + Vec3::Constant(r), &box);
          for (const int j : box) by_distance.emplace_back((subset[j] - q).squaredNorm(), j);
        }
        if (by_distance.size() < k) {  // the scan (or a box short by rounding: never seen)
          by_distance.resize(subset.size());
          for (size_t j = 0; j < subset.size(); ++j)
            by_distance[j] = {(subset[j] - q).squaredNorm(), static_cast<int>(j)};
        }
        std::nth_element(by_distance.begin(), by_distance.begin() + (k - 1), by_distance.end());
        std::sort(by_distance.begin(), by_distance.begin() + k);
        Vec3 c = Vec3::Zero();
        for (size_t j = 0; j < k; ++j) c += subset[by_distance[j].second];
        centroid[s] = c / static_cast<double>(k);
      });
      for (size_t j = 0; j < idx.size(); ++j) {
        const int s = nearest_sample[j];
        if (s >= 0 && (subset[j] - centroid[s]).squaredNorm() > limit2) {
          keep[idx[j]] = 0;
          ++rep.removed_trajectory;
        }
      }
    }
  }

  if (options.clearance_filter && rep.swept_radius > 0.0) {
    const std::vector<int> idx = surviving();
    std::vector<char> inside(idx.size(), 0);
    // Beyond this from its nearest sample a point is beyond the swept radius from the path
    // (with a relative slack for rounding).
    const double clear = (rep.swept_radius + 0.5 * step) * (1.0 + 1e-9);
    internal::ParallelFor(idx.size(), num_threads, [&](size_t j) {
      const int i = idx[j];
      if (sample_d2[i] > clear * clear) return;
      inside[j] =
          internal::DistanceToPath(path, sample_tree, samples, points[i]) < rep.swept_radius;
    });
    for (size_t j = 0; j < idx.size(); ++j) {
      if (inside[j]) {
        keep[idx[j]] = 0;
        ++rep.removed_clearance;
      }
    }
  }

  return finish();
}

}  // namespace navspace
