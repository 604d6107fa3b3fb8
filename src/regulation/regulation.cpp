#include "navspace/regulation/regulation.h"

#include "core/parallel_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/kdtree_internal.h"
#include "navspace/core/error.h"
#include "navspace/planning/region_index.h"

namespace navspace {

void RegulationOptions::Validate() const {
  if (k_nearest < 1 || k_nearest > 1000000) {
    throw OptionError("regulation.k_nearest", std::to_string(k_nearest),
                      "1 <= k_nearest <= 1000000");
  }
  if (!(surface_tolerance >= 0.0) || !std::isfinite(surface_tolerance)) {
    throw OptionError("regulation.surface_tolerance", std::to_string(surface_tolerance),
                      "surface_tolerance >= 0 and finite");
  }
  if (max_shift && !(*max_shift > 0.0)) {
    throw OptionError("regulation.max_shift", std::to_string(*max_shift),
                      "max_shift > 0 (or auto)");
  }
}

RegulatedCloud RegulatePoints(const FreeSpaceMap& map, const RegulationOptions& options) {
  options.Validate();
  RegulatedCloud out;
  if (map.regions.empty() || map.obstacles.empty()) return out;
  const internal::KdTree tree(map.obstacles);
  const RegionIndex index(map.regions);
  // Each kept point's distance to its 4th nearest neighbour (the farthest it has, on maps of
  // fewer than five points), once: the auto max_shift and the surface test below both use it.
  const size_t n = map.obstacles.size();
  std::vector<double> fourth(n);
  std::vector<int> neighbours(n);
  internal::ParallelFor(n, 0, [&](size_t j) {
    std::vector<double> d2;
    tree.Nearest(map.obstacles[j], 5, &d2);  // itself and four more
    fourth[j] = std::sqrt(d2.back());
    neighbours[j] = static_cast<int>(d2.size()) - 1;
  });
  if (options.max_shift) {
    out.max_shift = *options.max_shift;
  } else {
    // Auto: the median of them (over an even sample of 20000 on big maps).
    const size_t step = std::max<size_t>(1, n / 20000);
    std::vector<double> d;
    for (size_t j = 0; j < n; j += step) {
      if (neighbours[j] >= 1) d.push_back(fourth[j]);
    }
    out.max_shift = std::numeric_limits<double>::infinity();
    if (!d.empty()) {
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      if (d[d.size() / 2] > 0.0) out.max_shift = d[d.size() / 2];
    }
  }
  // Points of a surface: four others within twice max_shift. An isolated point (noise left in
  // the free space) is no surface, and a face resting on it takes no far projection.
  const double surface_radius = 2.0 * out.max_shift;
  std::vector<char> surface_point(n, 1);
  if (std::isfinite(surface_radius)) {
    for (size_t j = 0; j < n; ++j)
      surface_point[j] = neighbours[j] == 4 && fourth[j] <= surface_radius;
  }
  // Per region in parallel, concatenated in region order: the result does not depend on the
  // thread count.
  std::vector<RegulatedCloud> per(map.regions.size());
  internal::ParallelFor(map.regions.size(), 0, [&](size_t i) {
    const Region& r = map.regions[i];
    const Polytope& P = r.polytope;
    RegulatedCloud& mine = per[i];
    const Vec3& s = r.seed;
    const std::vector<int> nearest = tree.Nearest(s, static_cast<size_t>(options.k_nearest));
    // Faces that rest on one of these points of a surface (it lies on the face, pushed out by
    // the margin): a surface of the map, whatever the noise behind it. The others (the seed box,
    // the frontier of unseen space, floor and ceiling limits, faces resting on isolated points or
    // on points farther away) take a projection only from a point within max_shift of them.
    std::vector<char> rests(static_cast<size_t>(P.num_faces()), 0);
    for (int j : nearest) {
      if (!surface_point[j]) continue;
      const Vec3& p = map.obstacles[j];
      for (int f = 0; f < P.num_faces(); ++f) {
        const double gap = P.A().row(f).dot(p) - P.b()(f) - map.margin;
        if (std::abs(gap) <= 1e-9 * (1.0 + std::abs(P.b()(f)) + p.norm())) rests[f] = 1;
      }
    }
    for (int j : nearest) {
      // The visibility line s -> p leaves the region at the first face it crosses.
      const Vec3 d = map.obstacles[j] - s;
      double t = std::numeric_limits<double>::infinity();
      int face = -1;
      for (int f = 0; f < P.num_faces(); ++f) {
        const double den = P.A().row(f).dot(d);
        if (!(den > 0.0)) continue;
        const double tf = (P.b()(f) - P.A().row(f).dot(s)) / den;
        if (tf < t) {
          t = tf;
          face = f;
        }
      }
      // A kept point lies outside its regions (the certificate), so the exit comes before it.
      if (face < 0 || !(t > 0.0) || !(t <= 1.0)) continue;
      const Vec3 x = s + t * d;
      ++mine.projected;
      if (!rests[face] && (1.0 - t) * d.norm() > out.max_shift) {
        ++mine.unsupported;
        continue;
      }
      bool inside_other = false;
      for (int c : index.Candidates(x)) {
        if (c != static_cast<int>(i) &&
            index.eroded(c).SignedViolation(x) < -options.surface_tolerance) {
          inside_other = true;
          break;
        }
      }
      if (inside_other) {
        ++mine.culled;
        continue;
      }
      mine.points.push_back(x);
      mine.region.push_back(static_cast<int>(i));
      mine.source.push_back(j);
      mine.normals.push_back(P.A().row(face).transpose());
    }
  });
  for (RegulatedCloud& c : per) {
    out.points.insert(out.points.end(), c.points.begin(), c.points.end());
    out.region.insert(out.region.end(), c.region.begin(), c.region.end());
    out.source.insert(out.source.end(), c.source.begin(), c.source.end());
    out.normals.insert(out.normals.end(), c.normals.begin(), c.normals.end());
    out.projected += c.projected;
    out.culled += c.culled;
    out.unsupported += c.unsupported;
  }
  return out;
}

}  // namespace navspace
