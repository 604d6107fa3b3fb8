// Inflation per seed as k grows, and the whole pipeline on the built-in world.
#include <benchmark/benchmark.h>

#include <random>

#include "inflation/corridor_scene.h"
#include "navspace/builder.h"
#include "navspace/inflation/iris.h"
#include "navspace/world/synthetic_world.h"

namespace {

// One seed in a corridor with k points in its box.
void BM_InflateSeed(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const navspace::test::CorridorScene s = navspace::test::MakeCorridor(7, 4 * k, 3.0);
  const navspace::Vec3 seed(1.5, 0.0, 1.0);
  navspace::Points pts;
  for (const auto& p : s.points) pts.push_back(p - seed);
  const auto box = navspace::Polytope::Box(navspace::Vec3::Constant(-1.5), navspace::Vec3::Constant(1.5));
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) order.emplace_back(pts[i].norm(), i);
  std::sort(order.begin(), order.end());
  navspace::Points near;
  for (int i = 0; i < k && i < static_cast<int>(order.size()); ++i) near.push_back(pts[order[i].second]);
  const navspace::Vec3 next(0.5, 0.0, 0.0);
  for (auto _ : state) {
    auto r = navspace::InflateRegion(navspace::Vec3::Zero(), &next, box, near, near);
    benchmark::DoNotOptimize(r);
  }
  state.counters["points"] = static_cast<double>(near.size());
}
BENCHMARK(BM_InflateSeed)->Arg(100)->Arg(300)->Arg(1000)->Arg(3000)->Arg(10000)
    ->Unit(benchmark::kMicrosecond);

// The built-in world from loaded points to certified regions.
void BM_BuildBuiltInWorld(benchmark::State& state) {
  const navspace::SyntheticWorld w = navspace::MakeBuiltInWorld("square_loop", 1);
  navspace::BuildOptions o;
  o.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    navspace::BuildReport rep;
    auto map = navspace::BuildFreeSpace(w.map.points, w.trajectory, o, &rep);
    benchmark::DoNotOptimize(map);
    state.counters["regions"] = rep.regions;
    state.counters["ms_per_seed_inflation"] = 1e3 * rep.inflation_s / std::max(1, rep.seeds);
  }
}
BENCHMARK(BM_BuildBuiltInWorld)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
