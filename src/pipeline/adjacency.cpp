// Which regions of a map overlap: the region graph's edges.
#include <algorithm>
#include <functional>

#include "core/parallel_internal.h"
#include "navspace/geometry/chebyshev.h"
#include "pipeline/pipeline_internal.h"

namespace navspace::internal {

namespace {

// True iff the segment between the two ellipsoid centres holds a point `touch` deep inside both:
// each polytope clips it to one exact interval (convexity), and the two intervals meet.
bool SegmentDeepInBoth(const Region& a, const Region& b, double touch) {
  double a0, a1, b0, b1;
  const Vec3& p = a.ellipsoid.d;
  const Vec3& q = b.ellipsoid.d;
  // Twice the depth asked for: the interval ends are rounded, a point strictly between them
  // keeps more than `touch` to every face.
  return a.polytope.ClipSegment(p, q, &a0, &a1, -2.0 * touch) &&
         b.polytope.ClipSegment(p, q, &b0, &b1, -2.0 * touch) &&
         std::max(a0, b0) < std::min(a1, b1);
}

// True iff some face plane of `a` has every vertex of `b` on or beyond it: then no point of `b`
// lies deeper in `a` than the vertices' rounding, far below the touch tolerance.
bool SeparatedByAFace(const Region& a, const Region& b) {
  const Polytope::MatrixX3& A = a.polytope.A();
  const Eigen::VectorXd& rhs = a.polytope.b();
  for (int f = 0; f < a.polytope.num_faces(); ++f) {
    const Vec3 n = A.row(f).transpose();
    bool all_beyond = !b.vertices.empty();
    for (const Vec3& v : b.vertices) {
      if (n.dot(v) < rhs(f)) {
        all_beyond = false;
        break;
      }
    }
    if (all_beyond) return true;
  }
  return false;
}

}  // namespace

void ComputeAdjacency(double touch, int num_threads, FreeSpaceMap* map, BuildReport* report,
                      const std::function<int(int, int)>& known) {
  map->adjacency.clear();
  report->consecutive_overlaps = 0;
  const std::vector<Region>& regions = map->regions;
  std::vector<Eigen::AlignedBox3d> boxes(regions.size());
  for (size_t i = 0; i < regions.size(); ++i) {
    for (const Vec3& v : regions[i].vertices) boxes[i].extend(v);
  }
  // Each i collects its neighbours j > i in parallel; concatenated in order, so the result does
  // not depend on the thread count.
  std::vector<std::vector<int>> neighbours(regions.size());
  ParallelFor(regions.size(), num_threads, [&](size_t i) {
    for (size_t j = i + 1; j < regions.size(); ++j) {
      if (!boxes[i].intersects(boxes[j])) continue;
      if (known) {
        const int k = known(static_cast<int>(i), static_cast<int>(j));
        if (k >= 0) {
          if (k == 1) neighbours[i].push_back(static_cast<int>(j));
          continue;
        }
      }
      const Region& ri = regions[i];
      const Region& rj = regions[j];
      // Quick accept: an ellipsoid centre deep inside both regions holds a ball inside both.
      const double depth_ij = std::min(-ri.polytope.SignedViolation(rj.ellipsoid.d),
                                       -rj.polytope.SignedViolation(rj.ellipsoid.d));
      const double depth_ji = std::min(-ri.polytope.SignedViolation(ri.ellipsoid.d),
                                       -rj.polytope.SignedViolation(ri.ellipsoid.d));
      if (std::max(depth_ij, depth_ji) > touch || SegmentDeepInBoth(ri, rj, touch)) {
        neighbours[i].push_back(static_cast<int>(j));
        continue;
      }
      if (SeparatedByAFace(ri, rj) || SeparatedByAFace(rj, ri)) continue;
      if (IntersectionDeeperThan(Translate(ri.polytope, -ri.seed), Translate(rj.polytope, -ri.seed),
                                 Vec3::Zero(), touch)) {
        neighbours[i].push_back(static_cast<int>(j));
      }
    }
  });
  for (size_t i = 0; i < regions.size(); ++i) {
    for (int j : neighbours[i]) {
      map->adjacency.emplace_back(static_cast<int>(i), j);
      if (j == static_cast<int>(i) + 1) ++report->consecutive_overlaps;
    }
  }
  report->consecutive_pairs = std::max(0, report->regions - 1);
  report->adjacency_pairs = static_cast<int>(map->adjacency.size());
}

}  // namespace navspace::internal
