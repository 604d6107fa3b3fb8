// navspace_planning_benchmark: planning in navspace's regions against the usual OctoMap + FCL +
// OMPL pipeline on the same kept points, in OMPL's benchmark log format.
//
// Per map (the built-in worlds, and the real maps of ../shared/data where present), per
// pipeline (navspace's regions; OctoMap with unknown space free; OctoMap carved by rays with
// unknown space occupied), per planner (the region graph, RRTConnect, RRT*, PRM), one run per
// start-goal query; the queries are pairs of poses of the driven trajectory drawn with a fixed
// seed, the same for every pipeline. Each run also records what the log's usual columns do not:
// whether the path stays in the true free space (built-in worlds, sampled densely), its
// clearance to the raw and to the kept points (FCL), and the validity checks per second.
//
// Writes into --out: logs/MAP_PIPELINE.log (ompl_benchmark_statistics reads them into the
// database Planner Arena shows), runs.csv (one line per run), results.md (the table).
#include <CLI/CLI.hpp>
#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "navspace/fcl/octomap_baseline.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/ompl/region_graph_planner.h"
#include "navspace/ompl/region_validity.h"
#include "navspace/ompl/setup.h"
#include "navspace/pipeline/build.h"
#include "navspace/trajectory/corridor.h"
#include "navspace/world/synthetic_world.h"

namespace {

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using navspace::Points;
using navspace::Vec3;

struct Settings {
  bool quick = false;
  int queries = 20;
  double time = 1.0;         // seconds per run
  double radius = 0.35;      // robot sphere, in local scales of the map
  double resolution = 0.25;  // OctoMap leaf, in local scales
  std::uint64_t seed = 1;
  std::vector<std::string> maps;
  std::string data_dir = NAVSPACE_SHARED_DATA_DIR;
  std::string out = "planning-benchmark";
};

// One map as a user has it: raw points (with observations where the input has them), the
// trajectory, and where known the true free space.
struct MapCase {
  std::string name;
  navspace::MapPoints raw;
  navspace::Trajectory trajectory;
  std::optional<navspace::GroundTruth> truth;
};

std::vector<MapCase> LoadMaps(const Settings& s) {
  std::vector<std::string> names = s.maps;
  if (names.empty()) {
    names = navspace::BuiltInWorldNames();
    names.push_back("orbslam2");
    names.push_back("bal_ladybug");
  }
  std::vector<MapCase> out;
  for (const std::string& name : names) {
    MapCase m;
    m.name = name;
    if (name == "orbslam2") {
      const std::string dir = s.data_dir + "/orbslam2_mono_keyframes_mappoints";
      if (!fs::exists(dir)) {
        std::fprintf(stderr, "skipping %s: %s is absent\n", name.c_str(), dir.c_str());
        continue;
      }
      m.raw = navspace::ReadMapPoints(dir + "/MapPointsInKeyFrames.txt",
                                      navspace::PointFormat::kOrbSlam);
      m.trajectory = navspace::ReadTrajectory(dir + "/KeyFrameTrajectory.txt",
                                              navspace::TrajectoryFormat::kTum);
    } else if (name == "bal_ladybug") {
      const std::string file = s.data_dir + "/bal/problem-49-7776-pre.txt";
      if (!fs::exists(file)) {
        std::fprintf(stderr, "skipping %s: %s is absent\n", name.c_str(), file.c_str());
        continue;
      }
      m.raw = navspace::ReadMapPoints(file, navspace::PointFormat::kBal);
      m.trajectory = navspace::ReadTrajectory(file, navspace::TrajectoryFormat::kBal);
    } else {
      navspace::SyntheticWorld w = navspace::MakeBuiltInWorld(name, 1);
      m.raw = std::move(w.map);
      m.trajectory = std::move(w.trajectory);
      m.truth = std::move(w.truth);
    }
    out.push_back(std::move(m));
  }
  return out;
}

Vec3 Position(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec3(v[0], v[1], v[2]);
}

// Counts the state checks of the checker it wraps (the discrete motion validator makes one per
// interpolated state; navspace's exact motion validator makes none).
class CountingChecker : public ob::StateValidityChecker {
 public:
  CountingChecker(const ob::SpaceInformationPtr& si, ob::StateValidityCheckerPtr inner)
      : ob::StateValidityChecker(si), inner_(std::move(inner)) {
    specs_ = inner_->getSpecs();
  }
  bool isValid(const ob::State* s) const override {
    ++count_;
    return inner_->isValid(s);
  }
  double clearance(const ob::State* s) const override { return inner_->clearance(s); }
  std::size_t Take() const { return count_.exchange(0); }

 private:
  ob::StateValidityCheckerPtr inner_;
  mutable std::atomic<std::size_t> count_{0};
};

// The robot sphere against the OctoMap through FCL, inside the bounds.
class OctoMapChecker : public ob::StateValidityChecker {
 public:
  OctoMapChecker(const ob::SpaceInformationPtr& si,
                 std::shared_ptr<const navspace::fcl::OctoMapBaseline> map, double radius)
      : ob::StateValidityChecker(si), map_(std::move(map)), radius_(radius) {}
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && map_->SphereFree(Position(s), radius_);
  }

 private:
  std::shared_ptr<const navspace::fcl::OctoMapBaseline> map_;
  double radius_;
};

// A pipeline: a SimpleSetup with its checker, and the planners run on it.
struct Pipeline {
  std::string name;
  og::SimpleSetupPtr setup;
  std::shared_ptr<CountingChecker> counter;
  std::vector<ob::PlannerPtr> planners;
  bool simplify = true;  // OMPL's shortcutting after each run (not for a smooth trajectory)
};

// The region graph, then the corridor optimizer through its regions: the path is the smooth
// trajectory, sampled.
class CorridorPlanner : public navspace::ompl::RegionGraphPlanner {
 public:
  CorridorPlanner(const ob::SpaceInformationPtr& si, const navspace::FreeSpaceMap& map,
                  std::shared_ptr<const navspace::ompl::RegionQueries> queries, double radius,
                  double spacing)
      : RegionGraphPlanner(si, map, std::move(queries)), map_(map), spacing_(spacing) {
    setName("navspace_RegionGraphCorridor");
    options_.robot_radius = radius;
    // Speed and acceleration limits as `navspace plan --optimize` sets them by default.
    options_.max_velocity = options_.max_acceleration = navspace::trajectory::AutoLimit(map);
  }
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    const ob::PlannerStatus graph = RegionGraphPlanner::solve(ptc);
    if (graph != ob::PlannerStatus::EXACT_SOLUTION) return graph;
    const navspace::RegionPath& path = last_result();
    navspace::trajectory::State s0, s1;
    s0.position = path.waypoints.front();
    s1.position = path.waypoints.back();
    const navspace::trajectory::CorridorTrajectory t =
        navspace::trajectory::OptimizeCorridor(map_, path.regions, s0, s1, options_);
    pdef_->clearSolutionPaths();
    if (t.status != navspace::trajectory::CorridorStatus::kSolved) {
      return ob::PlannerStatus::CRASH;  // logged as a failure of this planner
    }
    // Samples about every `spacing_` of arc length (the log's smoothness grows with the number of
    // states: about as many as the other planners' paths have, not hundreds).
    double length = 0.0;
    const auto dense = navspace::trajectory::SampleTrajectory(t.curve, t.duration / 1000.0);
    for (size_t k = 1; k < dense.size(); ++k) {
      length += (dense[k].position - dense[k - 1].position).norm();
    }
    const double pieces = std::clamp(std::ceil(length / spacing_), 8.0, 1000.0);
    auto out = std::make_shared<og::PathGeometric>(si_);
    ob::State* st = si_->allocState();
    for (const auto& q : navspace::trajectory::SampleTrajectory(t.curve, t.duration / pieces)) {
      double* v = st->as<ob::RealVectorStateSpace::StateType>()->values;
      v[0] = q.position.x();
      v[1] = q.position.y();
      v[2] = q.position.z();
      out->append(st);
    }
    si_->freeState(st);
    pdef_->addSolutionPath(out, false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }

 private:
  const navspace::FreeSpaceMap& map_;
  double spacing_;
  navspace::trajectory::CorridorOptions options_;
};

void AddOmplPlanners(const std::string& prefix, Pipeline* p) {
  const ob::SpaceInformationPtr& si = p->setup->getSpaceInformation();
  std::vector<ob::PlannerPtr> planners = {std::make_shared<og::RRTConnect>(si),
                                          std::make_shared<og::RRTstar>(si),
                                          std::make_shared<og::PRM>(si)};
  for (ob::PlannerPtr& planner : planners) {
    planner->setName(prefix + "_" + planner->getName());
    p->planners.push_back(planner);
  }
}

// The same summary of one (map, pipeline, planner) the markdown table shows.
struct Summary {
  int runs = 0, solved = 0, invalid_ends = 0, truth_checked = 0, leaves_free = 0, collides = 0;
  std::vector<double> time, length, smoothness, clearance_raw, clearance_kept, checks_per_s;
};

// The median of a figure over runs; NaN (shown as "-") where no run has it.
double Median(const std::vector<double>& v) { return navspace::Median(v, std::nan("")); }

std::string Fmt(double v, const char* f = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// Densely sampled path positions (steps of at most `step`).
Points Densify(const Points& waypoints, double step) {
  Points out;
  for (size_t k = 0; k + 1 < waypoints.size(); ++k) {
    const Vec3 d = waypoints[k + 1] - waypoints[k];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int i = 0; i < n; ++i) out.push_back(waypoints[k] + (static_cast<double>(i) / n) * d);
  }
  if (!waypoints.empty()) out.push_back(waypoints.back());
  return out;
}

int Run(const Settings& s) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  fs::create_directories(fs::path(s.out) / "logs");
  std::ofstream csv(fs::path(s.out) / "runs.csv");
  csv << "map,pipeline,planner,query,solved,time_s,length,smoothness,leaves_true_free,"
         "true_collision,min_true_clearance,min_clearance_raw,min_clearance_kept,checks,"
         "checks_per_s\n";
  std::map<std::tuple<std::string, std::string, std::string>, Summary> summaries;
  std::vector<std::string> order;  // maps in the order run
  for (MapCase& m : LoadMaps(s)) {
    order.push_back(m.name);
    navspace::BuildReport report;
    const navspace::FreeSpaceMap map =
        navspace::BuildFreeSpace(m.raw, m.trajectory, navspace::BuildOptions{}, &report);
    const double local = report.scale.local;
    const double radius = s.radius * local;
    const double resolution = s.resolution * local;
    std::printf("%s: %zu raw points, %zu kept, %zu regions; robot radius %.3g, OctoMap leaf %.3g\n",
                m.name.c_str(), m.raw.points.size(), map.obstacles.size(), map.regions.size(),
                radius, resolution);
    const navspace::fcl::PointCloudChecker raw_fcl(m.raw.points);
    const navspace::fcl::PointCloudChecker kept_fcl(map.obstacles);

    // navspace: the regions, eroded by the sphere, with the exact motion validator.
    std::vector<Pipeline> pipelines;
    {
      const navspace::ompl::RegionSetup rs =
          navspace::ompl::MakeRegionSetup(map, navspace::RobotShape::Sphere(radius));
      Pipeline p{"navspace", rs.setup, nullptr, {}};
      const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
      p.counter = std::make_shared<CountingChecker>(si, si->getStateValidityChecker());
      si->setStateValidityChecker(p.counter);
      auto graph = std::make_shared<navspace::ompl::RegionGraphPlanner>(si, map, rs.queries);
      graph->setName("navspace_RegionGraph");
      p.planners.push_back(graph);
      AddOmplPlanners("navspace", &p);
      pipelines.push_back(p);
      // The same setup, the corridor optimizer after the graph; its curve is not shortcut.
      Pipeline c{"navspace_corridor", rs.setup, p.counter, {}, /*simplify=*/false};
      c.planners.push_back(
          std::make_shared<CorridorPlanner>(si, map, rs.queries, radius, 0.5 * local));
      pipelines.push_back(std::move(c));
    }
    const ob::RealVectorBounds bounds =
        pipelines[0].setup->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
    const Eigen::AlignedBox3d box(Vec3(bounds.low[0], bounds.low[1], bounds.low[2]),
                                  Vec3(bounds.high[0], bounds.high[1], bounds.high[2]));
    // Observations index the raw points; the kept ones are a subset, so rays go to the raw
    // points the filters kept (those of other points are dropped with them).
    std::vector<navspace::Observation> seen;
    {
      std::map<std::array<double, 3>, int> kept_index;
      for (size_t j = 0; j < map.obstacles.size(); ++j) {
        const Vec3& q = map.obstacles[j];
        kept_index.emplace(std::array<double, 3>{q.x(), q.y(), q.z()}, static_cast<int>(j));
      }
      for (const navspace::Observation& ob : m.raw.observations) {
        const Vec3& q = m.raw.points[ob.point];
        const auto it = kept_index.find({q.x(), q.y(), q.z()});
        if (it != kept_index.end()) seen.push_back({ob.pose, it->second});
      }
    }
    // OctoMap, both policies, from the kept points (rays from the poses that saw them).
    for (const auto unknown : {navspace::fcl::OctoMapBaselineOptions::Unknown::kFree,
                               navspace::fcl::OctoMapBaselineOptions::Unknown::kOccupied}) {
      const bool free = unknown == navspace::fcl::OctoMapBaselineOptions::Unknown::kFree;
      navspace::fcl::OctoMapBaselineOptions o;
      o.unknown = unknown;
      o.resolution = resolution;
      o.bounds = box;
      o.max_range = 10.0 * local;
      auto octomap = std::make_shared<const navspace::fcl::OctoMapBaseline>(
          map.obstacles, map.trajectory, seen, o);
      const std::string name = free ? "octomap_unknown_free" : "octomap_unknown_occupied";
      std::printf("  %s: %zu occupied leaves, %zu rays, built in %.0f ms\n", name.c_str(),
                  octomap->stats().occupied_cells, octomap->stats().rays,
                  1e3 * octomap->stats().build_s);
      auto space = std::make_shared<ob::RealVectorStateSpace>(3);
      space->setBounds(bounds);
      auto setup = std::make_shared<og::SimpleSetup>(space);
      const ob::SpaceInformationPtr& si = setup->getSpaceInformation();
      Pipeline p{name, setup, nullptr, {}};
      p.counter = std::make_shared<CountingChecker>(
          si, std::make_shared<OctoMapChecker>(si, octomap, radius));
      setup->setStateValidityChecker(p.counter);  // motions: OMPL's discrete validator
      AddOmplPlanners(free ? "octomap_free" : "octomap_occupied", &p);
      pipelines.push_back(std::move(p));
    }

    // Queries: pairs of poses of the driven path at least a quarter of its extent apart.
    std::vector<std::pair<Vec3, Vec3>> queries;
    {
      Eigen::AlignedBox3d path_box;
      for (const navspace::Pose& p : map.trajectory) path_box.extend(p.position);
      const double min_distance = 0.25 * path_box.diagonal().norm();
      std::mt19937_64 rng(s.seed);
      std::uniform_int_distribution<size_t> pick(0, map.trajectory.size() - 1);
      const int want = s.quick ? std::min(s.queries, 3) : s.queries;
      for (int tries = 0; static_cast<int>(queries.size()) < want && tries < 100000; ++tries) {
        const Vec3 a = map.trajectory[pick(rng)].position, b = map.trajectory[pick(rng)].position;
        if ((a - b).norm() >= min_distance) queries.emplace_back(a, b);
      }
    }

    for (Pipeline& p : pipelines) {
      const ob::SpaceInformationPtr& si = p.setup->getSpaceInformation();
      ob::ScopedState<> start(si), goal(si);
      auto set_query = [&](int q) {
        for (int k = 0; k < 3; ++k) {
          start[k] = queries[q].first(k);
          goal[k] = queries[q].second(k);
        }
      };
      set_query(0);
      p.setup->setStartAndGoalStates(start, goal);
      ompl::RNG::setSeed(s.seed);
      ompl::tools::Benchmark bench(*p.setup, m.name + "_" + p.name);
      bench.addExperimentParameter("robot_radius", "REAL", Fmt(radius, "%.6g"));
      bench.addExperimentParameter("octomap_resolution", "REAL", Fmt(resolution, "%.6g"));
      bench.addExperimentParameter("queries", "INTEGER", std::to_string(queries.size()));
      for (const ob::PlannerPtr& planner : p.planners) bench.addPlanner(planner);
      int run = 0;
      bench.setPlannerSwitchEvent([&](const ob::PlannerPtr&) { run = 0; });
      // Each run plans its own query: the start and goal are set before it.
      bench.setPreRunEvent([&](const ob::PlannerPtr& planner) {
        set_query(run);
        const ob::ProblemDefinitionPtr& pdef = planner->getProblemDefinition();
        pdef->clearStartStates();
        pdef->addStartState(start);
        pdef->setGoalState(goal);
        p.counter->Take();
      });
      bench.setPostRunEvent([&](const ob::PlannerPtr& planner,
                                ompl::tools::Benchmark::RunProperties& r) {
        const std::size_t state_checks = p.counter->Take();
        const ob::MotionValidatorPtr& mv = p.setup->getSpaceInformation()->getMotionValidator();
        const std::size_t motion_checks = mv->getValidMotionCount() + mv->getInvalidMotionCount();
        const std::size_t checks = state_checks + motion_checks;
        const double time = std::stod(r["time REAL"]);
        r["query INTEGER"] = std::to_string(run);
        r["state checks INTEGER"] = std::to_string(state_checks);
        r["motion checks INTEGER"] = std::to_string(motion_checks);
        r["checks per second REAL"] = Fmt(time > 0.0 ? checks / time : 0.0, "%.6g");
        Summary& sum = summaries[{m.name, p.name, planner->getName()}];
        ++sum.runs;
        const bool solved = r["solved BOOLEAN"] == "1";
        // OMPL's status enum: 1 invalid start, 2 invalid goal (a kept point, an occupied or
        // unknown cell within the radius of a pose the robot drove).
        const std::string status = r["status ENUM"];
        if (status == "1" || status == "2") ++sum.invalid_ends;
        std::string leaves, collides, true_clear, clear_raw, clear_kept, length, smoothness;
        if (solved && p.setup->haveSolutionPath()) {
          Points waypoints;
          for (const ob::State* st : p.setup->getSolutionPath().getStates()) {
            waypoints.push_back(Position(st));
          }
          const double c_raw = raw_fcl.PathClearance(waypoints) - radius;
          const double c_kept = kept_fcl.PathClearance(waypoints) - radius;
          clear_raw = Fmt(c_raw, "%.6g");
          clear_kept = Fmt(c_kept, "%.6g");
          r["min clearance raw REAL"] = clear_raw;
          r["min clearance kept REAL"] = clear_kept;
          ++sum.solved;
          sum.time.push_back(time);
          // The path judged is the one a user gets: simplified where the pipeline simplifies.
          const std::string prefix =
              r.count("simplified solution length REAL") ? "simplified " : "";
          length = r[prefix + "solution length REAL"];
          smoothness = r[prefix + "solution smoothness REAL"];
          sum.length.push_back(std::stod(length));
          if (!smoothness.empty()) sum.smoothness.push_back(std::stod(smoothness));
          sum.clearance_kept.push_back(c_kept);
          sum.clearance_raw.push_back(c_raw);
          sum.checks_per_s.push_back(time > 0.0 ? checks / time : 0.0);
          if (m.truth) {
            // The true free space, sampled every tenth of the radius: the centre outside it is
            // leaving it (through a wall, a block, the floor); the sphere reaching past its
            // boundary is a collision with the true world.
            double lowest = 1e300;
            for (const Vec3& x : Densify(waypoints, 0.1 * radius)) {
              lowest = std::min(lowest, m.truth->SignedDistance(x));
            }
            leaves = lowest < 0.0 ? "1" : "0";
            collides = lowest < radius ? "1" : "0";
            true_clear = Fmt(lowest - radius, "%.6g");
            r["leaves true free BOOLEAN"] = leaves;
            r["true collision BOOLEAN"] = collides;
            r["min true clearance REAL"] = true_clear;
            ++sum.truth_checked;
            sum.leaves_free += lowest < 0.0;
            sum.collides += lowest < radius;
          }
        }
        csv << m.name << "," << p.name << "," << planner->getName() << "," << run << ","
            << (solved ? 1 : 0) << "," << r["time REAL"] << "," << length << "," << smoothness
            << "," << leaves << "," << collides << "," << true_clear << "," << clear_raw << ","
            << clear_kept << "," << checks << "," << r["checks per second REAL"] << "\n";
        ++run;
      });
      ompl::tools::Benchmark::Request request(s.time, 4096.0, static_cast<unsigned>(queries.size()),
                                              0.05, /*displayProgress=*/false,
                                              /*saveConsoleOutput=*/false, p.simplify);
      bench.benchmark(request);
      const std::string log =
          (fs::path(s.out) / "logs" / (m.name + "_" + p.name + ".log")).string();
      if (!bench.saveResultsToFile(log.c_str())) {
        throw navspace::OutputError(log, "cannot write the benchmark log");
      }
    }
  }

  // The table: one line per map, pipeline and planner.
  std::ostringstream md;
  md << "| map | pipeline | planner | solved | median time ms | median length | median "
        "smoothness | leaves true free | true collision | median clearance raw | median clearance "
        "kept | checks/s | invalid start or goal |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& map_name : order) {
    for (const auto& [key, sum] : summaries) {
      if (std::get<0>(key) != map_name) continue;
      md << "| " << map_name << " | " << std::get<1>(key) << " | " << std::get<2>(key) << " | "
         << sum.solved << "/" << sum.runs << " | " << Fmt(1e3 * Median(sum.time)) << " | "
         << Fmt(Median(sum.length)) << " | " << Fmt(Median(sum.smoothness)) << " | "
         << (sum.truth_checked
                 ? std::to_string(sum.leaves_free) + "/" + std::to_string(sum.truth_checked)
                 : std::string("n/a"))
         << " | "
         << (sum.truth_checked
                 ? std::to_string(sum.collides) + "/" + std::to_string(sum.truth_checked)
                 : std::string("n/a"))
         << " | " << Fmt(Median(sum.clearance_raw)) << " | " << Fmt(Median(sum.clearance_kept))
         << " | " << Fmt(Median(sum.checks_per_s)) << " | " << sum.invalid_ends << " |\n";
    }
  }
  // The expectations, measured: navspace never leaves the true free space and solves
  // at least 95% of the queries; the region graph is at least 100 times faster than RRTConnect
  // on the OctoMap, at equal or better success.
  md << "\n| map | navspace paths leaving the true free space | region graph solved | "
        "OctoMap RRTConnect solved (unknown free / occupied) | median time, RRTConnect on "
        "OctoMap (unknown free) / region graph |\n|---|---|---|---|---|\n";
  for (const std::string& map_name : order) {
    int leaving = 0, checked = 0;
    for (const auto& [key, sum] : summaries) {
      if (std::get<0>(key) == map_name && std::get<1>(key).rfind("navspace", 0) == 0) {
        leaving += sum.leaves_free;
        checked += sum.truth_checked;
      }
    }
    const Summary& graph = summaries[{map_name, "navspace", "navspace_RegionGraph"}];
    const Summary& rrt_free =
        summaries[{map_name, "octomap_unknown_free", "octomap_free_RRTConnect"}];
    const Summary& rrt_occ =
        summaries[{map_name, "octomap_unknown_occupied", "octomap_occupied_RRTConnect"}];
    md << "| " << map_name << " | "
       << (checked ? std::to_string(leaving) + "/" + std::to_string(checked) : std::string("n/a"))
       << " | " << graph.solved << "/" << graph.runs << " | " << rrt_free.solved << "/"
       << rrt_free.runs << " / " << rrt_occ.solved << "/" << rrt_occ.runs << " | "
       << Fmt(Median(rrt_free.time) / Median(graph.time), "%.0f") << "x |\n";
  }
  std::ofstream(fs::path(s.out) / "results.md") << md.str();
  std::cout << md.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  CLI::App app{
      "navspace_planning_benchmark: planning in navspace's regions against OctoMap + FCL + OMPL "
      "on the same map points; OMPL benchmark logs, runs.csv and results.md in --out"};
  app.add_flag("--quick", s.quick,
               "a few queries per map and short runs (the test suite's smoke test)");
  app.add_option("--queries", s.queries, "start-goal queries per map")
      ->check(CLI::Range(1, 100000));
  app.add_option("--time", s.time, "time limit per run, seconds")->check(CLI::Range(1e-3, 3600.0));
  app.add_option("--radius", s.radius, "robot sphere radius, in local scales of the map")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--resolution", s.resolution, "OctoMap leaf size, in local scales of the map")
      ->check(CLI::Range(1e-3, 100.0));
  app.add_option("--seed", s.seed, "seed of the queries and of OMPL's sampling");
  app.add_option("--maps", s.maps,
                 "maps: built-in world names, orbslam2, bal_ladybug (default: all present)");
  app.add_option("--data", s.data_dir, "folder of the real maps (../shared/data)");
  app.add_option("--out", s.out, "output folder");
  CLI11_PARSE(app, argc, argv);
  if (s.quick && app.count("--time") == 0) s.time = 0.25;
  try {
    return Run(s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navspace_planning_benchmark: %s\n", e.what());
    return 2;
  }
}
