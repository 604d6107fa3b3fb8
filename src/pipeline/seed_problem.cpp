// One seed's problem (what its region depends on, centred on the seed) and its solution:
// inflate, limit under local ceilings, mesh, certify.
#include <algorithm>
#include <cmath>
#include <limits>

#include "navspace/core/error.h"
#include "navspace/geometry/mvie.h"
#include "navspace/geometry/vertices.h"
#include "pipeline/pipeline_internal.h"

namespace navspace::internal {

using internal::Clock;
using internal::Seconds;

namespace {
Points Midpoints(const Segments& walls) {
  Points m;
  m.reserve(walls.size());
  for (const Segment& g : walls) m.push_back(0.5 * (g.a + g.b));
  return m;
}
}  // namespace

WallIndex::WallIndex(const Segments& w) : walls(w), midpoints(Midpoints(w)), tree(midpoints) {
  for (const Segment& g : walls)
    max_half_length = std::max(max_half_length, 0.5 * (g.b - g.a).norm());
}

SeedProblem MakeSeedProblem(const std::vector<Seed>& seeds, size_t s, const KdTree& tree,
                            const Points& obstacles, const WallIndex& walls, double h,
                            double margin, size_t nearest_ordered) {
  SeedProblem p;
  p.origin = seeds[s].position;
  p.path_length = seeds[s].path_length;
  p.has_next = s + 1 < seeds.size();
  if (p.has_next) p.next = seeds[s + 1].position - p.origin;
  // Every kept point that can lie in the box or within margin of it, nearest first (ties by
  // index, so the order is a function of the point set alone).
  const double reach = h + margin;
  std::vector<std::pair<double, int>> found;
  for (int i : tree.WithinRadius(p.origin, std::sqrt(3.0) * reach)) {
    const Vec3 q = obstacles[i] - p.origin;
    if (q.cwiseAbs().maxCoeff() <= reach) found.emplace_back(q.squaredNorm(), i);
  }
  // The k nearest in order (the inflation reads them), the rest by index (only the certificate
  // reads them): both a function of the point set, at a fraction of a full sort.
  const size_t k = std::min(found.size(), nearest_ordered);
  std::nth_element(found.begin(), found.begin() + k, found.end());
  std::sort(found.begin(), found.begin() + k);
  std::sort(found.begin() + k, found.end(),
            [](const auto& x, const auto& y) { return x.second < y.second; });
  p.in_reach.reserve(found.size());
  for (const auto& [d2, i] : found) p.in_reach.push_back(obstacles[i] - p.origin);
  // Walls that meet the box grown by margin, by index.
  if (walls.tree.size() > 0) {
    std::vector<int> near =
        walls.tree.WithinRadius(p.origin, std::sqrt(3.0) * reach + walls.max_half_length);
    std::sort(near.begin(), near.end());
    const Polytope box = Polytope::Box(Vec3::Constant(-reach), Vec3::Constant(reach));
    for (int i : near) {
      const Segment g{walls.walls[i].a - p.origin, walls.walls[i].b - p.origin};
      double t0, t1;
      if (box.ClipSegment(g.a, g.b, &t0, &t1)) p.walls_in_reach.push_back(g);
    }
  }
  return p;
}

SeedOutcome SolveSeed(const SeedProblem& p, const Seed& seed, int k_nearest, double h,
                      const InflationOptions& options) {
  const auto t_seed = Clock::now();
  Polytope bounds = Polytope::Box(Vec3::Constant(-h), Vec3::Constant(h));
  for (int i = 0; i < p.extra_A.rows(); ++i)
    bounds.AddFace(p.extra_A.row(i).transpose(), p.extra_b(i));
  const size_t k = std::min(p.in_reach.size(), static_cast<size_t>(k_nearest));
  const Points near(p.in_reach.begin(), p.in_reach.begin() + k);
  const auto t_inflate = Clock::now();
  const InflationResult r = InflateRegion(Vec3::Zero(), p.has_next ? &p.next : nullptr, bounds,
                                          near, p.in_reach, p.walls_in_reach, options);
  SeedOutcome out;
  out.status = r.status;
  out.message = r.message;
  out.work.seeds = 1;
  out.work.rounds = r.iterations;
  out.work.newton_iterations = r.newton_iterations;
  out.work.obstacles_tested = r.obstacles_tested;
  out.work.inflate_s = Seconds(t_inflate);
  const auto t_mesh = Clock::now();
  if (r.status == RegionStatus::kSeedBlocked) return out;
  Region& region = out.region;
  region.seed = p.origin;
  region.path_length = seed.path_length;
  // Mesh about the ellipsoid centre, or about the seed (always strictly inside) should the
  // ellipsoid step have failed and left a centre that is not.
  Polytope polytope = r.polytope;
  Vec3 interior = polytope.SignedViolation(r.ellipsoid.d) < 0.0 ? r.ellipsoid.d : Vec3::Zero();
  PolytopeMesh mesh = ComputePolytopeMesh(polytope, interior);
  // Local ceilings and floors: a region reaching over a tile whose ceiling is lower (floor
  // higher) than its seed's gets a face keeping it under (over) that tile. Faces only shrink the
  // region, so one pass settles every tile and the certificate still holds.
  std::vector<std::pair<int, int>> edges =
      p.height_limits.empty() ? std::vector<std::pair<int, int>>() : MeshEdges(mesh);
  for (const HeightLimit& tile : p.height_limits) {
    if (HighestOverTile(polytope, mesh, edges, tile) <= tile.limit) continue;
    const auto [n, b] = HeightLimitFace(tile, p.has_next ? &p.next : nullptr, 1e-6 * h);
    polytope.AddFace(n, b);
    ++out.height_faces;
    if (!(polytope.SignedViolation(interior) < 0.0)) interior = Vec3::Zero();
    mesh = ComputePolytopeMesh(polytope, interior);
    edges = MeshEdges(mesh);
  }
  // The ellipsoid stays inscribed in the final region (warm start from the inflation's).
  Ellipsoid ellipsoid = r.ellipsoid;
  if (out.height_faces > 0) {
    const MvieResult mvie = SolveMvie(polytope, Vec3::Zero(), options.mvie, &ellipsoid);
    if (std::isfinite(mvie.ellipsoid.LogDet())) ellipsoid = mvie.ellipsoid;
  }
  region.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) region.vertices.push_back(v + p.origin);
  region.triangles = mesh.triangles;
  // In map coordinates, moved inward by a bound on the rounding of b + A origin and of later
  // evaluations of a . p - b, so the certificate holds there too (maps at UTM-like offsets).
  region.polytope = Translate(polytope, p.origin);
  {
    const double scale = 1.0 + p.origin.cwiseAbs().sum() + h;
    Eigen::VectorXd b = region.polytope.b();
    b.array() -= 16.0 * std::numeric_limits<double>::epsilon() * scale;
    region.polytope = Polytope(region.polytope.A(), b);
  }
  region.ellipsoid = {ellipsoid.C, ellipsoid.d + p.origin};
  region.status = r.status;
  region.iterations = r.iterations;
  region.obstacle_points = r.active_points + r.repair_faces;
  region.contains_next_seed =
      r.contains_next_seed && (!p.has_next || polytope.Contains(p.next, 0.0));
  region.certificate = r.certificate;
  out.work.mesh_s = Seconds(t_mesh);
  region.time_s = Seconds(t_seed);
  return out;
}

std::vector<HeightLimit> HeightLimits(const VerticalEstimate& v, const Vec3& origin, double reach,
                                      double floor, double ceiling, double margin) {
  std::vector<HeightLimit> out;
  // The box's extent across up, along the tiles' axes, is at most sqrt(2) x its half side.
  const double up_origin = v.up.dot(origin);
  for (const VerticalEstimate::Patch& p : v.PatchesNear(origin, std::sqrt(2.0) * reach)) {
    const Vec3 corner = p.corner - origin + up_origin * v.up;  // at height 0
    if (p.ceiling_height < ceiling)
      out.push_back({corner, p.side1, p.side2, v.up, p.ceiling_height - margin - up_origin});
    if (p.floor_height > floor)
      out.push_back({corner, p.side1, p.side2, -v.up, -(p.floor_height + margin - up_origin)});
  }
  return out;
}

}  // namespace navspace::internal
