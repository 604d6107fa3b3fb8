// Regions under local ceilings (and over local floors): the exact test of a region against the
// slab over a tile, and the face that repairs it.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "pipeline/pipeline_internal.h"

#include "navspace/core/primitives.h"

namespace navspace::internal {
namespace {

// The tile's prism across up: 0 <= u_k . (x - corner) <= |side_k| for both sides.
struct Prism {
  Vec3 corner;
  std::array<Vec3, 2> u;
  std::array<double, 2> length;
  explicit Prism(const HeightLimit& t)
      : corner(t.corner),
        u{t.side1.normalized(), t.side2.normalized()},
        length{t.side1.norm(), t.side2.norm()} {}
  bool Contains(const Vec3& x, double tol) const {
    for (int k = 0; k < 2; ++k) {
      const double c = u[k].dot(x - corner);
      if (c < -tol || c > length[k] + tol) return false;
    }
    return true;
  }
};

}  // namespace

std::vector<std::pair<int, int>> MeshEdges(const PolytopeMesh& mesh) {
  std::set<std::pair<int, int>> edges;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      edges.emplace(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  }
  return {edges.begin(), edges.end()};
}

double HighestOverTile(const Polytope& region, const PolytopeMesh& mesh,
                       const std::vector<std::pair<int, int>>& edges, const HeightLimit& tile) {
  const Prism prism(tile);
  double scale = std::max(prism.length[0], prism.length[1]);
  for (const Vec3& v : mesh.vertices) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  const double tol = 1e-12 * scale;
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : mesh.vertices) {
    if (prism.Contains(v, tol)) best = std::max(best, tile.direction.dot(v));
  }
  // Mesh edges crossing a side plane of the prism.
  for (const auto& [a, b] : edges) {
    const Vec3& p = mesh.vertices[a];
    const Vec3& q = mesh.vertices[b];
    for (int k = 0; k < 2; ++k) {
      const double cp = prism.u[k].dot(p - prism.corner), cq = prism.u[k].dot(q - prism.corner);
      for (double level : {0.0, prism.length[k]}) {
        if ((cp - level) * (cq - level) > 0.0 || cp == cq) continue;
        const Vec3 x = p + (level - cp) / (cq - cp) * (q - p);
        if (prism.Contains(x, tol)) best = std::max(best, tile.direction.dot(x));
      }
    }
  }
  // The prism's vertical edges, clipped by the region.
  const double reach = 4.0 * scale + 1.0;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const Vec3 foot =
          prism.corner + a * prism.length[0] * prism.u[0] + b * prism.length[1] * prism.u[1];
      const Vec3 lo = foot - reach * tile.direction, hi = foot + reach * tile.direction;
      double t0, t1;
      if (region.ClipSegment(lo, hi, &t0, &t1))
        best = std::max(best, tile.direction.dot(lo + t1 * (hi - lo)));
    }
  }
  return best;
}

std::pair<Vec3, double> HeightLimitFace(const HeightLimit& tile, const Vec3* next,
                                        double clearance) {
  const Prism prism(tile);
  // The edge facing the seed: the side across which the seed lies farthest outside.
  Vec3 inward = Vec3::Zero(), on_edge = Vec3::Zero();
  double outside = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    const double c = prism.u[k].dot(-prism.corner);  // the seed's coordinate (seed at the origin)
    const double below = -c, above = c - prism.length[k];
    if (below > outside) {
      outside = below;
      inward = prism.u[k];
      on_edge = prism.corner;
    }
    if (above > outside) {
      outside = above;
      inward = -prism.u[k];
      on_edge = prism.corner + prism.length[k] * prism.u[k];
    }
  }
  const Vec3 e =
      on_edge - tile.direction.dot(on_edge) * tile.direction + tile.limit * tile.direction;
  auto keeps = [&](const Vec3& n, double b) {
    return n.dot(Vec3::Zero()) <= b - clearance &&
           (next == nullptr || n.dot(*next) <= b - clearance);
  };
  if (outside > 0.0) {
    for (double deg : {45.0, 30.0, 15.0}) {
      const double th = deg * kDegree;
      const Vec3 n = std::cos(th) * tile.direction + std::sin(th) * inward;
      if (keeps(n, n.dot(e))) return {n, n.dot(e)};
    }
  }
  if (keeps(tile.direction, tile.limit) || outside <= 0.0) return {tile.direction, tile.limit};
  return {inward, inward.dot(e)};  // the seed stands above the limit: keep out of the tile
}

}  // namespace navspace::internal
