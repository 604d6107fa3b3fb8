// navspace plan: a collision-free path through a built map's regions, checked against the raw
// points with FCL, written as path.json and a top view.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <optional>
#include <sstream>

#include "cli/commands.h"
#include "navspace/output/map_folder.h"
#include "cli/output_folder.h"
#include "cli/warm_up.h"
#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/io/atomic_file.h"
#include "navspace/ompl/setup.h"
#include "navspace/pipeline/build.h"
#include "navspace/planning/region_graph.h"
#include "navspace/render/profile.h"
#include "navspace/render/top_view.h"
#include "navspace/trajectory/corridor.h"

namespace navspace::cli {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

namespace {

nlohmann::json ToJson(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json TrajectoryJson(const trajectory::CorridorTrajectory& r,
                              const trajectory::CorridorOptions& o) {
  nlohmann::json j;
  j["format"] = "navspace.trajectory/1";
  j["status"] = trajectory::ToString(r.status);
  if (!r.message.empty()) j["message"] = r.message;
  j["continuity"] = o.continuity;
  j["degree"] = 2 * o.continuity + 1;
  j["max_velocity"] = o.max_velocity;
  j["max_acceleration"] = o.max_acceleration;
  j["time_weight"] = o.time_weight;
  j["robot_radius"] = o.robot_radius;
  j["cost"] = r.cost;
  j["smoothness"] = r.smoothness;
  j["duration"] = r.duration;
  j["peak_speed"] = r.peak_speed;
  j["peak_acceleration"] = r.peak_acceleration;
  j["convex_solves"] = r.convex_solves;
  j["solver_iterations"] = r.solver_iterations;
  j["solve_time_s"] = r.solve_s;
  j["pieces"] = nlohmann::json::array();
  for (const trajectory::BezierPiece& p : r.curve.pieces) {
    nlohmann::json piece = {{"region", p.region}, {"duration", p.duration}};
    piece["control_points"] = nlohmann::json::array();
    for (const Vec3& c : p.control) piece["control_points"].push_back(ToJson(c));
    j["pieces"].push_back(piece);
  }
  return j;
}

}  // namespace

int RunPlan(const PlanArgs& a) {
  if (!(a.robot_radius >= 0.0) || !std::isfinite(a.robot_radius)) {
    throw OptionError("robot-radius", std::to_string(a.robot_radius),
                      "robot-radius >= 0 and finite");
  }
  if (!(a.time > 0.0) || !std::isfinite(a.time)) {
    throw OptionError("time", std::to_string(a.time), "time > 0 and finite");
  }
  if (a.planner != "regiongraph" && a.planner != "rrtconnect" && a.planner != "rrtstar" &&
      a.planner != "prm") {
    throw OptionError("planner", a.planner, "one of: regiongraph, rrtconnect, rrtstar, prm");
  }
  if (a.optimize && a.planner != "regiongraph") {
    throw OptionError("optimize", "with --planner " + a.planner,
                      "--optimize follows the region graph's regions: --planner regiongraph");
  }
  trajectory::CorridorOptions corridor;
  corridor.continuity = a.continuity;
  corridor.time_weight = a.time_weight;
  corridor.robot_radius = a.robot_radius;
  const std::optional<double> vmax = ParseAutoLength("vmax", a.vmax);
  const std::optional<double> amax = ParseAutoLength("amax", a.amax);
  if (vmax) corridor.max_velocity = *vmax;
  if (amax) corridor.max_acceleration = *amax;
  if (a.optimize) corridor.Validate();  // before anything is computed
  const std::filesystem::path dir(a.map);
  const ThreadWarmUp warm_up(0);  // the region index and graph are made on every core
  // The raw points and their FCL hierarchy on a thread of their own while the map is read: they
  // need only report.json and the input it names (or the built-in world, made again). Where
  // there is none, the kept points stand in, after the map is read, with one hierarchy for both.
  struct RawCloud {
    std::optional<Points> points;
    std::string source;
    std::unique_ptr<const fcl::PointCloudChecker> check;
  };
  // What goes wrong there (an unknown world named in report.json, a cloud FCL refuses) makes
  // the kept points stand in, with the reason, as a raw input that cannot be read does; a
  // command that fails before it needs them stops the thread before its hierarchy.
  std::atomic<bool> cancelled{false};
  std::future<RawCloud> raw_future =
      std::async(std::launch::async | std::launch::deferred, [folder = a.map, &cancelled] {
        RawCloud c;
        try {
          c.points = RawInputPoints(folder, &c.source);
          if (c.points && !cancelled) {
            c.check = std::make_unique<const fcl::PointCloudChecker>(*c.points);
          }
        } catch (const std::exception& e) {
          c.points.reset();  // read, where the hierarchy failed
          c.source = "kept points (the raw input could not be used: " + std::string(e.what()) + ")";
        }
        return c;
      });
  // Destroyed before the future, which waits for the thread: an early return or a throw stops it.
  struct Cancel {
    std::atomic<bool>* flag;
    ~Cancel() { flag->store(true); }
  } cancel_on_exit{&cancelled};
  FreeSpaceMap map = LoadMap(a.map);
  if (map.regions.empty())
    throw InputError((dir / "regions.json").string(), 0, "the map has no regions");
  OutputFolder out(a.out.empty() ? a.map : a.out);

  Vec3 start = map.trajectory.empty() ? map.regions.front().seed : map.trajectory.front().position;
  if (!a.start.empty()) start = ParseXyz("start", a.start);
  Vec3 goal = start;
  if (a.goal.empty()) {
    for (const Pose& p : map.trajectory) {
      if ((p.position - start).norm() > (goal - start).norm()) goal = p.position;
    }
    for (const Region& r : map.regions) {
      if (map.trajectory.empty() && (r.seed - start).norm() > (goal - start).norm()) goal = r.seed;
    }
  } else {
    goal = ParseXyz("goal", a.goal);
  }
  auto within_extent = [](const char* name, const std::string& text, const Vec3& x) {
    if (!(x.cwiseAbs().maxCoeff() <= kMaxMapExtent)) {
      throw OptionError(name, text,
                        "a point within 1e15 of the origin (the extent navspace supports)");
    }
  };
  within_extent("start", a.start, start);
  within_extent("goal", a.goal, goal);

  const RobotShape shape =
      a.robot_radius > 0.0 ? RobotShape::Sphere(a.robot_radius) : RobotShape::Point();
  using Clock = std::chrono::steady_clock;
  Points waypoints;
  std::string status;
  std::vector<int> region_sequence;
  NearestRegion nearest;
  double plan_s = 0.0;
  if (a.planner == "regiongraph") {
    const auto t_build = Clock::now();
    RegionIndexOptions io;
    io.robot_radius = a.robot_radius;
    auto index = std::make_shared<RegionIndex>(map.regions, io);
    const RegionGraph graph(map, index);
    const double build_s = std::chrono::duration<double>(Clock::now() - t_build).count();
    RegionPlanOptions po;
    po.shortcut = !a.no_shortcut && !a.optimize;  // the optimizer needs overlapping neighbours
    const auto t0 = Clock::now();
    const RegionPath path = graph.Plan(start, goal, po);
    plan_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("region graph: %d regions, %d overlaps, index and graph built in %.1f ms\n",
                graph.num_nodes(), graph.num_edges(), 1e3 * build_s);
    status = ToString(path.status);
    waypoints = path.waypoints;
    region_sequence = path.regions;
    nearest = path.nearest;
    if (!path.solved()) std::fprintf(stderr, "navspace: %s\n", path.message.c_str());
  } else {
    ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
    const ompl::RegionSetup rs = ompl::MakeRegionSetup(map, shape);
    const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
    ob::ScopedState<> s(si), g(si);
    for (int k = 0; k < 3; ++k) {
      s[k] = start[k];
      g[k] = goal[k];
    }
    if (!si->isValid(s.get()) || !si->isValid(g.get())) {
      const bool start_bad = !si->isValid(s.get());
      nearest = rs.queries->index().Nearest(start_bad ? start : goal);
      status = start_bad ? ToString(PlanStatus::kStartOutside) : ToString(PlanStatus::kGoalOutside);
      if (nearest.region < 0) {
        std::fprintf(stderr,
                     "navspace: the %s lies in no region; no region is within reach of it\n",
                     start_bad ? "start" : "goal");
      } else {
        std::fprintf(stderr,
                     "navspace: the %s lies in no region; nearest is region %d at distance %g\n",
                     start_bad ? "start" : "goal", nearest.region, nearest.distance);
      }
    } else {
      rs.setup->setStartAndGoalStates(s, g);
      if (a.planner == "rrtconnect") rs.setup->setPlanner(std::make_shared<og::RRTConnect>(si));
      if (a.planner == "rrtstar") rs.setup->setPlanner(std::make_shared<og::RRTstar>(si));
      if (a.planner == "prm") rs.setup->setPlanner(std::make_shared<og::PRM>(si));
      const auto t0 = Clock::now();
      const ob::PlannerStatus st = rs.setup->solve(a.time);
      if (st == ob::PlannerStatus::EXACT_SOLUTION) rs.setup->simplifySolution();
      plan_s = std::chrono::duration<double>(Clock::now() - t0).count();
      status = st == ob::PlannerStatus::EXACT_SOLUTION ? "solved" : st.asString();
      if (st == ob::PlannerStatus::EXACT_SOLUTION) {
        const og::PathGeometric& p = rs.setup->getSolutionPath();
        for (size_t k = 0; k < p.getStateCount(); ++k) {
          const double* v = p.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
          waypoints.emplace_back(v[0], v[1], v[2]);
        }
      }
    }
  }

  const bool solved = status == "solved";
  double length = PathLength(waypoints), clearance_raw = 0.0, clearance_kept = 0.0;
  bool kept_free = false;
  RawCloud raw_cloud = raw_future.get();
  const Points& raw = raw_cloud.points ? *raw_cloud.points : map.obstacles;
  const std::string& raw_source = raw_cloud.source;
  if (solved) {
    // The kept points' hierarchy (the raw points' was made beside the reading: navspace plan
    // 93 to 81 ms on the built-in world, 104 to 103 on ORB-SLAM2, where that thread's reading
    // and hierarchy compete with the index and graph for this machine's two cores).
    std::unique_ptr<const fcl::PointCloudChecker> kept_own;
    if (!map.obstacles.empty() && raw_cloud.check) {
      kept_own = std::make_unique<const fcl::PointCloudChecker>(map.obstacles);
    }
    if (!raw_cloud.check) {
      raw_cloud.check = std::make_unique<const fcl::PointCloudChecker>(raw);  // the kept points
    }
    clearance_raw = raw_cloud.check->PathClearance(waypoints);
    const fcl::PointCloudChecker& kept_check = kept_own ? *kept_own : *raw_cloud.check;
    clearance_kept = kept_check.PathClearance(waypoints);
    kept_free = kept_check.PathFree(waypoints, a.robot_radius + map.margin * (1.0 - 1e-9));
  }

  nlohmann::json j;
  j["format"] = "navspace.path/1";
  j["map"] = a.map;
  j["planner"] = a.planner;
  j["status"] = status;
  j["start"] = ToJson(start);
  j["goal"] = ToJson(goal);
  j["robot_radius"] = a.robot_radius;
  j["waypoints"] = nlohmann::json::array();
  for (const Vec3& w : waypoints) j["waypoints"].push_back(ToJson(w));
  j["regions"] = region_sequence;
  j["length"] = length;
  j["planning_time_s"] = plan_s;
  if (solved) {
    j["min_clearance_raw_points"] = clearance_raw;
    j["min_clearance_kept_points"] = clearance_kept;
    j["clearance_source"] = raw_source;
    j["free_of_kept_points_by_fcl"] = kept_free;
  } else if (nearest.region >= 0) {
    j["nearest_region"] = {{"region", nearest.region}, {"distance", nearest.distance}};
  }
  // The smooth trajectory through the path's regions.
  std::optional<trajectory::CorridorTrajectory> smooth;
  if (a.optimize && solved) {
    if (!vmax) corridor.max_velocity = trajectory::AutoLimit(map);
    if (!amax) corridor.max_acceleration = trajectory::AutoLimit(map);
    trajectory::State s0, s1;
    s0.position = start;
    s1.position = goal;
    smooth = trajectory::OptimizeCorridor(map, region_sequence, s0, s1, corridor);
    const nlohmann::json tj = TrajectoryJson(*smooth, corridor);
    WriteTextFileAtomically(out.Stage("trajectory.json"), tj.dump(1) + "\n");
    const std::vector<trajectory::TrajectorySample> samples =
        trajectory::SampleTrajectory(smooth->curve, 0.01);
    std::ostringstream csv;
    csv.precision(12);
    csv << "t,x,y,z,vx,vy,vz,ax,ay,az\n";
    std::vector<double> times, speeds, accelerations;
    Points curve;
    for (const trajectory::TrajectorySample& q : samples) {
      csv << q.t << "," << q.position.x() << "," << q.position.y() << "," << q.position.z() << ","
          << q.velocity.x() << "," << q.velocity.y() << "," << q.velocity.z() << ","
          << q.acceleration.x() << "," << q.acceleration.y() << "," << q.acceleration.z() << "\n";
      times.push_back(q.t);
      speeds.push_back(q.velocity.norm());
      accelerations.push_back(q.acceleration.norm());
      curve.push_back(q.position);
    }
    WriteTextFileAtomically(out.Stage("trajectory.csv"), csv.str());
    const std::string profile = RenderProfileSvg(
        "navspace plan --optimize: " + std::string(trajectory::ToString(smooth->status)) + ", " +
            std::to_string(smooth->curve.pieces.size()) + " pieces, C" +
            std::to_string(corridor.continuity),
        times,
        {{"speed", "map units/s", speeds, corridor.max_velocity},
         {"acceleration", "map units/s^2", accelerations, corridor.max_acceleration}});
    WriteTextFileAtomically(out.Stage("trajectory_profile.svg"), profile);
  }
  TopViewOptions view;
  view.title = "navspace plan (" + a.planner + "): " + status +
               (solved ? ", length " + std::to_string(length).substr(0, 6) : std::string());
  if (solved) view.paths.push_back(waypoints);
  if (smooth && smooth->status == trajectory::CorridorStatus::kSolved) {
    Points curve;
    for (const auto& q : trajectory::SampleTrajectory(smooth->curve, 0.05)) {
      curve.push_back(q.position);
    }
    view.trajectories.push_back(curve);
  }
  const std::string svg = RenderTopViewSvg(map, raw, view);
  WriteTextFileAtomically(out.Stage("top_view_path.svg"), svg);
  WriteTextFileAtomically(out.Stage("path.json"), j.dump(2) + "\n");
  out.Commit({}, "path.json");

  std::printf("planner %s: %s in %.3f ms\n", a.planner.c_str(), status.c_str(), 1e3 * plan_s);
  if (solved) {
    std::printf("path: %zu waypoints, length %.4g map units (straight line %.4g)\n",
                waypoints.size(), length, (goal - start).norm());
    std::printf("minimum clearance: %.4g to the %s, %.4g to the kept points (FCL)\n", clearance_raw,
                raw_source.c_str(), clearance_kept);
    std::printf("swept sphere of radius %g (robot + margin) free of the kept points: %s\n",
                a.robot_radius + map.margin, kept_free ? "yes" : "NO");
  }
  if (smooth) {
    if (smooth->status == trajectory::CorridorStatus::kSolved) {
      std::printf(
          "trajectory: %zu pieces of degree %d, %.4g s, peak speed %.4g of %.4g, peak "
          "acceleration %.4g of %.4g, %d convex solves in %.1f ms\n",
          smooth->curve.pieces.size(), 2 * corridor.continuity + 1, smooth->duration,
          smooth->peak_speed, corridor.max_velocity, smooth->peak_acceleration,
          corridor.max_acceleration, smooth->convex_solves, 1e3 * smooth->solve_s);
    } else {
      std::fprintf(stderr, "navspace: no trajectory (%s): %s\n",
                   trajectory::ToString(smooth->status), smooth->message.c_str());
    }
  }
  std::printf("output: %s\n", out.dir().c_str());
  if (smooth && smooth->status != trajectory::CorridorStatus::kSolved) return 3;
  return solved ? 0 : 3;
}

}  // namespace navspace::cli
