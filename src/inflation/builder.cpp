#include "navspace/builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"
#include "navspace/geometry/mvie.h"
#include "navspace/geometry/vertices.h"
#include "navspace/seeding/seeds.h"
#include "navspace/structure/body_frame.h"
#include "inflation/builder_internal.h"
#include "seeding/path_internal.h"

namespace navspace {
namespace {

using internal::Clock;
using internal::Seconds;
using internal::Translate;

}  // namespace

void BuildOptions::Validate() const {
  filters.Validate();
  inflation.Validate();
  vertical.Validate();
  observed_free.Validate();
  if (seed_spacing && (!(*seed_spacing > 0.0) || !std::isfinite(*seed_spacing))) {
    throw OptionError("seed_spacing", std::to_string(*seed_spacing),
                      "seed_spacing > 0 and finite, or auto");
  }
  if (box_half_extent && (!(*box_half_extent > 0.0) || !std::isfinite(*box_half_extent))) {
    throw OptionError("box_half_extent", std::to_string(*box_half_extent),
                      "box_half_extent > 0 and finite, or auto");
  }
  if (k_nearest < 1 || k_nearest > 1000000) {
    throw OptionError("k_nearest", std::to_string(k_nearest), "1 <= k_nearest <= 1000000");
  }
  if (num_threads < 0 || num_threads > 1024) {
    throw OptionError("num_threads", std::to_string(num_threads), "0 <= num_threads <= 1024");
  }
  if (max_seeds < 1 || max_seeds > 10000000) {
    throw OptionError("max_seeds", std::to_string(max_seeds), "1 <= max_seeds <= 10000000");
  }
}

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

// The element with the largest coordinate (for the message), and that coordinate.
std::string LargestCoordinate(const Points& points, const Trajectory& trajectory, double* largest) {
  std::string where;
  *largest = -1.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double a = points[i].cwiseAbs().maxCoeff();
    if (a > *largest) {
      *largest = a;
      where = "map point " + std::to_string(i);
    }
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const double a = trajectory[i].position.cwiseAbs().maxCoeff();
    if (a > *largest) {
      *largest = a;
      where = "trajectory pose " + std::to_string(i);
    }
  }
  return where;
}

}  // namespace

void CheckMapExtent(const Points& points, const Trajectory& trajectory) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  for (const Pose& p : trajectory) box.extend(p.position);
  const double extent = (box.max() - box.min()).cwiseAbs().maxCoeff();
  if (!(extent <= kMaxMapExtent)) {
    double largest = 0.0;
    const std::string where = LargestCoordinate(points, trajectory, &largest);
    throw InputError("the map spans " + Num(extent) + " map units (points and trajectory), beyond the " +
                     Num(kMaxMapExtent) + " navspace supports; the largest coordinate is " + Num(largest) +
                     " (" + where + "): other units, or a far outlier or broken pose?");
  }
}

void CheckMapScale(const Points& points, const Trajectory& trajectory, const MapScale& scale) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  const double points_extent = box.diagonal().norm();
  if (!(scale.local >= kMinLocalScale)) {
    throw InputError("map too small for navspace's tolerances: its local scale (median distance from a pose to "
                     "its 10th nearest point) is " + Num(scale.local) + " map units, below " + Num(kMinLocalScale) +
                     ": give the coordinates in smaller units (metres rather than kilometres)");
  }
  double largest = 0.0;
  const std::string where = LargestCoordinate(points, trajectory, &largest);
  if (!(largest <= kMaxCoordinateOverScale * scale.local)) {
    throw InputError("map too large for its detail: coordinates reach " + Num(largest) + " map units (" + where +
                     ") against a local scale of " + Num(scale.local) + ", more than " + Num(kMaxCoordinateOverScale) +
                     " times it: subtract an offset (the first pose, say) from points and trajectory");
  }
  if (points_extent > 0.0 && scale.local > points_extent) {
    throw InputError("the trajectory lies far from the map points: its poses are typically " + Num(scale.local) +
                     " map units from their 10th nearest point, beyond the points' whole extent (" +
                     Num(points_extent) + "): are points and trajectory in the same frame and units?");
  }
  if (trajectory.size() >= 3) {
    std::vector<double> steps;
    for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
      steps.push_back((trajectory[i + 1].position - trajectory[i].position).norm());
    }
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median_step = sorted[sorted.size() / 2];
    for (size_t i = 0; i < steps.size(); ++i) {
      if (steps[i] > points_extent && steps[i] > 100.0 * median_step) {
        throw InputError("trajectory pose " + std::to_string(i + 1) + " lies " + Num(steps[i]) +
                         " map units from pose " + std::to_string(i) + ": beyond the map points' extent (" +
                         Num(points_extent) + ") and " + Num(steps[i] / std::max(median_step, 1e-300)) +
                         " times the median step; a broken pose? Remove it, or split the trajectory there");
      }
    }
  }
}

MapScale EstimateScale(const Points& points, const Trajectory& trajectory) {
  if (points.empty()) throw InputError("no map points");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  CheckMapExtent(points, trajectory);
  auto median = [](std::vector<double>* v) {
    std::nth_element(v->begin(), v->begin() + v->size() / 2, v->end());
    return (*v)[v->size() / 2];
  };
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  const double fallback = std::max(box.diagonal().norm() * 0.05, 1e-6);
  MapScale scale;
  {
    const internal::KdTree tree(points);
    constexpr size_t kNeighbour = 10;
    constexpr size_t kMaxSamples = 256;
    const size_t stride = std::max<size_t>(1, trajectory.size() / kMaxSamples);
    std::vector<double> d;
    for (size_t i = 0; i < trajectory.size(); i += stride) {
      std::vector<double> d2;
      tree.Nearest(trajectory[i].position, kNeighbour, &d2);
      d.push_back(std::sqrt(d2.back()));
    }
    scale.local = median(&d);
  }
  {
    const Points path = internal::PathPositions(trajectory);
    const double step = std::max(1e-9, 0.25 * scale.local);
    const internal::PathSamples samples = internal::DensifyPath(path, step);
    const internal::KdTree sample_tree(samples.points);
    constexpr size_t kMaxPoints = 4096;
    const size_t stride = std::max<size_t>(1, points.size() / kMaxPoints);
    std::vector<double> d;
    for (size_t i = 0; i < points.size(); i += stride) {
      d.push_back(internal::DistanceToPath(path, sample_tree, samples, points[i]));
    }
    scale.spread = median(&d);
  }
  // Degenerate maps (the path runs through coincident points): fall back to the cloud's extent.
  if (!(scale.local > 0.0)) scale.local = fallback;
  if (!(scale.spread > 0.0)) scale.spread = fallback;
  return scale;
}

namespace internal {

void CheckInputs(const Points& points, const Trajectory& trajectory, const std::string& point,
                 const std::string& pose) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw InputError(point + " " + std::to_string(i) + " is not finite");
    }
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (!trajectory[i].position.allFinite()) {
      throw InputError(pose + " " + std::to_string(i) + " is not finite");
    }
    const double n = trajectory[i].orientation.norm();
    if (trajectory[i].has_orientation && !(std::abs(n - 1.0) <= 1e-6)) {
      throw InputError(pose + " " + std::to_string(i) +
                       " has an orientation that is not a rotation (quaternion norm " +
                       std::to_string(n) + ", expected 1)");
    }
  }
}

namespace {
Points Midpoints(const Segments& walls) {
  Points m;
  m.reserve(walls.size());
  for (const Segment& g : walls) m.push_back(0.5 * (g.a + g.b));
  return m;
}
}  // namespace

WallIndex::WallIndex(const Segments& w) : walls(w), midpoints(Midpoints(w)), tree(midpoints) {
  for (const Segment& g : walls) max_half_length = std::max(max_half_length, 0.5 * (g.b - g.a).norm());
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
    std::vector<int> near = walls.tree.WithinRadius(p.origin, std::sqrt(3.0) * reach + walls.max_half_length);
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
  for (int i = 0; i < p.extra_A.rows(); ++i) bounds.AddFace(p.extra_A.row(i).transpose(), p.extra_b(i));
  const size_t k = std::min(p.in_reach.size(), static_cast<size_t>(k_nearest));
  const Points near(p.in_reach.begin(), p.in_reach.begin() + k);
  const InflationResult r = InflateRegion(Vec3::Zero(), p.has_next ? &p.next : nullptr, bounds,
                                          near, p.in_reach, p.walls_in_reach, options);
  SeedOutcome out;
  out.status = r.status;
  out.message = r.message;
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
  std::vector<std::pair<int, int>> edges = p.height_limits.empty() ? std::vector<std::pair<int, int>>()
                                                                    : MeshEdges(mesh);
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
  region.contains_next_seed = r.contains_next_seed && (!p.has_next || polytope.Contains(p.next, 0.0));
  region.certificate = r.certificate;
  region.time_s = Seconds(t_seed);
  return out;
}

void AssembleMap(const std::vector<SeedOutcome>& outcomes, FreeSpaceMap* map, BuildReport* report) {
  map->regions.clear();
  report->blocked.clear();
  report->blocked_reasons.clear();
  report->certified_regions = 0;
  report->certificate_violations = 0;
  report->height_limit_faces = 0;
  for (size_t s = 0; s < outcomes.size(); ++s) {
    if (outcomes[s].status == RegionStatus::kSeedBlocked) {
      report->blocked.push_back(static_cast<int>(s));
      ++report->blocked_reasons[outcomes[s].message];
      continue;
    }
    Region region = outcomes[s].region;
    region.id = static_cast<int>(map->regions.size());
    report->certified_regions += region.certificate.certified();
    report->certificate_violations += region.certificate.violations;
    report->height_limit_faces += outcomes[s].height_faces;
    map->regions.push_back(std::move(region));
  }
  report->seeds = static_cast<int>(outcomes.size());
  report->blocked_seeds = static_cast<int>(report->blocked.size());
  report->regions = static_cast<int>(map->regions.size());
}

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
         b.polytope.ClipSegment(p, q, &b0, &b1, -2.0 * touch) && std::max(a0, b0) < std::min(a1, b1);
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

void ComputeAdjacency(double touch, int num_threads, FreeSpaceMap* map, BuildReport* report) {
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

std::vector<SeedOutcome> SolveSeedsInParallel(const std::vector<SeedProblem>& problems,
                                              const std::vector<Seed>& seeds,
                                              const std::vector<char>& todo, int k_nearest,
                                              double h, const InflationOptions& options,
                                              int num_threads, std::vector<SeedOutcome> outcomes) {
  outcomes.resize(problems.size());
  ParallelFor(problems.size(), num_threads, [&](size_t s) {
    if (todo[s]) outcomes[s] = SolveSeed(problems[s], seeds[s], k_nearest, h, options);
  });
  return outcomes;
}

std::vector<int> FilterOrThrow(const Points& points, const Trajectory& trajectory,
                               const MapScale& scale, const FilterOptions& options,
                               FilterReport* report) {
  std::vector<int> kept = FilterPoints(points, trajectory, scale, options, report);
  if (kept.empty()) {
    const FilterReport& f = *report;
    throw InputError("every map point was filtered away (" + std::to_string(f.input_points) +
                     " in: statistical removed " + std::to_string(f.removed_statistical) +
                     ", trajectory " + std::to_string(f.removed_trajectory) + ", clearance " +
                     std::to_string(f.removed_clearance) + ")");
  }
  return kept;
}

// The filter options with the policy's auto robot radius: regions kept inside seen space are
// smaller, so seeds come closer together and the swept path counts for more.
FilterOptions ResolvedFilters(const BuildOptions& options, const MapScale& scale) {
  FilterOptions f = options.filters;
  if (!f.robot_radius && options.unknown == UnknownPolicy::kOccupied) {
    f.robot_radius = 0.5 * scale.local;
  }
  return f;
}

std::vector<HeightLimit> HeightLimits(const VerticalEstimate& v, const Vec3& origin, double reach,
                                      double floor, double ceiling, double margin) {
  std::vector<HeightLimit> out;
  // The box's extent across up, along the tiles' axes, is at most sqrt(2) x its half side.
  const double up_origin = v.up.dot(origin);
  for (const VerticalEstimate::Patch& p : v.PatchesNear(origin, std::sqrt(2.0) * reach)) {
    const Vec3 corner = p.corner - origin + up_origin * v.up;  // at height 0
    if (p.ceiling_height < ceiling) out.push_back({corner, p.side1, p.side2, v.up, p.ceiling_height - margin - up_origin});
    if (p.floor_height > floor) out.push_back({corner, p.side1, p.side2, -v.up, -(p.floor_height + margin - up_origin)});
  }
  return out;
}

FreeSpaceMap RunPipeline(const MapPoints& input, const Trajectory& input_trajectory,
                         const BuildOptions& options, const PipelineState* previous,
                         PipelineState* state, std::vector<char>* recomputed, BuildReport* report) {
  const auto t_start = Clock::now();
  const Points& points = input.points;
  // 0. Orientations in the camera convention, whatever body frame the input was written in.
  report->body_frame = ResolveBodyFrame(input_trajectory, options.body_frame);
  const Trajectory trajectory = ToCameraFrame(input_trajectory, report->body_frame.frame);
  report->scale = EstimateScale(points, trajectory);
  CheckMapScale(points, trajectory, report->scale);
  report->unknown = options.unknown;

  // 1. Filters.
  auto t = Clock::now();
  const std::vector<int> kept_idx =
      FilterOrThrow(points, trajectory, report->scale, ResolvedFilters(options, report->scale),
                    &report->filters);
  FreeSpaceMap map;
  map.trajectory = trajectory;
  map.margin = options.inflation.margin;
  map.obstacles.reserve(kept_idx.size());
  for (int i : kept_idx) map.obstacles.push_back(points[i]);
  report->filter_s = Seconds(t);

  // 1b. Unknown space as occupied: the frontier of what the map has seen free, floor, ceiling.
  const double margin = options.inflation.margin;
  const Points& obstacles = map.obstacles;
  std::optional<VerticalEstimate> vertical;
  if (options.unknown == UnknownPolicy::kOccupied) {
    t = Clock::now();
    vertical = EstimateVertical(points, trajectory, report->scale, options.vertical);
    // A floor or ceiling given beyond the trajectory leaves every seed outside: say so.
    double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
    for (const Pose& pose : trajectory) {
      lowest = std::min(lowest, vertical->up.dot(pose.position));
      highest = std::max(highest, vertical->up.dot(pose.position));
    }
    if (options.vertical.ceiling_height && !(*options.vertical.ceiling_height > highest)) {
      throw OptionError("vertical.ceiling_height", Num(*options.vertical.ceiling_height),
                        "above the trajectory (its highest pose at height " + Num(highest) + ")");
    }
    if (options.vertical.floor_height && !(*options.vertical.floor_height < lowest)) {
      throw OptionError("vertical.floor_height", Num(*options.vertical.floor_height),
                        "below the trajectory (its lowest pose at height " + Num(lowest) + ")");
    }
    ObservedFreeOptions of = options.observed_free;
    of.robot_radius = report->filters.robot_radius;
    of.num_threads = options.num_threads;
    if (!of.cell_size) of.cell_size = 0.25 * report->scale.local;
    const ObservedFreeMap observed = BuildObservedFree(input, kept_idx, trajectory, *vertical,
                                                       report->scale, of, &report->observed_free);
    map.frontier_walls = observed.FrontierWalls();
    report->vertical = *vertical;
    report->frontier_walls = static_cast<int>(map.frontier_walls.size());
    report->carve_s = Seconds(t);
  }

  // 2. Seeds, and what each seed's region depends on.
  t = Clock::now();
  report->seed_spacing = options.seed_spacing.value_or(
      (options.unknown == UnknownPolicy::kOccupied ? 0.35 : 1.0) * report->scale.local);
  // With floor and ceiling bounding regions, the box may reach both from any seed between them.
  const double span = vertical ? vertical->HighestCeiling() - vertical->LowestFloor() : 0.0;
  Eigen::AlignedBox3d point_box;
  for (const Vec3& q : points) point_box.extend(q);
  const double points_extent = std::max(point_box.diagonal().norm(), report->scale.local);
  if (options.box_half_extent && *options.box_half_extent > points_extent) {
    throw OptionError("box_half_extent", Num(*options.box_half_extent),
                      "at most the extent of the map points (" + Num(points_extent) + " map units)");
  }
  report->box_half_extent = options.box_half_extent.value_or(std::min(
      points_extent, std::max({3.0 * report->scale.local, report->scale.spread, 1.5 * report->seed_spacing, span})));
  const double h = report->box_half_extent;
  {
    double length = 0.0;
    for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
      length += (trajectory[i + 1].position - trajectory[i].position).norm();
    }
    const double needed = std::floor(length / report->seed_spacing) + 2.0;
    if (needed > options.max_seeds) {
      throw OptionError("seed_spacing", Num(report->seed_spacing),
                        "at most max_seeds = " + std::to_string(options.max_seeds) + " seeds along the path, which is " +
                            Num(length) + " map units long and would need about " + Num(needed) +
                            ": a spacing of at least " + Num(length / (options.max_seeds - 1)) + ", or a larger max_seeds");
    }
  }
  const std::vector<Seed> seeds = PlaceSeeds(trajectory, report->seed_spacing);
  const KdTree tree(obstacles);
  const WallIndex walls(map.frontier_walls);
  state->problems.resize(seeds.size());
  recomputed->assign(seeds.size(), 1);
  report->num_threads = ResolveThreads(options.num_threads);
  ParallelFor(seeds.size(), report->num_threads, [&](size_t s) {
    state->problems[s] = MakeSeedProblem(seeds, s, tree, obstacles, walls, h, margin,
                                         static_cast<size_t>(options.k_nearest));
    if (vertical) {
      // Floor and ceiling of the seed's tile bound the region, `margin` inside them, where the
      // seed lies between; nearby tiles with a lower ceiling or higher floor limit it over them.
      SeedProblem& p = state->problems[s];
      const Vec3& up = vertical->up;
      const double height = up.dot(p.origin);
      const double floor = vertical->FloorAt(p.origin), ceiling = vertical->CeilingAt(p.origin);
      p.height_limits = HeightLimits(*vertical, p.origin, h + margin, floor, ceiling, margin);
      std::vector<std::pair<Vec3, double>> faces;
      if (height > floor + margin) faces.emplace_back(-up, height - floor - margin);
      if (height < ceiling - margin) faces.emplace_back(up, ceiling - margin - height);
      p.extra_A.resize(static_cast<Eigen::Index>(faces.size()), 3);
      p.extra_b.resize(static_cast<Eigen::Index>(faces.size()));
      for (size_t f = 0; f < faces.size(); ++f) {
        p.extra_A.row(f) = faces[f].first.transpose();
        p.extra_b(f) = faces[f].second;
      }
    }
    if (previous != nullptr && s < previous->problems.size()) {
      (*recomputed)[s] = !(state->problems[s] == previous->problems[s]);
    }
  });
  report->seeding_s = Seconds(t);

  // 3-5. Per seed, in parallel, in coordinates centred on the seed: inflate, certify, mesh.
  t = Clock::now();
  std::vector<SeedOutcome> outcomes = previous != nullptr ? previous->outcomes : std::vector<SeedOutcome>();
  outcomes.resize(seeds.size());
  state->outcomes = SolveSeedsInParallel(state->problems, seeds, *recomputed, options.k_nearest, h,
                                         options.inflation, report->num_threads, std::move(outcomes));
  report->inflation_s = Seconds(t);
  t = Clock::now();
  AssembleMap(state->outcomes, &map, report);
  report->assemble_s = Seconds(t);

  // 6. Adjacency: non-empty intersection, tested where vertex bounding boxes overlap.
  t = Clock::now();
  ComputeAdjacency(TouchTolerance(h), report->num_threads, &map, report);
  report->adjacency_s = Seconds(t);
  report->total_s = Seconds(t_start);
  return map;
}

}  // namespace internal

FreeSpaceMap BuildFreeSpace(const MapPoints& input, const Trajectory& trajectory,
                            const BuildOptions& options, BuildReport* report_out) {
  options.Validate();
  if (input.points.empty()) throw InputError("no map points: the cloud is empty");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  internal::CheckInputs(input.points, trajectory, "map point", "trajectory pose");
  CheckObservations(input, trajectory.size());  // under either policy
  BuildReport report;
  internal::PipelineState state;
  std::vector<char> recomputed;
  FreeSpaceMap map =
      internal::RunPipeline(input, trajectory, options, nullptr, &state, &recomputed, &report);
  if (report_out) *report_out = std::move(report);
  return map;
}

FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options, BuildReport* report_out) {
  MapPoints input;
  input.points = points;
  return BuildFreeSpace(input, trajectory, options, report_out);
}

const char* ToString(UnknownPolicy policy) {
  return policy == UnknownPolicy::kOccupied ? "occupied" : "free";
}

UnknownPolicy ParseUnknownPolicy(const std::string& name) {
  if (name == "free") return UnknownPolicy::kFree;
  if (name == "occupied") return UnknownPolicy::kOccupied;
  throw OptionError("unknown", name, "one of: free, occupied");
}

}  // namespace navspace
