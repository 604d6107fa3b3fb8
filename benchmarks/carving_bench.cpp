// The observed-free carve (viewing rays, swept path, frontier) on the built-in worlds, with the
// observations the world lists and without them (viewers inferred by geometry, as for a plain
// point cloud and trajectory): the carve alone, and the whole carve stage of the pipeline (the
// floor and ceiling estimate, the carve, the frontier walls), as the build report times it.
#include <benchmark/benchmark.h>

#include "navspace/pipeline/build.h"
#include "navspace/carving/observed_free.h"
#include "navspace/world/synthetic_world.h"

namespace {

const char* const kWorlds[] = {"square_loop", "two_loops", "high_hall"};

struct Input {
  navspace::MapPoints map;
  navspace::Trajectory trajectory;
  navspace::MapScale scale;
  std::vector<int> kept;
  navspace::ObservedFreeOptions options;
};

Input Prepare(const benchmark::State& state) {
  const navspace::SyntheticWorld w = navspace::MakeBuiltInWorld(kWorlds[state.range(0)], 1);
  Input in;
  in.map = w.map;
  if (!state.range(1)) in.map.observations.clear();
  in.trajectory = w.trajectory;
  in.scale = navspace::EstimateScale(in.map.points, in.trajectory);
  navspace::FilterOptions f;
  f.swept_radius = 0.5 * in.scale.local;  // as the builder resolves it under the occupied policy
  in.kept = navspace::FilterPoints(in.map.points, in.trajectory, in.scale, f, nullptr);
  in.options.swept_radius = *f.swept_radius;
  in.options.num_threads = static_cast<int>(state.range(2));
  return in;
}

void BM_Carve(benchmark::State& state) {
  const Input in = Prepare(state);
  const navspace::VerticalEstimate vertical =
      navspace::EstimateVertical(in.map.points, in.trajectory, in.scale);
  navspace::ObservedFreeReport report;
  for (auto _ : state) {
    const navspace::ObservedFreeMap m = navspace::BuildObservedFree(
        in.map, in.kept, in.trajectory, vertical, in.scale, in.options, &report);
    benchmark::DoNotOptimize(m.free_columns());
  }
  state.counters["rays"] = report.rays;
  state.counters["free_area"] = report.free_area;
}

void BM_CarveStage(benchmark::State& state) {
  const Input in = Prepare(state);
  for (auto _ : state) {
    const navspace::VerticalEstimate vertical =
        navspace::EstimateVertical(in.map.points, in.trajectory, in.scale);
    const navspace::ObservedFreeMap m = navspace::BuildObservedFree(
        in.map, in.kept, in.trajectory, vertical, in.scale, in.options, nullptr);
    benchmark::DoNotOptimize(m.FrontierWalls());
  }
}

#define NAVSPACE_CARVE_ARGS                      \
  ArgNames({"world", "observations", "threads"}) \
      ->Args({0, 1, 2})                          \
      ->Args({0, 0, 2})                          \
      ->Args({1, 1, 2})                          \
      ->Args({1, 0, 2})                          \
      ->Args({2, 1, 2})                          \
      ->Args({2, 0, 2})                          \
      ->Args({1, 0, 1})                          \
      ->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Carve)->NAVSPACE_CARVE_ARGS;
BENCHMARK(BM_CarveStage)->NAVSPACE_CARVE_ARGS;

}  // namespace

BENCHMARK_MAIN();
