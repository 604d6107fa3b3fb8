// Inflation per seed as k grows, and the whole pipeline on the built-in world.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <random>

#include "corridor_scene.h"
#include "navspace/filtering/filters.h"
#include "navspace/pipeline/build.h"
#include "navspace/inflation/iris.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/world/synthetic_world.h"

// Heap accounting for the memory counters: current and peak bytes allocated through new.
namespace {
std::atomic<long long> g_current{0}, g_peak{0};
void Account(long long delta) {
  const long long now = g_current.fetch_add(delta) + delta;
  long long peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
}
}  // namespace
void* operator new(std::size_t n) {
  void* p = std::malloc(n + 16);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  Account(static_cast<long long>(n));
  return static_cast<char*>(p) + 16;
}
void operator delete(void* p) noexcept {
  if (!p) return;
  char* base = static_cast<char*>(p) - 16;
  Account(-static_cast<long long>(*reinterpret_cast<std::size_t*>(base)));
  std::free(base);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

namespace {

// One seed in a corridor with k points in its box.
void BM_InflateSeed(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const navspace::test::CorridorScene s = navspace::test::MakeCorridor(7, 4 * k, 3.0);
  const navspace::Vec3 seed(1.5, 0.0, 1.0);
  navspace::Points pts;
  for (const auto& p : s.points) pts.push_back(p - seed);
  const auto box =
      navspace::Polytope::Box(navspace::Vec3::Constant(-1.5), navspace::Vec3::Constant(1.5));
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) order.emplace_back(pts[i].norm(), i);
  std::sort(order.begin(), order.end());
  navspace::Points near;
  for (int i = 0; i < k && i < static_cast<int>(order.size()); ++i)
    near.push_back(pts[order[i].second]);
  const navspace::Vec3 next(0.5, 0.0, 0.0);
  for (auto _ : state) {
    auto r = navspace::InflateRegion(navspace::Vec3::Zero(), &next, box, near, near);
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(near.size());
}
BENCHMARK(BM_InflateSeed)
    ->Arg(100)
    ->Arg(300)
    ->Arg(1000)
    ->Arg(3000)
    ->Arg(10000)
    ->Unit(benchmark::kMicrosecond);

// Every stage of the build, in milliseconds (as report.json's timings_s; the last iteration's,
// as the other counters).
void StageCounters(benchmark::State& state, const navspace::BuildReport& rep) {
  const std::pair<const char*, double> stages[] = {
      {"ms_filter", rep.filter_s},       {"ms_carve", rep.carve_s},
      {"ms_seeding", rep.seeding_s},     {"ms_inflation", rep.inflation_s},
      {"ms_adjacency", rep.adjacency_s}, {"ms_total", rep.total_s}};
  for (const auto& [name, s] : stages) {
    state.counters[name] = 1e3 * s;
  }
}

// A built-in world from loaded points to certified regions; second argument 1 for the
// occupied policy (carving included), 0 for the free one (the paper's pipeline).
void BuildWorld(benchmark::State& state, const char* name) {
  const navspace::SyntheticWorld w = navspace::MakeBuiltInWorld(name, 1);
  navspace::BuildOptions o;
  o.num_threads = static_cast<int>(state.range(0));
  o.unknown = state.range(1) ? navspace::UnknownPolicy::kOccupied : navspace::UnknownPolicy::kFree;
  for (auto _ : state) {
    navspace::BuildReport rep;
    auto map = navspace::BuildFreeSpace(w.map, w.trajectory, o, &rep);
    benchmark::DoNotOptimize(map);
    StageCounters(state, rep);
    state.counters["regions"] = rep.regions;
    state.counters["ms_per_seed_inflation"] = 1e3 * rep.inflation_s / std::max(1, rep.seeds);
    // The per-seed breakdown: rounds, Newton steps, obstacles tested, and the time (summed over
    // threads) in the inflation (with certificate and repair) and in the mesh.
    const navspace::BuildReport::SeedWork& sw = rep.seed_work;
    const double n = std::max(1, sw.seeds);
    state.counters["rounds"] = sw.rounds / n;
    state.counters["newton"] = sw.newton_iterations / n;
    state.counters["tested"] = sw.obstacles_tested / n;
    state.counters["us_inflate"] = 1e6 * sw.inflate_s / n;
    state.counters["us_mesh"] = 1e6 * sw.mesh_s / n;
  }
}
void BM_BuildBuiltInWorld(benchmark::State& state) { BuildWorld(state, "square_loop"); }
void BM_BuildTwoLoopsWorld(benchmark::State& state) { BuildWorld(state, "two_loops"); }
BENCHMARK(BM_BuildTwoLoopsWorld)
    ->ArgNames({"threads", "occupied"})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildBuiltInWorld)
    ->ArgNames({"threads", "occupied"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);

// The real ORB-SLAM2 map from ../shared/data, loaded points to certified regions.
void BM_BuildOrbSlam2Map(benchmark::State& state) {
  const std::string dir = NAVSPACE_SHARED_DATA_DIR "/orbslam2_mono_keyframes_mappoints/";
  if (!std::filesystem::exists(dir)) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const navspace::MapPoints pts = navspace::ReadMapPoints(dir + "MapPointsInKeyFrames.txt");
  const navspace::Trajectory traj = navspace::ReadTrajectory(dir + "KeyFrameTrajectory.txt");
  navspace::BuildOptions o;
  o.num_threads = static_cast<int>(state.range(0));
  o.unknown = state.range(1) ? navspace::UnknownPolicy::kOccupied : navspace::UnknownPolicy::kFree;
  for (auto _ : state) {
    navspace::BuildReport rep;
    auto map = navspace::BuildFreeSpace(pts, traj, o, &rep);
    benchmark::DoNotOptimize(map);
    StageCounters(state, rep);
    state.counters["regions"] = rep.regions;
  }
}
BENCHMARK(BM_BuildOrbSlam2Map)
    ->ArgNames({"threads", "occupied"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);

// The filters alone (ms_filter of the builds), on the built-in world (0), the ORB-SLAM2 map (1)
// and a 16k-point corridor (2); each filter timed on its own (ms_statistical, ms_trajectory,
// ms_clearance: the input of the whole chain) and the chain as the pipeline runs it (ms_all).
void BM_Filters(benchmark::State& state) {
  navspace::Points points;
  navspace::Trajectory traj;
  const int which = static_cast<int>(state.range(0));
  if (which == 0) {
    const navspace::SyntheticWorld w = navspace::MakeBuiltInWorld("square_loop", 1);
    points = w.map.points;
    traj = w.trajectory;
  } else if (which == 1) {
    const std::string dir = NAVSPACE_SHARED_DATA_DIR "/orbslam2_mono_keyframes_mappoints/";
    if (!std::filesystem::exists(dir)) {
      state.SkipWithError("../shared/data not found");
      return;
    }
    points = navspace::ReadMapPoints(dir + "MapPointsInKeyFrames.txt").points;
    traj = navspace::ReadTrajectory(dir + "KeyFrameTrajectory.txt");
  } else {
    const navspace::test::CorridorScene s = navspace::test::MakeCorridor(5, 16000, 40.0);
    points = s.points;
    traj = s.trajectory;
  }
  const int threads = static_cast<int>(state.range(1));
  const navspace::MapScale scale = navspace::EstimateScale(points, traj);
  navspace::FilterOptions all;
  auto only = [&](int f) {
    navspace::FilterOptions o;
    o.statistical_outlier_removal = f == 0;
    o.trajectory_filter = f == 1;
    o.clearance_filter = f == 2;
    // Each alone resolves the lengths as the chain does.
    const navspace::FilterOptions r = navspace::ResolveFilterOptions(all, scale);
    o.trajectory_distance = r.trajectory_distance;
    o.swept_radius = r.swept_radius;
    return o;
  };
  const char* names[] = {"ms_statistical", "ms_trajectory", "ms_clearance"};
  for (auto _ : state) {
    for (int f = 0; f < 3; ++f) {
      const auto t = std::chrono::steady_clock::now();
      navspace::FilterReport rep;
      auto kept = navspace::FilterPoints(points, traj, scale, only(f), &rep, threads);
      benchmark::DoNotOptimize(kept);
      state.counters[names[f]] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
    }
    const auto t = std::chrono::steady_clock::now();
    navspace::FilterReport rep;
    auto kept = navspace::FilterPoints(points, traj, scale, all, &rep, threads);
    benchmark::DoNotOptimize(kept);
    state.counters["ms_all"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
    state.counters["points"] = static_cast<double>(points.size());
    state.counters["kept"] = rep.kept_points;
  }
}
BENCHMARK(BM_Filters)
    ->ArgNames({"map", "threads"})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond);

// As the map grows: a corridor of growing length at constant point density. Time per seed
// should stay flat and peak heap per point constant (memory linear in the number of points).
void BM_BuildGrowingMap(benchmark::State& state) {
  const double length = static_cast<double>(state.range(0));
  const navspace::test::CorridorScene s =
      navspace::test::MakeCorridor(5, static_cast<int>(400 * length), length);
  navspace::BuildOptions o;
  o.num_threads = 1;
  o.unknown = navspace::UnknownPolicy::kFree;  // the inflation's scaling, without carving
  o.seed_spacing = 0.5;
  o.box_half_extent = 1.5;
  o.filters.trajectory_distance = 3.0;
  o.filters.swept_radius = 0.2;
  long long peak = 0;
  int seeds = 1;
  for (auto _ : state) {
    g_peak = g_current.load();
    const long long before = g_current.load();
    navspace::BuildReport rep;
    auto map = navspace::BuildFreeSpace(s.points, s.trajectory, o, &rep);
    benchmark::DoNotOptimize(map);
    peak = g_peak.load() - before;
    seeds = std::max(1, rep.seeds);
  }
  state.counters["points"] = static_cast<double>(s.points.size());
  state.counters["peak_bytes_per_point"] = static_cast<double>(peak) / s.points.size();
  state.counters["us_per_seed"] =
      benchmark::Counter(static_cast<double>(seeds), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}
// 4k to 32k points, repeated; 128k, 500k and 1M points once each (12 s for 1M).
BENCHMARK(BM_BuildGrowingMap)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildGrowingMap)
    ->Arg(320)
    ->Arg(1250)
    ->Arg(2500)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
