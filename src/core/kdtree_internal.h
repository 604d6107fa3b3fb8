#pragma once
// A kd-tree over a Points vector (nanoflann). Holds `points` by reference: the vector must outlive
// the tree and not change while it is used. Queries are const and thread safe.

#include <nanoflann.hpp>

#include <algorithm>
#include <memory>
#include <numeric>
#include <vector>

#include "navspace/core/types.h"

namespace navspace::internal {

/// Whether x lies in the closed box [lo, hi] (per axis): the test of KdTree::WithinBox.
inline bool InBox(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
}

/// What KdTree::WithinBox returns, by a scan of `points`: those in [lo, hi], in index order,
/// into `out` (cleared first).
inline void ScanBox(const Points& points, const Vec3& lo, const Vec3& hi, std::vector<int>* out) {
  out->clear();
  for (size_t k = 0; k < points.size(); ++k) {
    if (InBox(points[k], lo, hi)) out->push_back(static_cast<int>(k));
  }
}

/// The squared distance nanoflann's L2_Simple_Adaptor computes from query a to point b (float
/// or double), to the bit: what a brute force must compute to agree with a tree's search.
template <class V>
typename V::Scalar TreeSquaredDistance(const V& a, const V& b) {
  typename V::Scalar result = 0;
  for (int d = 0; d < 3; ++d) {
    const typename V::Scalar diff = a[d] - b[d];
    result += diff * diff;
  }
  return result;
}

/// Puts v among `list`, the ascending `size` smallest values so far (padded with +inf), where it
/// is smaller than the largest; true if it did. What a k-nearest search keeps, as values.
template <class T>
bool InsertSmallest(T* list, size_t size, T v) {
  if (!(v < list[size - 1])) return false;
  size_t j = size - 1;
  while (j > 0 && list[j - 1] > v) {
    list[j] = list[j - 1];
    --j;
  }
  list[j] = v;
  return true;
}

class KdTree {
 public:
  // nanoflann's constructor builds the tree unless told not to; it was built twice here (the
  // second, identical, build half of every tree's cost).
  explicit KdTree(const Points& points)
      : adaptor_{points},
        index_(3, adaptor_,
               nanoflann::KDTreeSingleIndexAdaptorParams(
                   10, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)) {
    if (!points.empty()) index_.buildIndex();
  }

  size_t size() const { return adaptor_.points.size(); }

  /// Indices of the k nearest points to q, nearest first (fewer if the set is smaller).
  std::vector<int> Nearest(const Vec3& q, size_t k, std::vector<double>* sq_dist = nullptr) const {
    k = std::min(k, size());
    std::vector<unsigned> idx(k);
    std::vector<double> d2(k);
    if (k > 0) {
      const size_t found = index_.knnSearch(q.data(), k, idx.data(), d2.data());
      idx.resize(found);
      d2.resize(found);
    }
    if (sq_dist) *sq_dist = d2;
    return std::vector<int>(idx.begin(), idx.end());
  }

  /// The same into caller arrays of k entries (no allocation: for queries per point); returns
  /// how many were found.
  size_t Nearest(const Vec3& q, size_t k, unsigned* idx, double* sq_dist) const {
    k = std::min(k, size());
    return k > 0 ? index_.knnSearch(q.data(), k, idx, sq_dist) : 0;
  }

  /// Indices of all points within `radius` of q (unsorted).
  std::vector<int> WithinRadius(const Vec3& q, double radius) const {
    std::vector<int> out;
    if (size() == 0) return out;
    std::vector<std::pair<unsigned, double>> matches;
    const nanoflann::SearchParams params(32, 0.0f, /*sorted=*/false);
    index_.radiusSearch(q.data(), radius * radius, matches, params);
    out.reserve(matches.size());
    for (const auto& m : matches) out.push_back(static_cast<int>(m.first));
    return out;
  }

  /// Indices of all points in the closed box [lo, hi] (per axis), in index order, into `out`
  /// (cleared first; pass a buffer kept across calls). Walks the tree's split planes with each
  /// node's box, testing points only in leaves the query box does not hold whole (a sphere
  /// query holding the box returns 2.7 times as many points); where the box holds a large share
  /// of the points, marks and a scan put them in order in linear time.
  void WithinBox(const Vec3& lo, const Vec3& hi, std::vector<int>* out) const {
    out->clear();
    if (size() == 0) return;
    const auto inside = [&](const Vec3& p) { return InBox(p, lo, hi); };
    // A box holding a large share of the points (a sample of every 64th tells): a scan is in
    // order already and cheaper than the walk.
    size_t sampled = 0, hits = 0;
    for (size_t k = 0; k < size(); k += 64, ++sampled) hits += inside(adaptor_.points[k]);
    if (hits * 4 >= sampled) {
      ScanBox(adaptor_.points, lo, hi, out);
      return;
    }
    struct Visit {
      const Index::Node* node;
      Vec3 lo, hi;  // the node's box
    };
    thread_local std::vector<Visit> stack;
    stack.clear();
    Vec3 root_lo, root_hi;
    for (int d = 0; d < 3; ++d) {
      root_lo[d] = index_.root_bbox[d].low;
      root_hi[d] = index_.root_bbox[d].high;
    }
    stack.push_back({index_.root_node, root_lo, root_hi});
    while (!stack.empty()) {
      const Visit v = stack.back();
      stack.pop_back();
      if (v.node->child1 == nullptr && v.node->child2 == nullptr) {
        const bool whole = inside(v.lo) && inside(v.hi);  // the leaf's box in the query's
        for (auto i = v.node->node_type.lr.left; i < v.node->node_type.lr.right; ++i) {
          const unsigned k = index_.vAcc[i];
          if (whole || inside(adaptor_.points[k])) {
            out->push_back(static_cast<int>(k));
          }
        }
        continue;
      }
      const int d = v.node->node_type.sub.divfeat;
      if (lo[d] <= v.node->node_type.sub.divlow) {
        Visit c{v.node->child1, v.lo, v.hi};
        c.hi[d] = v.node->node_type.sub.divlow;
        stack.push_back(c);
      }
      if (hi[d] >= v.node->node_type.sub.divhigh) {
        Visit c{v.node->child2, v.lo, v.hi};
        c.lo[d] = v.node->node_type.sub.divhigh;
        stack.push_back(c);
      }
    }
    if (out->size() == size()) {
      std::iota(out->begin(), out->end(), 0);
    } else if (out->size() * 16 < size()) {
      std::sort(out->begin(), out->end());
    } else {
      thread_local std::vector<char> in;
      in.assign(size(), 0);
      for (int k : *out) in[k] = 1;
      size_t n = 0;
      for (size_t k = 0; k < in.size(); ++k) {
        if (in[k]) (*out)[n++] = static_cast<int>(k);
      }
    }
  }

 private:
  struct Adaptor {
    const Points& points;
    size_t kdtree_get_point_count() const { return points.size(); }
    double kdtree_get_pt(size_t i, size_t dim) const { return points[i][dim]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>,
                                                    Adaptor, 3, unsigned>;
  Adaptor adaptor_;
  Index index_;
};

}  // namespace navspace::internal
