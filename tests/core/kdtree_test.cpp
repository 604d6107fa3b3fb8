// The kd-tree's box query against a scan of every point: the same indices in index order, by
// each of its ways (a scan where the box holds a quarter of the points or more, the tree walk with
// a sort or with marks otherwise), on boxes of every size, cut by split planes and on points.
#include "core/kdtree_internal.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace navspace::internal {
namespace {

std::vector<int> Scan(const Points& pts, const Vec3& lo, const Vec3& hi) {
  std::vector<int> out;
  for (size_t i = 0; i < pts.size(); ++i) {
    if ((pts[i].array() >= lo.array()).all() && (pts[i].array() <= hi.array()).all()) {
      out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

TEST(KdTree, WithinBoxIsTheScanInIndexOrder) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const size_t n : {0, 1, 7, 500, 20000}) {
    Points pts(n);
    for (Vec3& p : pts) p = Vec3(u(rng), u(rng), 0.1 * u(rng));
    // Duplicates and points on a grid, so box faces pass through points.
    for (size_t i = 0; i + 1 < n; i += 10) pts[i + 1] = pts[i];
    for (size_t i = 2; i < n; i += 10) pts[i] = (pts[i] * 8.0).array().round() / 8.0;
    const KdTree tree(pts);
    std::vector<int> got;
    size_t empty = 0, full = 0, small = 0, large = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const double half = std::pow(10.0, -3.0 + 3.5 * (trial % 30) / 29.0);
      Vec3 c(u(rng), u(rng), 0.1 * u(rng));
      if (trial % 3 == 0 && n > 0) c = pts[rng() % n];  // faces through a point
      const Vec3 lo = c - Vec3::Constant(half), hi = c + Vec3(half, 0.5 * half, half);
      const std::vector<int> want = Scan(pts, lo, hi);
      tree.WithinBox(lo, hi, &got);
      ASSERT_EQ(got, want) << n << " points, box half side " << half;
      empty += want.empty();
      full += want.size() == n;
      small += !want.empty() && want.size() * 16 < n;
      large += want.size() * 16 >= n && want.size() < n;
    }
    if (n >= 500) {  // every way taken
      EXPECT_GT(empty, 0u);
      EXPECT_GT(full, 0u);
      EXPECT_GT(small, 0u);
      EXPECT_GT(large, 0u);
    }
  }
}

}  // namespace
}  // namespace navspace::internal
