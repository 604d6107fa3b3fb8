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

#include "core/parallel_internal.h"
#include "navspace/filtering/filters.h"

namespace navspace {
namespace {

double Median(std::vector<double> v) {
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
  // Mean neighbour distances need neighbours: with fewer than three points there is no
  // statistic to judge by, and every point is kept.
  std::vector<int> kept;
  if (points.size() < 3) {
    for (size_t i = 0; i < points.size(); ++i) kept.push_back(static_cast<int>(i));
    return kept;
  }
  // PCL works in float: subtract the coordinate-wise median first so maps far from the origin
  // keep precision (the centroid would follow a far point away from the map).
  const int n = static_cast<int>(points.size());
  Vec3 origin;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c(n);
    for (int i = 0; i < n; ++i) c[i] = points[i](a);
    origin(a) = Median(std::move(c));
  }
  std::vector<Eigen::Vector3f> cloud(n);
  for (int i = 0; i < n; ++i) cloud[i] = (points[i] - origin).cast<float>();
  FloatAdaptor adaptor{cloud};
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FloatAdaptor>,
                                          FloatAdaptor, 3, unsigned>;
  Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(20));
  tree.buildIndex();
  const int k = std::max(1, std::min(mean_k, n - 1));
  // The mean of the k nearest distances (the point itself excluded). In parallel, each point
  // writing its own slot.
  std::vector<double> distance(n, 0.0);
  constexpr size_t kChunk = 256;
  auto mean_distances = [&](size_t chunk) {  // one chunk of points in tree order
    std::vector<unsigned> neighbours(k + 1);
    std::vector<float> squared(k + 1);
    const size_t end = std::min(static_cast<size_t>(n), (chunk + 1) * kChunk);
    for (size_t a = chunk * kChunk; a < end; ++a) {
      const unsigned i = tree.vAcc[a];
      const size_t found =
          tree.knnSearch(cloud[i].data(), k + 1, neighbours.data(), squared.data());
      double sum = 0.0;
      for (size_t j = 1; j < found; ++j) sum += std::sqrt(squared[j]);
      distance[i] = static_cast<float>(sum / k);
    }
  };
  internal::ParallelFor((static_cast<size_t>(n) + kChunk - 1) / kChunk, num_threads,
                        mean_distances);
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

}  // namespace navspace
