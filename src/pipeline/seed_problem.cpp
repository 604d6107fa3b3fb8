// One seed's problem (what its region depends on, centred on the seed) and its solution:
// inflate, limit under local ceilings, mesh, certify.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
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

std::uint64_t KthSmallest(const std::vector<std::uint64_t>& values, size_t k,
                          std::vector<std::uint64_t>* scratch, size_t* below) {
  std::uint64_t lo = std::numeric_limits<std::uint64_t>::max(), hi = 0;
  for (const std::uint64_t v : values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  constexpr int kBucketBits = 11;
  int shift = 0;
  while (shift < 64 && ((hi - lo) >> shift) >= (std::uint64_t{1} << kBucketBits)) ++shift;
  std::array<std::uint32_t, (1 << kBucketBits)> count{};
  for (const std::uint64_t v : values) ++count[(v - lo) >> shift];
  size_t bucket = 0, before = 0;
  while (before + count[bucket] <= k) before += count[bucket++];
  scratch->clear();
  for (const std::uint64_t v : values) {
    if (((v - lo) >> shift) == bucket) scratch->push_back(v);
  }
  const auto nth = scratch->begin() + static_cast<std::ptrdiff_t>(k - before);
  std::nth_element(scratch->begin(), nth, scratch->end());
  // The lower buckets' values, and those of the bucket before the k-th that are smaller.
  const std::uint64_t kth = *nth;
  *below = before + static_cast<size_t>(std::count_if(scratch->begin(), nth,
                                                      [&](std::uint64_t x) { return x < kth; }));
  return kth;
}

SeedProblem MakeSeedProblem(const std::vector<Seed>& seeds, size_t s, const KdTree* tree,
                            const Points& obstacles, const std::vector<int>& kept_idx,
                            const WallIndex& walls, double h, double margin,
                            size_t nearest_ordered) {
  SeedProblem p;
  p.origin = seeds[s].position;
  p.path_length = seeds[s].path_length;
  p.has_next = s + 1 < seeds.size();
  if (p.has_next) p.next = seeds[s + 1].position - p.origin;
  // Every kept point that can lie in the box or within margin of it, the k nearest first (each
  // part by index, so the order is a function of the point set alone).
  const double reach = h + margin;
  const Vec3 lo = p.origin - Vec3::Constant(reach), hi = p.origin + Vec3::Constant(reach);
  // Scratch kept by the thread: fresh buffers of a box holding the whole map cost page faults.
  // Squared distances as their bit patterns: for non-negative doubles the same order, compared
  // as integers.
  thread_local std::vector<int> inside;
  thread_local std::vector<std::uint64_t> d2, kth;
  if (tree != nullptr) {
    tree->WithinBox(lo, hi, &inside);  // by index
  } else {
    ScanBox(obstacles, lo, hi, &inside);  // the same points in the same order
  }
  d2.resize(inside.size());
  for (size_t t = 0; t < inside.size(); ++t) {
    const double v = (obstacles[inside[t]] - p.origin).squaredNorm();
    std::memcpy(&d2[t], &v, sizeof v);
  }
  // The k nearest first (the inflation reads them), then the rest (only the certificate reads
  // them), each by index: a function of the point set, at a fraction of a sort. The k nearest
  // are those below the k-th smallest distance and, at it, the first by index.
  const size_t k = std::min(inside.size(), nearest_ordered);
  std::uint64_t cut = std::numeric_limits<std::uint64_t>::max();
  size_t at_cut = inside.size();  // how many at `cut` are among the k
  if (k < inside.size()) {
    size_t below = 0;
    cut = KthSmallest(d2, k, &kth, &below);
    at_cut = k - below;
  }
  p.in_reach.resize(inside.size());
  size_t first = 0, rest = k;
  for (size_t t = 0; t < inside.size(); ++t) {
    if (d2[t] < cut || (d2[t] == cut && at_cut > 0)) {
      if (d2[t] == cut) --at_cut;
      p.in_reach[first++] = kept_idx[inside[t]];
    } else {
      p.in_reach[rest++] = kept_idx[inside[t]];
    }
  }
  if (walls.tree.size() > 0) p.walls_in_reach = WallsInReach(p.origin, reach, walls);
  return p;
}

bool UpdateSeedProblem(const SeedProblem& q, const std::vector<Seed>& seeds, size_t s,
                       const EvidenceChange& change, const Points& points, const WallIndex& walls,
                       double h, double margin, size_t nearest_ordered, SeedProblem* p) {
  const Vec3 origin = seeds[s].position;
  const bool has_next = s + 1 < seeds.size();
  if (!(q.origin == origin && q.path_length == seeds[s].path_length && q.has_next == has_next &&
        (!has_next || q.next == seeds[s + 1].position - origin))) {
    return false;
  }
  // The box test of the kd-tree's WithinBox, on the same corners as MakeSeedProblem's.
  const double reach = h + margin;
  const Vec3 lo = origin - Vec3::Constant(reach), hi = origin + Vec3::Constant(reach);
  auto inside = [&](const Vec3& x) { return InBox(x, lo, hi); };
  const size_t kq = std::min(q.in_reach.size(), nearest_ordered);
  const auto near_begin = q.in_reach.begin(), near_end = q.in_reach.begin() + kq;
  thread_local std::vector<int> removed, added;
  removed.clear();
  added.clear();
  for (int i : change.removed_kept) {
    if (!inside(points[i])) continue;
    if (std::binary_search(near_begin, near_end, i)) return false;  // the k nearest from scratch
    // q must hold it (it was kept and in the box): otherwise gather afresh, never guess.
    if (!std::binary_search(near_end, q.in_reach.end(), i)) return false;
    removed.push_back(i);
  }
  for (int i : change.added_kept) {
    if (inside(points[i])) added.push_back(i);
  }
  SeedProblem out;
  out.origin = origin;
  out.path_length = seeds[s].path_length;
  out.has_next = has_next;
  out.next = q.next;
  const size_t in_reach = q.in_reach.size() - removed.size() + added.size();
  out.in_reach.resize(in_reach);
  // Where q held k nearest and no added point comes before its k-th by (distance, index), the k
  // nearest stay q's (and in q's order), and the added points join the rest: the usual case on a
  // map whose new keyframe sees another part than a seed's nearest (a seed's nearest then cost a
  // distance each, not a selection and two sorts of them).
  bool same_nearest = kq == nearest_ordered && kq > 0;
  if (same_nearest && !added.empty()) {
    double kth_d2 = -1.0;
    int kth = -1;
    for (auto it = near_begin; it != near_end; ++it) {
      const double d2 = (points[*it] - origin).squaredNorm();
      if (d2 > kth_d2 || (d2 == kth_d2 && *it > kth)) {
        kth_d2 = d2;
        kth = *it;
      }
    }
    for (int i : added) {
      const double d2 = (points[i] - origin).squaredNorm();
      if (d2 < kth_d2 || (d2 == kth_d2 && i < kth)) {
        same_nearest = false;
        break;
      }
    }
  }
  // The k nearest first, by index; `joining` then holds the points outside them that join the
  // rest, ascending.
  size_t k = kq;
  const std::vector<int>* joining = &added;
  if (same_nearest) {
    std::copy(near_begin, near_end, out.in_reach.begin());
  } else {
    // The k nearest by (distance, index), as MakeSeedProblem's cut takes them: among q's k
    // nearest and the added points (every other point in reach lies beyond q's k-th).
    struct Candidate {
      double d2;
      int index;
      bool operator<(const Candidate& o) const {
        return d2 < o.d2 || (d2 == o.d2 && index < o.index);
      }
    };
    thread_local std::vector<Candidate> candidates;
    candidates.clear();
    for (auto it = near_begin; it != near_end; ++it) {
      candidates.push_back({(points[*it] - origin).squaredNorm(), *it});
    }
    for (int i : added) candidates.push_back({(points[i] - origin).squaredNorm(), i});
    k = std::min(in_reach, nearest_ordered);
    if (k < candidates.size()) {
      std::nth_element(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(k),
                       candidates.end());
    }
    auto by_index = [](const Candidate& a, const Candidate& b) { return a.index < b.index; };
    std::sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(k), by_index);
    std::sort(candidates.begin() + static_cast<std::ptrdiff_t>(k), candidates.end(), by_index);
    for (size_t t = 0; t < k; ++t) out.in_reach[t] = candidates[t].index;
    thread_local std::vector<int> left_out;
    left_out.clear();
    for (size_t t = k; t < candidates.size(); ++t) left_out.push_back(candidates[t].index);
    joining = &left_out;
  }
  // The rest by index: q's rest without the removed, merged with the joining points.
  size_t w = k;
  auto j = joining->begin();
  for (auto it = near_end; it != q.in_reach.end(); ++it) {
    if (!removed.empty() && std::binary_search(removed.begin(), removed.end(), *it)) continue;
    while (j != joining->end() && *j < *it) out.in_reach[w++] = *j++;
    out.in_reach[w++] = *it;
  }
  while (j != joining->end()) out.in_reach[w++] = *j++;
  if (walls.tree.size() > 0) {
    out.walls_in_reach = WallsInReachSince(q.walls_in_reach, change, origin, reach, walls);
  }
  *p = std::move(out);
  return true;
}

// Polytope::ClipSegment of g against the box of half side `reach` about origin, face by face,
// in its arithmetic (a unit normal's dot product is the coordinate itself): the same answers,
// without making the box.
bool WallMeetsBox(const Vec3& origin, double reach, const Segment& g) {
  const Vec3 a = g.a - origin, dir = (g.b - origin) - a;
  double lo = 0.0, hi = 1.0;
  for (int d = 0; d < 3; ++d) {
    for (const double sign : {1.0, -1.0}) {
      const double num = reach - sign * a[d], den = sign * dir[d];
      if (den == 0.0) {
        if (num < 0.0) return false;
      } else if (den > 0.0) {
        hi = std::min(hi, num / den);
      } else {
        lo = std::max(lo, num / den);
      }
      if (lo > hi) return false;
    }
  }
  return true;
}

std::vector<int> WallsInReach(const Vec3& origin, double reach, const WallIndex& index) {
  std::vector<int> out;
  if (index.tree.size() == 0) return out;
  const Vec3 grow = Vec3::Constant(reach + index.max_half_length);
  thread_local std::vector<int> near;
  index.tree.WithinBox(origin - grow, origin + grow, &near);
  for (int i : near) {
    if (WallMeetsBox(origin, reach, index.walls[i])) out.push_back(i);
  }
  return out;
}

std::vector<int> WallsInReachSince(const std::vector<int>& before, const EvidenceChange& change,
                                   const Vec3& origin, double reach, const WallIndex& index) {
  if (!change.walls_comparable) return WallsInReach(origin, reach, index);
  // The tests WallsInReach makes: the midpoint in the box grown by the longest half wall (the
  // same length both runs), then the clip.
  const Vec3 grow = Vec3::Constant(reach + index.max_half_length);
  const Vec3 lo = origin - grow, hi = origin + grow;
  std::vector<int> out;
  out.reserve(before.size() + change.added_walls.size());
  auto b = before.begin();
  auto next_before = [&]() {
    while (b != before.end() && change.wall_now[*b] < 0) ++b;  // removed
    return b != before.end() ? change.wall_now[*b] : std::numeric_limits<int>::max();
  };
  for (int w : change.added_walls) {
    if (!InBox(index.midpoints[w], lo, hi) || !WallMeetsBox(origin, reach, index.walls[w])) {
      continue;
    }
    for (int x = next_before(); x < w; x = next_before()) {
      out.push_back(x);
      ++b;
    }
    out.push_back(w);
  }
  for (int x = next_before(); x != std::numeric_limits<int>::max(); x = next_before()) {
    out.push_back(x);
    ++b;
  }
  return out;
}

bool SameExtraFaces(const SeedProblem& a, const SeedProblem& b) {
  // Sizes first: Eigen's == of different sizes compares a prefix (or reads past one).
  return a.extra_A.rows() == b.extra_A.rows() && a.extra_b.size() == b.extra_b.size() &&
         a.extra_A == b.extra_A && a.extra_b == b.extra_b;
}

bool SameProblem(const SeedProblem& a, const Segments& walls_a, const SeedProblem& b,
                 const Segments& walls_b) {
  if (!(a.origin == b.origin && a.path_length == b.path_length && a.has_next == b.has_next &&
        (!a.has_next || a.next == b.next) && a.in_reach == b.in_reach &&
        a.walls_in_reach.size() == b.walls_in_reach.size() && SameExtraFaces(a, b) &&
        a.height_limits == b.height_limits)) {
    return false;
  }
  for (size_t t = 0; t < a.walls_in_reach.size(); ++t) {
    const Segment& x = walls_a[a.walls_in_reach[t]];
    const Segment& y = walls_b[b.walls_in_reach[t]];
    if (!(x.a == y.a && x.b == y.b)) return false;
  }
  return true;
}

Polytope SeedBounds(const SeedProblem& p, double h) {
  Polytope bounds = Polytope::Box(Vec3::Constant(-h), Vec3::Constant(h));
  for (int i = 0; i < p.extra_A.rows(); ++i)
    bounds.AddFace(p.extra_A.row(i).transpose(), p.extra_b(i));
  return bounds;
}

SeedOutcome SolveSeed(const SeedProblem& p, const Seed& seed, const Points& points,
                      const Segments& walls, int k_nearest, double h,
                      const InflationOptions& options, bool trace) {
  const auto t_seed = Clock::now();
  const Polytope bounds = SeedBounds(p, h);
  // The points centred on the seed, in a buffer the thread keeps.
  thread_local Points in_reach;
  in_reach.resize(p.in_reach.size());
  for (size_t t = 0; t < p.in_reach.size(); ++t) in_reach[t] = points[p.in_reach[t]] - p.origin;
  thread_local Segments walls_in_reach;
  walls_in_reach.resize(p.walls_in_reach.size());
  for (size_t t = 0; t < p.walls_in_reach.size(); ++t) {
    const Segment& g = walls[p.walls_in_reach[t]];
    walls_in_reach[t] = {g.a - p.origin, g.b - p.origin};
  }
  const size_t k = std::min(in_reach.size(), static_cast<size_t>(k_nearest));
  const Points near(in_reach.begin(), in_reach.begin() + k);
  const auto t_inflate = Clock::now();
  InflationTrace inflation_trace;
  const Vec3* next = p.has_next ? &p.next : nullptr;
  const InflationResult r =
      trace ? InflateRegionTraced(Vec3::Zero(), next, bounds, near, in_reach, walls_in_reach,
                                  options, &inflation_trace)
            : InflateRegion(Vec3::Zero(), next, bounds, near, in_reach, walls_in_reach, options);
  const double inflate_s = Seconds(t_inflate);
  SeedOutcome out = FinishSeed(p, seed, r, h, options);
  out.work.seeds = 1;
  out.work.rounds = r.iterations;
  out.work.newton_iterations = r.newton_iterations;
  out.work.obstacles_tested = r.obstacles_tested;
  out.work.inflate_s = inflate_s;
  if (trace) {
    out.inflation = r;
    out.trace = std::move(inflation_trace);
    // The obstacles the faces were made for: the rounds number the k nearest points and then
    // the walls, the repair passes every point in reach and then the walls.
    auto generators = [&](const std::vector<InflationTrace::Round>& rounds, size_t points) {
      for (const InflationTrace::Round& round : rounds) {
        for (const InflationTrace::Face& f : round.faces) {
          const size_t o = static_cast<size_t>(f.obstacle);
          if (o < points) {
            out.generator_points.push_back(p.in_reach[o]);
          } else {
            out.generator_walls.push_back(walls[p.walls_in_reach[o - points]]);
          }
        }
      }
    };
    generators(out.trace.rounds, k);
    generators(out.trace.repairs, p.in_reach.size());
    std::sort(out.generator_points.begin(), out.generator_points.end());
  }
  out.region.time_s = Seconds(t_seed);
  return out;
}

SeedOutcome FinishSeed(const SeedProblem& p, const Seed& seed, const InflationResult& r, double h,
                       const InflationOptions& options) {
  SeedOutcome out;
  out.status = r.status;
  out.message = r.message;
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
  region.time_s = out.work.mesh_s;
  return out;
}

bool ReplaySeed(const SeedProblem& q, const Segments& walls_q, const SeedOutcome& old,
                const SeedProblem& p, const Segments& walls_p, const EvidenceChange& change,
                const Seed& seed, const Points& points, int k_nearest, double h,
                const InflationOptions& options, SeedOutcome* out, bool* refinished) {
  if (!old.trace.complete || old.status == RegionStatus::kSeedBlocked) return false;
  if (!(q.origin == p.origin && q.path_length == p.path_length && q.has_next == p.has_next &&
        (!q.has_next || q.next == p.next) && SameExtraFaces(q, p))) {
    return false;
  }
  if (!change.walls_in_order && !p.walls_in_reach.empty()) return false;
  const size_t k = static_cast<size_t>(k_nearest);
  const size_t kq = std::min(q.in_reach.size(), k), kp = std::min(p.in_reach.size(), k);
  // No obstacle a face was made for may leave.
  auto is_generator = [&](int i) {
    return std::binary_search(old.generator_points.begin(), old.generator_points.end(), i);
  };
  auto is_generator_wall = [&](const Segment& g) {
    for (const Segment& w : old.generator_walls) {
      if (w.a == g.a && w.b == g.b) return true;
    }
    return false;
  };
  // The k nearest, before and after (each by index): who joined, and whether a face's left.
  InflationChange c;
  {
    size_t i = 0, j = 0;
    while (i < kq || j < kp) {
      if (j == kp || (i < kq && q.in_reach[i] < p.in_reach[j])) {
        if (is_generator(q.in_reach[i])) return false;
        ++i;
      } else if (i == kq || p.in_reach[j] < q.in_reach[i]) {
        c.added_obstacles.push_back(points[p.in_reach[j]] - p.origin);
        ++j;
      } else {
        ++i;
        ++j;
      }
    }
  }
  // Every point in reach: the kept points added or removed since (few) that the problems hold.
  auto holds = [&](const SeedProblem& s, int i) {
    const size_t ks = std::min(s.in_reach.size(), k);
    return std::binary_search(s.in_reach.begin(), s.in_reach.begin() + ks, i) ||
           std::binary_search(s.in_reach.begin() + ks, s.in_reach.end(), i);
  };
  for (int i : change.added_kept) {
    if (holds(p, i)) c.added_certified.push_back(points[i] - p.origin);
  }
  for (int i : change.removed_kept) {
    if (!holds(q, i)) continue;
    if (is_generator(i)) return false;  // a repair face's
    c.removed_certified_points.push_back(points[i] - p.origin);
  }
  // Walls in reach that joined or left (both lists ascending).
  size_t removed_walls = 0;
  {
    size_t t = 0;
    for (int w : change.added_walls) {
      while (t < p.walls_in_reach.size() && p.walls_in_reach[t] < w) ++t;
      if (t < p.walls_in_reach.size() && p.walls_in_reach[t] == w) {
        c.added_segments.push_back({walls_p[w].a - p.origin, walls_p[w].b - p.origin});
      }
    }
    t = 0;
    for (int w : change.removed_walls) {
      while (t < q.walls_in_reach.size() && q.walls_in_reach[t] < w) ++t;
      if (t < q.walls_in_reach.size() && q.walls_in_reach[t] == w) {
        if (is_generator_wall(walls_q[w])) return false;
        c.removed_segments = true;
        ++removed_walls;
      }
    }
  }
  c.points_checked = static_cast<int>(p.in_reach.size());
  c.segments_checked = static_cast<int>(p.walls_in_reach.size());
  // The change accounts for every point and wall in reach (a box test rounded otherwise than the
  // gathering's would show here): else inflate afresh.
  if (p.in_reach.size() + c.removed_certified_points.size() !=
          q.in_reach.size() + c.added_certified.size() ||
      p.walls_in_reach.size() + removed_walls !=
          q.walls_in_reach.size() + c.added_segments.size()) {
    return false;
  }
  const Polytope& P = old.inflation.polytope;
  c.min_clearance = [&]() {
    double m = std::numeric_limits<double>::infinity();
    for (int i : p.in_reach) m = std::min(m, P.SignedViolation(points[i] - p.origin));
    return m;
  };
  Certificate certificate;
  if (!ReplayHolds(old.trace, old.inflation, Vec3::Zero(), p.has_next ? &p.next : nullptr,
                   SeedBounds(p, h), c, options, &certificate)) {
    return false;
  }
  *refinished = !(p.height_limits == q.height_limits);
  // The old outcome (its trace and the obstacles its faces were made for, which later replays
  // check removals against), with its certificate brought up to date and, where the local
  // ceilings changed, the region finished afresh from the same inflation.
  *out = old;
  out->inflation.certificate = certificate;
  if (*refinished) {
    SeedOutcome finished = FinishSeed(p, seed, out->inflation, h, options);
    out->region = std::move(finished.region);
    out->height_faces = finished.height_faces;
    out->work = finished.work;
  } else {
    out->region.certificate = certificate;
  }
  return true;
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
