// The observed-free carve alone (viewing rays, swept path, frontier) on the built-in worlds, with
// the observations the world lists and without them (viewers inferred by geometry, as for a
// plain point cloud and trajectory).
#include <benchmark/benchmark.h>

#include "navspace/builder.h"
#include "navspace/carving/observed_free.h"
#include "navspace/world/synthetic_world.h"

namespace {

void BM_Carve(benchmark::State& state) {
  const char* name = state.range(0) ? "two_loops" : "square_loop";
  const navspace::SyntheticWorld w = navspace::MakeBuiltInWorld(name, 1);
  navspace::MapPoints map = w.map;
  if (!state.range(1)) map.observations.clear();
  const navspace::MapScale scale = navspace::EstimateScale(map.points, w.trajectory);
  navspace::FilterOptions f;
  f.robot_radius = 0.5 * scale.local;  // as the builder resolves it under the occupied policy
  const std::vector<int> kept = navspace::FilterPoints(map.points, w.trajectory, scale, f, nullptr);
  const navspace::VerticalEstimate vertical = navspace::EstimateVertical(map.points, w.trajectory, scale);
  navspace::ObservedFreeOptions o;
  o.robot_radius = *f.robot_radius;
  o.num_threads = static_cast<int>(state.range(2));
  navspace::ObservedFreeReport report;
  for (auto _ : state) {
    const navspace::ObservedFreeMap m =
        navspace::BuildObservedFree(map, kept, w.trajectory, vertical, scale, o, &report);
    benchmark::DoNotOptimize(m.FrontierWalls());
  }
  state.counters["rays"] = report.rays;
  state.counters["free_area"] = report.free_area;
}
BENCHMARK(BM_Carve)
    ->ArgNames({"two_loops", "observations", "threads"})
    ->Args({0, 1, 2})->Args({0, 0, 2})->Args({1, 1, 2})->Args({1, 0, 2})->Args({0, 0, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
