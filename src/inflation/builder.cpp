#include "navspace/builder.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/kdtree_internal.h"
#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"
#include "navspace/geometry/vertices.h"
#include "navspace/seeding/seeds.h"
#include "seeding/path_internal.h"

namespace navspace {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

void CheckFinite(const Points& points, const Trajectory& trajectory) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw InputError("map point " + std::to_string(i) + " is not finite");
    }
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (!trajectory[i].position.allFinite()) {
      throw InputError("trajectory pose " + std::to_string(i) + " is not finite");
    }
  }
}

Polytope Translate(const Polytope& P, const Vec3& by) {
  return Polytope(P.A(), P.b() + P.A() * by);
}

}  // namespace

void BuildOptions::Validate() const {
  filters.Validate();
  inflation.Validate();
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
}

MapScale EstimateScale(const Points& points, const Trajectory& trajectory) {
  if (points.empty()) throw InputError("no map points");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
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

FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options, BuildReport* report_out) {
  const auto t_start = Clock::now();
  options.Validate();
  if (points.empty()) throw InputError("no map points: the cloud is empty");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  CheckFinite(points, trajectory);

  BuildReport report;
  report.scale = EstimateScale(points, trajectory);

  // 1. Filters.
  auto t = Clock::now();
  const std::vector<int> kept_idx =
      FilterPoints(points, trajectory, report.scale, options.filters, &report.filters);
  FreeSpaceMap map;
  map.trajectory = trajectory;
  map.margin = options.inflation.margin;
  map.obstacles.reserve(kept_idx.size());
  for (int i : kept_idx) map.obstacles.push_back(points[i]);
  report.filter_s = Seconds(t);
  if (map.obstacles.empty()) {
    const FilterReport& f = report.filters;
    throw InputError("every map point was filtered away (" + std::to_string(f.input_points) +
                     " in: statistical removed " + std::to_string(f.removed_statistical) +
                     ", trajectory " + std::to_string(f.removed_trajectory) + ", clearance " +
                     std::to_string(f.removed_clearance) + ")");
  }

  // 2. Seeds.
  t = Clock::now();
  report.seed_spacing = options.seed_spacing.value_or(report.scale.local);
  report.box_half_extent = options.box_half_extent.value_or(std::max(
      {3.0 * report.scale.local, report.scale.spread, 1.5 * report.seed_spacing}));
  const std::vector<Seed> seeds = PlaceSeeds(trajectory, report.seed_spacing);
  report.seeds = static_cast<int>(seeds.size());
  report.seeding_s = Seconds(t);

  // 3-4. Inflation per seed, in parallel, each in coordinates centred on its seed.
  t = Clock::now();
  const internal::KdTree tree(map.obstacles);
  std::vector<InflationResult> results(seeds.size());
  std::vector<double> times(seeds.size(), 0.0);
  const double h = report.box_half_extent;
  const double search_radius = std::sqrt(3.0) * h + options.inflation.margin;
  auto grow = [&](size_t s) {
    const auto t_seed = Clock::now();
    const Vec3 origin = seeds[s].position;
    Points near;
    for (int i : tree.Nearest(origin, static_cast<size_t>(options.k_nearest))) {
      near.push_back(map.obstacles[i] - origin);
    }
    Points in_box;
    const double reach = h + options.inflation.margin;
    for (int i : tree.WithinRadius(origin, search_radius)) {
      const Vec3 p = map.obstacles[i] - origin;
      if (p.cwiseAbs().maxCoeff() <= reach) in_box.push_back(p);
    }
    const Polytope bounds = Polytope::Box(Vec3::Constant(-h), Vec3::Constant(h));
    Vec3 next;
    const Vec3* next_ptr = nullptr;
    if (s + 1 < seeds.size()) {
      next = seeds[s + 1].position - origin;
      next_ptr = &next;
    }
    results[s] = InflateRegion(Vec3::Zero(), next_ptr, bounds, near, in_box, options.inflation);
    times[s] = Seconds(t_seed);
  };
  report.num_threads = options.num_threads > 0
                           ? options.num_threads
                           : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(report.num_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, seeds.size()), [&](const auto& range) {
      for (size_t s = range.begin(); s != range.end(); ++s) grow(s);
    });
  });
  report.inflation_s = Seconds(t);

  // 5. Vertices and facets, back in map coordinates.
  t = Clock::now();
  std::vector<int> region_of_seed(seeds.size(), -1);
  for (size_t s = 0; s < seeds.size(); ++s) {
    InflationResult& r = results[s];
    if (r.status == RegionStatus::kSeedBlocked) {
      report.blocked.push_back(static_cast<int>(s));
      continue;
    }
    const Vec3 origin = seeds[s].position;
    Region region;
    region.id = static_cast<int>(map.regions.size());
    region.seed = origin;
    region.path_length = seeds[s].path_length;
    const PolytopeMesh mesh = ComputePolytopeMesh(r.polytope, r.ellipsoid.d);
    region.vertices.reserve(mesh.vertices.size());
    for (const Vec3& v : mesh.vertices) region.vertices.push_back(v + origin);
    region.triangles = mesh.triangles;
    region.polytope = Translate(r.polytope, origin);
    region.ellipsoid = {r.ellipsoid.C, r.ellipsoid.d + origin};
    region.status = r.status;
    region.iterations = r.iterations;
    region.obstacle_points = r.active_points + r.repair_faces;
    region.contains_next_seed = r.contains_next_seed;
    region.certificate = r.certificate;
    region.time_s = times[s];
    report.certified_regions += region.certificate.certified();
    report.certificate_violations += region.certificate.violations;
    region_of_seed[s] = region.id;
    map.regions.push_back(std::move(region));
  }
  report.blocked_seeds = static_cast<int>(report.blocked.size());
  report.regions = static_cast<int>(map.regions.size());
  report.mesh_s = Seconds(t);

  // 6. Adjacency: non-empty intersection, tested where vertex bounding boxes overlap.
  t = Clock::now();
  std::vector<Eigen::AlignedBox3d> boxes(map.regions.size());
  for (size_t i = 0; i < map.regions.size(); ++i) {
    for (const Vec3& v : map.regions[i].vertices) boxes[i].extend(v);
  }
  const double touch = 1e-9 * report.scale.local;
  for (size_t i = 0; i < map.regions.size(); ++i) {
    for (size_t j = i + 1; j < map.regions.size(); ++j) {
      if (!boxes[i].intersects(boxes[j])) continue;
      const Vec3 origin = map.regions[i].seed;
      // Quick accept: an ellipsoid centre deep inside both regions holds a ball inside both.
      const Region& ri = map.regions[i];
      const Region& rj = map.regions[j];
      const double depth_ij = std::min(-ri.polytope.SignedViolation(rj.ellipsoid.d),
                                       -rj.polytope.SignedViolation(rj.ellipsoid.d));
      const double depth_ji = std::min(-ri.polytope.SignedViolation(ri.ellipsoid.d),
                                       -rj.polytope.SignedViolation(ri.ellipsoid.d));
      if (std::max(depth_ij, depth_ji) > touch ||
          IntersectionDeeperThan(Translate(map.regions[i].polytope, -origin),
                                 Translate(map.regions[j].polytope, -origin), Vec3::Zero(),
                                 touch)) {
        map.adjacency.emplace_back(static_cast<int>(i), static_cast<int>(j));
        if (j == i + 1) ++report.consecutive_overlaps;
      }
    }
  }
  report.consecutive_pairs = std::max(0, report.regions - 1);
  report.adjacency_pairs = static_cast<int>(map.adjacency.size());
  report.adjacency_s = Seconds(t);
  report.total_s = Seconds(t_start);
  if (report_out) *report_out = std::move(report);
  return map;
}

}  // namespace navspace
