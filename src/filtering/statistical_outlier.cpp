// PCL's StatisticalOutlierRemoval keeps a point whose mean distance to its k nearest neighbours
// is at most mean + stddev_mul * stddev of those distances over the cloud. One point far from
// the rest (a broken triangulation at 1e3 or 1e9) has a mean distance so large that the
// standard deviation it inflates lets every other outlier through: the filter removed 1 point
// instead of 150 on the demo map. So the same statistic is computed here, in float as PCL's
// (nanoflann's float kd-tree, 2.4 times as fast as PCL's FLANN on ORB-SLAM2's points, the same
// distances to the last bit there; queries in the tree's order, so consecutive ones share
// cache; the points on surfaces from a uniform grid first, to the bit the same: see
// grid_nearest_internal.h), and gross outliers (mean distance beyond the median plus max(20,
// sqrt(n)) scaled median absolute deviations: one such point could double the variance) are removed
// and left out of the mean and deviation. Without gross outliers the result is PCL's.
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <utility>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "filtering/filters_internal.h"
#include "filtering/grid_nearest_internal.h"
#include "navspace/filtering/filters.h"

namespace navspace {
namespace {

double Median(std::vector<double> v) {  // by value: callers keep their order
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// A part of the cloud with its own kd-tree: the trees of the parts are built in parallel (one
// tree of 16,000 points takes about 1.4 ms on one thread), and a point's k + 1 nearest are found
// in its own part, then in each other part whose box is nearer than the (k + 1)-th so far. The
// same k + 1 smallest distances as a brute force: a part is skipped only where none of its
// points would enter the list (its box's squared distance, rounded as the points' are, is at
// most any of theirs), as far as nanoflann's own pruning within a tree is exact (it adds a
// cell's distance up axis by axis; a point within rounding of both a cell's bound and the k-th
// distance could be pruned by one tree's shape and not another's: never seen).
struct Piece {
  std::vector<unsigned> index;  // into the cloud
  std::vector<Eigen::Vector3f> points;
  Eigen::Vector3f lo, hi;  // the points' box

  float SquaredDistance(const Eigen::Vector3f& q) const {
    float result = 0.0f;
    for (int d = 0; d < 3; ++d) {
      const float diff = q[d] < lo[d] ? q[d] - lo[d] : q[d] > hi[d] ? q[d] - hi[d] : 0.0f;
      result += diff * diff;
    }
    return result;
  }
};

struct PieceAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return points[i][static_cast<int>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using PieceTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PieceAdaptor>,
                                        PieceAdaptor, 3, unsigned>;

// The `size` smallest squared distances found so far, ascending, in the caller's array (what
// nanoflann's KNNResultSet keeps, without the indices, which the filter never reads). Kept
// across searches of several trees.
class SmallestSquared {
 public:
  // As KNNResultSet::init: only the last slot (the worst) is set; a list that never fills
  // keeps what the caller's array held in the others.
  SmallestSquared(float* list, size_t size) : list_(list), size_(size) {
    list[size - 1] = std::numeric_limits<float>::max();
  }
  size_t size() const { return count_; }
  bool full() const { return count_ == size_; }
  bool addPoint(float d, unsigned) {
    // A leaf tests its points against the worst distance as it was when the leaf began.
    if (count_ == size_ && !(d < list_[size_ - 1])) return true;
    size_t j = count_ < size_ ? count_++ : size_ - 1;
    for (; j > 0 && list_[j - 1] > d; --j) list_[j] = list_[j - 1];
    list_[j] = d;
    return true;
  }
  float worstDist() const { return list_[size_ - 1]; }

 private:
  float* list_;
  size_t size_, count_ = 0;
};

// At least this many points in a part: below it one tree is as fast.
constexpr size_t kMinPiecePoints = 1024;

// The cloud cut in halves, each at the median of a sample along its box's widest axis, until
// there is a part per thread (a power of two, at most 8).
std::vector<Piece> SplitIntoPieces(const std::vector<Eigen::Vector3f>& cloud, int num_threads) {
  const size_t n = cloud.size();
  size_t parts = 1;
  while (parts < 8 && 2 * parts <= static_cast<size_t>(std::max(num_threads, 1)) &&
         n >= 2 * parts * kMinPiecePoints) {
    parts *= 2;
  }
  std::vector<std::vector<unsigned>> sets(1, std::vector<unsigned>(n));
  std::iota(sets[0].begin(), sets[0].end(), 0u);
  auto box_of = [&](const std::vector<unsigned>& set, Eigen::Vector3f* lo, Eigen::Vector3f* hi) {
    *lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
    *hi = -*lo;
    for (const unsigned i : set) {
      *lo = lo->cwiseMin(cloud[i]);
      *hi = hi->cwiseMax(cloud[i]);
    }
  };
  while (sets.size() < parts) {
    std::vector<std::vector<unsigned>> next;
    bool split = true;
    for (std::vector<unsigned>& set : sets) {
      Eigen::Vector3f lo, hi;
      box_of(set, &lo, &hi);
      int axis = 0;
      (hi - lo).maxCoeff(&axis);
      constexpr size_t kSample = 1024;
      const size_t stride = std::max<size_t>(1, set.size() / kSample);
      std::vector<float> sample;
      for (size_t j = 0; j < set.size(); j += stride) sample.push_back(cloud[set[j]][axis]);
      const auto mid = sample.begin() + static_cast<std::ptrdiff_t>(sample.size() / 2);
      std::nth_element(sample.begin(), mid, sample.end());
      const float cut = *mid;
      std::vector<unsigned> below, above;
      for (const unsigned i : set) (cloud[i][axis] < cut ? below : above).push_back(i);
      split = split && !below.empty() && !above.empty();
      next.push_back(std::move(below));
      next.push_back(std::move(above));
    }
    if (!split) break;  // a part all on one value: keep the parts as they are
    sets = std::move(next);
  }
  std::vector<Piece> pieces(sets.size());
  for (size_t p = 0; p < sets.size(); ++p) {
    box_of(sets[p], &pieces[p].lo, &pieces[p].hi);
    pieces[p].points.reserve(sets[p].size());
    for (const unsigned i : sets[p]) pieces[p].points.push_back(cloud[i]);
    pieces[p].index = std::move(sets[p]);
  }
  return pieces;
}

}  // namespace

std::vector<int> StatisticalOutlierRemoval(const Points& points, int mean_k, double stddev_mul,
                                           int num_threads) {
  return internal::StatisticalOutlierRemoval(points, mean_k, stddev_mul, num_threads, nullptr);
}

namespace internal {

Vec3 StatisticalOrigin(const Points& points, int num_threads) {
  const size_t n = points.size();
  Vec3 origin = Vec3::Zero();
  if (n == 0) return origin;
  // Per axis, in parallel: the median, then the quartiles within the halves it leaves (the
  // elements before it are no greater, those after no smaller: the same values as over all).
  Vec3 range = Vec3::Zero();
  ParallelFor(3, num_threads, [&](size_t a) {
    std::vector<double> c(n);
    for (size_t i = 0; i < n; ++i) c[i] = points[i](static_cast<int>(a));
    const auto mid = c.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(c.begin(), mid, c.end());
    origin(a) = *mid;
    const auto q1 = c.begin() + static_cast<std::ptrdiff_t>(n / 4);
    const auto q3 = c.begin() + static_cast<std::ptrdiff_t>((3 * n) / 4);
    std::nth_element(c.begin(), q1, mid);
    if (q3 != mid) std::nth_element(mid + 1, q3, c.end());
    range(a) = *q3 - *q1;
  });
  double widest = 0.0;
  for (int a = 0; a < 3; ++a) widest = std::max(widest, range(a));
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
  const Vec3 origin = StatisticalOrigin(points, num_threads);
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
  size_t grid_settled = 0;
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
    nearest.assign(static_cast<size_t>(n) * width, 0.0f);
    distance.assign(n, 0.0);
    // Points on surfaces first, from a grid; the kd-trees for the rest.
    std::vector<char> settled(n, 0);
    const GridNearestReport grid = GridNearest(cloud, width, num_threads, nearest.data(), &settled);
    grid_settled = grid.settled;
    if (grid.settled > 0) {
      ParallelFor((static_cast<size_t>(n) + kChunk - 1) / kChunk, num_threads, [&](size_t chunk) {
        const size_t end = std::min(static_cast<size_t>(n), (chunk + 1) * kChunk);
        for (size_t i = chunk * kChunk; i < end; ++i) {
          if (settled[i]) distance[i] = MeanDistance(&nearest[i * width], k);
        }
      });
    }
    if (grid.left > 0) {
      // A part per thread the loops below run on (0: every core the process may use, as ParallelFor
      // has it).
      const std::vector<Piece> pieces = SplitIntoPieces(cloud, ResolveThreads(num_threads));
      const int np = static_cast<int>(pieces.size());
      std::vector<PieceAdaptor> adaptors;  // the trees hold them by reference
      adaptors.reserve(np);
      for (const Piece& piece : pieces) adaptors.push_back(PieceAdaptor{piece.points});
      std::vector<std::unique_ptr<PieceTree>> trees(np);
      ParallelFor(np, num_threads, [&](size_t p) {
        trees[p] = std::make_unique<PieceTree>(
            3, adaptors[p],
            nanoflann::KDTreeSingleIndexAdaptorParams(
                20, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
        trees[p]->buildIndex();  // once (the constructor would build it too, without the flag)
      });
      // The queries in each tree's order, so consecutive ones share cache: (piece, position).
      std::vector<std::pair<int, unsigned>> order;
      order.reserve(n);
      for (int p = 0; p < np; ++p) {
        for (const unsigned a : trees[p]->vAcc) {
          if (!settled[pieces[p].index[a]]) order.emplace_back(p, a);
        }
      }
      const size_t queries = order.size();
      // The mean of the k nearest distances (the point itself excluded): each point's own piece
      // first, then every other piece whose box is nearer than its k + 1 nearest so far. In
      // parallel, each point writing its own slot.
      const nanoflann::SearchParams params(32, 0.0f, false);
      auto mean_distances = [&](size_t chunk) {
        const size_t end = std::min(queries, (chunk + 1) * kChunk);
        for (size_t a = chunk * kChunk; a < end; ++a) {
          const auto [p, local] = order[a];
          const unsigned i = pieces[p].index[local];
          float* squared = &nearest[static_cast<size_t>(i) * width];
          SmallestSquared result(squared, width);
          const float* q = cloud[i].data();
          trees[p]->findNeighbors(result, q, params);
          for (int o = 0; o < np; ++o) {
            if (o != p && pieces[o].SquaredDistance(cloud[i]) < result.worstDist())
              trees[o]->findNeighbors(result, q, params);
          }
          distance[i] = MeanDistance(squared, k);
        }
      };
      ParallelFor((queries + kChunk - 1) / kChunk, num_threads, mean_distances);
    }
  }
  if (state != nullptr) {
    state->origin = origin;
    state->k = k;
    state->cloud = std::move(cloud);
    state->grown = grow;
    state->grid_settled = grid_settled;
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
