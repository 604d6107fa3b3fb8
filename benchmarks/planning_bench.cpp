// Planning on regions against the references the issue names, in one run each:
//   isValid (RegionValidityChecker) vs FCL sphere against an OctoMap OcTree at 0.05 map units,
//   exact checkMotion vs OMPL's DiscreteMotionValidator at its default resolution,
//   region-graph planning across the built-in world's loop.
// The *Speedup benchmarks alternate blocks of both checkers over the same states so machine
// noise hits both alike; their counters are the ratios.
#include <benchmark/benchmark.h>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <random>

#include "navspace/pipeline/build.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/ompl/setup.h"
#include "navspace/planning/region_graph.h"
#include "navspace/world/synthetic_world.h"

namespace {

using navspace::Vec3;
namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

constexpr double kRadius = 0.05;  // sphere robot, map units

struct Scene {
  navspace::FreeSpaceMap map;
  navspace::ompl::RegionSetup setup;
  std::unique_ptr<navspace::fcl::PointCloudChecker> octree;
  std::vector<ob::State*> states;                          // uniform in the regions' box
  std::vector<std::pair<ob::State*, ob::State*>> motions;  // valid start, RRT-like extension
};

std::unique_ptr<Scene> MakeScene(navspace::FreeSpaceMap map) {
  // The same states and motions in every run (OMPL seeds from the clock otherwise).
  static const bool seeded = [] {
    ompl::RNG::setSeed(1);
    return true;
  }();
  (void)seeded;
  auto s = std::make_unique<Scene>();
  s->map = std::move(map);
  s->setup = navspace::ompl::MakeRegionSetup(s->map, navspace::RobotShape::Sphere(kRadius));
  const ob::SpaceInformationPtr& si = s->setup.setup->getSpaceInformation();
  si->setup();
  navspace::fcl::PointCloudCheckerOptions o;
  o.representation = navspace::fcl::PointCloudCheckerOptions::Representation::kOcTree;
  o.resolution = 0.05;
  s->octree = std::make_unique<navspace::fcl::PointCloudChecker>(s->map.obstacles, o);
  ob::StateSamplerPtr sampler = si->allocStateSampler();
  for (int i = 0; i < 4096; ++i) {
    ob::State* st = si->allocState();
    sampler->sampleUniform(st);
    s->states.push_back(st);
  }
  // Motions as RRT and RRTConnect make them: from a valid state towards a random one, at most
  // their default range (0.2 of the space's maximum extent) long.
  const double range = 0.2 * si->getMaximumExtent();
  for (size_t k = 0; k < s->states.size() && s->motions.size() < 1024; ++k) {
    ob::State* a = s->states[k];
    if (!si->isValid(a)) continue;
    ob::State* b = si->allocState();
    const ob::State* towards = s->states[(k * 7919 + 13) % s->states.size()];
    const double d = si->distance(a, towards);
    si->getStateSpace()->interpolate(a, towards, d > range ? range / d : 1.0, b);
    si->enforceBounds(b);
    s->motions.emplace_back(a, b);
  }
  return s;
}

const Scene& BuiltInWorld() {
  static const auto scene = [] {
    const auto w = navspace::MakeBuiltInWorld("square_loop", 1);
    return MakeScene(navspace::BuildFreeSpace(w.map, w.trajectory));
  }();
  return *scene;
}

const Scene* OrbSlam2() {
  static const auto scene = []() -> std::unique_ptr<Scene> {
    const std::string dir = NAVSPACE_SHARED_DATA_DIR "/orbslam2_mono_keyframes_mappoints/";
    if (!std::filesystem::exists(dir)) return nullptr;
    const auto pts = navspace::ReadMapPoints(dir + "MapPointsInKeyFrames.txt");
    const auto traj = navspace::ReadTrajectory(dir + "KeyFrameTrajectory.txt");
    return MakeScene(navspace::BuildFreeSpace(pts, traj));
  }();
  return scene.get();
}

const Scene* SceneFor(benchmark::State& state) {
  const Scene* s = state.range(0) == 0 ? &BuiltInWorld() : OrbSlam2();
  if (s == nullptr) state.SkipWithError("../shared/data not found");
  return s;
}

Vec3 Position(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec3(v[0], v[1], v[2]);
}

// Arg 0: built-in world, 1: ORB-SLAM2 map.
void BM_IsValidRegions(benchmark::State& state) {
  const Scene* s = SceneFor(state);
  if (s == nullptr) return;
  const auto& checker = *s->setup.setup->getSpaceInformation()->getStateValidityChecker();
  size_t i = 0, valid = 0;
  for (auto _ : state) {
    valid += checker.isValid(s->states[i]);
    i = (i + 1) % s->states.size();
  }
  state.counters["valid_share"] = static_cast<double>(valid) / state.iterations();
}

void BM_IsValidFclOcTree(benchmark::State& state) {
  const Scene* s = SceneFor(state);
  if (s == nullptr) return;
  size_t i = 0, free = 0;
  for (auto _ : state) {
    free += s->octree->SphereFree(Position(s->states[i]), kRadius);
    i = (i + 1) % s->states.size();
  }
  state.counters["free_share"] = static_cast<double>(free) / state.iterations();
}

void BM_IsValidSpeedup(benchmark::State& state) {
  const Scene* s = SceneFor(state);
  if (s == nullptr) return;
  const auto& checker = *s->setup.setup->getSpaceInformation()->getStateValidityChecker();
  double ours = 0.0, fcl = 0.0;
  size_t sink = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (const ob::State* st : s->states) sink += checker.isValid(st);
    const auto t1 = Clock::now();
    for (const ob::State* st : s->states) sink += s->octree->SphereFree(Position(st), kRadius);
    const auto t2 = Clock::now();
    ours += std::chrono::duration<double>(t1 - t0).count();
    fcl += std::chrono::duration<double>(t2 - t1).count();
  }
  benchmark::DoNotOptimize(sink);
  const double n = static_cast<double>(state.iterations() * s->states.size());
  state.counters["regions_ns"] = 1e9 * ours / n;
  state.counters["fcl_octree_ns"] = 1e9 * fcl / n;
  state.counters["fcl_over_regions"] = fcl / ours;
}

void BM_CheckMotionSpeedup(benchmark::State& state) {
  const Scene* s = SceneFor(state);
  if (s == nullptr) return;
  const ob::SpaceInformationPtr& si = s->setup.setup->getSpaceInformation();
  const auto exact = si->getMotionValidator();
  const ob::DiscreteMotionValidator discrete(si);  // OMPL's default resolution
  double ours = 0.0, theirs = 0.0;
  size_t sink = 0, agree = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (const auto& [a, b] : s->motions) sink += exact->checkMotion(a, b);
    const auto t1 = Clock::now();
    for (const auto& [a, b] : s->motions) sink += discrete.checkMotion(a, b);
    const auto t2 = Clock::now();
    ours += std::chrono::duration<double>(t1 - t0).count();
    theirs += std::chrono::duration<double>(t2 - t1).count();
  }
  for (const auto& [a, b] : s->motions)
    agree += exact->checkMotion(a, b) == discrete.checkMotion(a, b);
  benchmark::DoNotOptimize(sink);
  const double n = static_cast<double>(state.iterations() * s->motions.size());
  state.counters["exact_ns"] = 1e9 * ours / n;
  state.counters["discrete_ns"] = 1e9 * theirs / n;
  state.counters["discrete_over_exact"] = theirs / ours;
  state.counters["agreement"] = static_cast<double>(agree) / s->motions.size();
  size_t end_valid = 0, whole = 0;
  for (const auto& [a, b] : s->motions) {
    end_valid += si->isValid(b);
    whole += exact->checkMotion(a, b);
  }
  state.counters["end_valid_share"] = static_cast<double>(end_valid) / s->motions.size();
  state.counters["valid_share"] = static_cast<double>(whole) / s->motions.size();
}

void BM_RegionGraphPlan(benchmark::State& state) {
  const Scene& s = BuiltInWorld();
  const navspace::RegionGraph graph(s.map, s.setup.queries->shared_index());
  const Vec3 start = s.map.trajectory.front().position;
  Vec3 goal = start;
  for (const auto& p : s.map.trajectory) {
    if ((p.position - start).norm() > (goal - start).norm()) goal = p.position;
  }
  navspace::RegionPlanOptions o;
  o.shortcut = state.range(0) != 0;
  double length = 0.0;
  for (auto _ : state) {
    const navspace::RegionPath path = graph.Plan(start, goal, o);
    length = path.length;
    benchmark::DoNotOptimize(path);
  }
  state.counters["length"] = length;
  state.counters["straight"] = (goal - start).norm();
}

}  // namespace

BENCHMARK(BM_IsValidRegions)->ArgName("orbslam2")->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_IsValidFclOcTree)->ArgName("orbslam2")->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_IsValidSpeedup)->ArgName("orbslam2")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckMotionSpeedup)
    ->ArgName("orbslam2")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegionGraphPlan)->ArgName("shortcut")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
