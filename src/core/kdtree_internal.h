#pragma once
// A kd-tree over a Points vector (nanoflann). Holds `points` by reference: the vector must outlive
// the tree and not change while it is used. Queries are const and thread safe.

#include <nanoflann.hpp>

#include <memory>
#include <vector>

#include "navspace/core/types.h"

namespace navspace::internal {

class KdTree {
 public:
  explicit KdTree(const Points& points)
      : adaptor_{points}, index_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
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
