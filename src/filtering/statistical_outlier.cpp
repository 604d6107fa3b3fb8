// PCL's StatisticalOutlierRemoval keeps a point whose mean distance to its k nearest neighbours
// is at most mean + stddev_mul * stddev of those distances over the cloud. One point far from
// the rest (a broken triangulation at 1e3 or 1e9) has a mean distance so large that the
// standard deviation it inflates lets every other outlier through: the filter removed 1 point
// instead of 150 on the demo map. So the same statistic is computed here, in float as PCL's
// (nanoflann's float kd-tree, 2.4 times as fast as PCL's FLANN on ORB-SLAM2's points, the same
// distances to the last bit there; queries in the tree's order, so consecutive ones share
// cache), and
// gross outliers (mean distance beyond the median plus max(20, sqrt(n)) scaled median absolute
// deviations: one such point could double the variance) are removed and left out of the mean
// and deviation. Without gross outliers the result is PCL's.
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "filtering/filters_internal.h"
#include "navspace/filtering/filters.h"

namespace navspace {
namespace {

double Median(std::vector<double> v) {  // by value: callers keep their order
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct FloatAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return points[i][static_cast<int>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

}  // namespace

std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul,
                                           int num_threads) {
  return internal::StatisticalOutlierRemoval(points, mean_k, stddev_mul, num_threads, nullptr);
}

namespace internal {

Vec3 StatisticalOrigin(const Points& points) {
  const size_t n = points.size();
  Vec3 origin = Vec3::Zero();
  if (n == 0) return origin;
  double widest = 0.0;
  std::vector<double> c(n);
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < n; ++i) c[i] = points[i](a);
    origin(a) = Median(c);
    const auto q1 = c.begin() + static_cast<std::ptrdiff_t>(n / 4);
    const auto q3 = c.begin() + static_cast<std::ptrdiff_t>((3 * n) / 4);
    std::nth_element(c.begin(), q1, c.end());
    const double lo = *q1;
    std::nth_element(c.begin(), q3, c.end());
    widest = std::max(widest, *q3 - lo);
  }
  if (!(widest > 0.0) || !std::isfinite(widest)) return origin;
  const double step = std::ldexp(1.0, std::ilogb(0.25 * widest));  // a power of two <= widest / 4
  for (int a = 0; a < 3; ++a) origin(a) = step * std::round(origin(a) / step);
  return origin;
}

namespace {

// The mean of the k nearest distances from the k + 1 smallest squared ones (itself first), as
// the kd-tree pass sums them.
inline double MeanDistance(const float* squared, int k) {
  double sum = 0.0;
  for (int j = 1; j <= k; ++j) sum += std::sqrt(squared[j]);
  return static_cast<float>(sum / k);
}

}  // namespace

std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul,
                                           int num_threads, StatisticalState* state) {
  // Mean neighbour distances need neighbours: with fewer than three points there is no
  // statistic to judge by, and every point is kept.
  std::vector<int> kept;
  if (points.size() < 3) {
    for (size_t i = 0; i < points.size(); ++i) kept.push_back(static_cast<int>(i));
    if (state != nullptr) *state = StatisticalState();
    return kept;
  }
  // PCL works in float: subtract an origin near the median first so maps far from the origin
  // keep precision (the centroid would follow a far point away from the map).
  const int n = static_cast<int>(points.size());
  const Vec3 origin = StatisticalOrigin(points);
  std::vector<Eigen::Vector3f> cloud(n);
  for (int i = 0; i < n; ++i) cloud[i] = (points[i] - origin).cast<float>();
  const int k = std::max(1, std::min(mean_k, n - 1));
  const size_t width = static_cast<size_t>(k) + 1;
  // The last call's cloud, if this one only appended a few points to it.
  constexpr int kMaxAppended = 256;
  const int old = state != nullptr ? static_cast<int>(state->cloud.size()) : 0;
  const bool grow = state != nullptr && state->k == k && state->origin == origin && old > k &&
                    old <= n && n - old <= kMaxAppended &&
                    std::equal(state->cloud.begin(), state->cloud.end(), cloud.begin());
  std::vector<float> own_nearest;
  std::vector<double> own_distance;
  std::vector<float>& nearest = state != nullptr ? state->nearest : own_nearest;
  std::vector<double>& distance = state != nullptr ? state->distance : own_distance;
  constexpr size_t kChunk = 256;
  if (grow) {
    // Each point's k + 1 nearest among the old and the new points: the new ones' distances to
    // every point are all that changed. Exact: the same float distances the tree computes,
    // the same k + 1 smallest values (ties change which point, not the value).
    nearest.resize(static_cast<size_t>(n) * width);
    distance.resize(n);
    const size_t appended = static_cast<size_t>(n - old);
    ParallelFor((static_cast<size_t>(old) + kChunk - 1) / kChunk, num_threads, [&](size_t chunk) {
      const size_t end = std::min(static_cast<size_t>(old), (chunk + 1) * kChunk);
      for (size_t i = chunk * kChunk; i < end; ++i) {
        float* list = &nearest[i * width];
        bool changed = false;
        for (size_t j = 0; j < appended; ++j) {
          changed |= InsertSmallest(list, width, TreeSquaredDistance(cloud[i], cloud[old + j]));
        }
        if (changed) distance[i] = MeanDistance(list, k);
      }
    });
    ParallelFor(appended, num_threads, [&](size_t j) {
      const size_t i = static_cast<size_t>(old) + j;
      float* list = &nearest[i * width];
      std::fill(list, list + width, std::numeric_limits<float>::infinity());
      for (int t = 0; t < n; ++t)
        InsertSmallest(list, width, TreeSquaredDistance(cloud[i], cloud[t]));
      distance[i] = MeanDistance(list, k);
    });
  } else {
    FloatAdaptor adaptor{cloud};
    using Tree =
        nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FloatAdaptor>,
                                            FloatAdaptor, 3, unsigned>;
    Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(20));
    tree.buildIndex();
    // The mean of the k nearest distances (the point itself excluded). In parallel, each point
    // writing its own slot.
    nearest.assign(static_cast<size_t>(n) * width, 0.0f);
    distance.assign(n, 0.0);
    auto mean_distances = [&](size_t chunk) {  // one chunk of points in tree order
      std::vector<unsigned> neighbours(width);
      const size_t end = std::min(static_cast<size_t>(n), (chunk + 1) * kChunk);
      for (size_t a = chunk * kChunk; a < end; ++a) {
        const unsigned i = tree.vAcc[a];
        float* squared = &nearest[static_cast<size_t>(i) * width];
        tree.knnSearch(cloud[i].data(), width, neighbours.data(), squared);
        distance[i] = MeanDistance(squared, k);
      }
    };
    ParallelFor((static_cast<size_t>(n) + kChunk - 1) / kChunk, num_threads, mean_distances);
  }
  if (state != nullptr) {
    state->origin = origin;
    state->k = k;
    state->cloud = std::move(cloud);
    state->grown = grow;
  }
  const double median = Median(distance);
  std::vector<double> deviation(n);
  for (int i = 0; i < n; ++i) deviation[i] = std::abs(distance[i] - median);
  // A point at mean distance D adds about D^2 / n to the variance: beyond mad * sqrt(n) (and at
  // least 20 mad) it alone could double it, and its mean distance is of another kind.
  const double mad = 1.4826 * Median(deviation);
  const double gross = median + std::max(20.0, std::sqrt(static_cast<double>(n))) * mad;
  auto is_gross = [&](int i) { return mad > 0.0 && distance[i] > gross; };
  double sum = 0.0, squares = 0.0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (is_gross(i)) continue;
    sum += distance[i];
    squares += distance[i] * distance[i];
    ++count;
  }
  const double mean = sum / count;
  const double variance = count > 1 ? (squares - sum * sum / count) / (count - 1) : 0.0;
  const double threshold = mean + stddev_mul * std::sqrt(std::max(variance, 0.0));
  for (int i = 0; i < n; ++i) {
    if (!is_gross(i) && distance[i] <= threshold) kept.push_back(i);
  }
  return kept;
}

}  // namespace internal

}  // namespace navspace
