// The dense reconstruction, step by step, on the built-in world and the ORB-SLAM2 map: regulation
// (projection and culling) and the PCL refinement steps. Counters give each step's share.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "navspace/pipeline/build.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/regulation/regulation.h"
#include "navspace/world/synthetic_world.h"

namespace {

const navspace::FreeSpaceMap* Map(int which) {
  static const navspace::FreeSpaceMap world = [] {
    const auto w = navspace::MakeBuiltInWorld("square_loop", 1);
    return navspace::BuildFreeSpace(w.map, w.trajectory);
  }();
  static const auto orb = []() -> std::unique_ptr<navspace::FreeSpaceMap> {
    const std::string dir = NAVSPACE_SHARED_DATA_DIR "/orbslam2_mono_keyframes_mappoints/";
    if (!std::filesystem::exists(dir)) return nullptr;
    return std::make_unique<navspace::FreeSpaceMap>(
        navspace::BuildFreeSpace(navspace::ReadMapPoints(dir + "MapPointsInKeyFrames.txt"),
                                 navspace::ReadTrajectory(dir + "KeyFrameTrajectory.txt")));
  }();
  return which == 0 ? &world : orb.get();
}

// Arg 0: built-in world, 1: ORB-SLAM2 map.
void BM_DenseReconstruction(benchmark::State& state) {
  const navspace::FreeSpaceMap* map = Map(static_cast<int>(state.range(0)));
  if (map == nullptr) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  double regulate = 0, voxel = 0, tri = 0, interp = 0, mls = 0;
  size_t refined = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const navspace::RegulatedCloud r = navspace::RegulatePoints(*map);
    regulate += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const navspace::RefinedCloud f = navspace::RefinePoints(r);
    voxel += f.times.voxel_grid_s;
    tri += f.times.triangulate_s;
    interp += f.times.interpolate_s;
    mls += f.times.smooth_s;
    refined = f.points.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["regulate_ms"] = 1e3 * regulate / n;
  state.counters["voxel_ms"] = 1e3 * voxel / n;
  state.counters["triangulate_ms"] = 1e3 * tri / n;
  state.counters["interpolate_ms"] = 1e3 * interp / n;
  state.counters["mls_ms"] = 1e3 * mls / n;
  state.counters["refined_points"] = static_cast<double>(refined);
}

}  // namespace

BENCHMARK(BM_DenseReconstruction)
    ->ArgName("orbslam2")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
