#include <gtest/gtest.h>

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <random>
#include <thread>

#include "navspace/ompl/region_graph_planner.h"
#include "navspace/ompl/setup.h"
#include "planning/planning_fixture.h"
#include "test_util.h"

namespace navspace::ompl {
namespace {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

void SetPosition(const Vec3& x, ob::State* s, bool se3) {
  if (se3) {
    auto* t = s->as<ob::SE3StateSpace::StateType>();
    t->setXYZ(x.x(), x.y(), x.z());
    t->rotation().setIdentity();
  } else {
    double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    v[0] = x.x();
    v[1] = x.y();
    v[2] = x.z();
  }
}

void SetPose(const Vec3& x, const Eigen::Quaterniond& q, ob::State* s) {
  auto* t = s->as<ob::SE3StateSpace::StateType>();
  t->setXYZ(x.x(), x.y(), x.z());
  t->rotation().w = q.w();
  t->rotation().x = q.x();
  t->rotation().y = q.y();
  t->rotation().z = q.z();
}

// A uniformly random rotation (Shoemake's method), from the test's own generator so that the
// test does not depend on OMPL's per-process seed.
Eigen::Quaterniond RandomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2.0 * M_PI * u(rng), u3 = 2.0 * M_PI * u(rng);
  const double a = std::sqrt(1.0 - u1), c = std::sqrt(u1);
  return Eigen::Quaterniond(c * std::cos(u3), a * std::sin(u2), a * std::cos(u2), c * std::sin(u3));
}

TEST(RegionValidityChecker, AgreesWithTheIndexAndReportsBoundedClearance) {
  const auto& b = test::SquareLoop();
  const RegionSetup rs = MakeRegionSetup(b.map, RobotShape::Sphere(0.05));
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  si->setup();
  const auto& checker = *si->getStateValidityChecker();
  EXPECT_EQ(checker.getSpecs().clearanceComputationType,
            ob::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE);
  ob::StateSamplerPtr sampler = si->allocStateSampler();
  ob::State* s = si->allocState();
  int valid = 0;
  for (int k = 0; k < 5000; ++k) {
    sampler->sampleUniform(s);
    const Vec3 x(s->as<ob::RealVectorStateSpace::StateType>()->values[0],
                 s->as<ob::RealVectorStateSpace::StateType>()->values[1],
                 s->as<ob::RealVectorStateSpace::StateType>()->values[2]);
    const bool v = checker.isValid(s);
    ASSERT_EQ(v, rs.queries->index().Contains(x));
    ASSERT_EQ(v, checker.clearance(s) >= 0.0);
    valid += v;
  }
  EXPECT_GT(valid, 500);
  si->freeState(s);
}

TEST(RegionValidityChecker, RejectsUnsupportedSpaces) {
  const auto& b = test::SquareLoop();
  auto queries = std::make_shared<RegionQueries>(b.map, RobotShape::Point());
  auto si = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(2));
  EXPECT_THROW(RegionValidityChecker(si, queries), InputError);
  EXPECT_THROW(RegionQueries(b.map, RobotShape::Sphere(-1.0)), OptionError);
  // Null queries are the caller's mistake: an exception, not an abort.
  auto r3 = std::make_shared<ob::SpaceInformation>(std::make_shared<ob::RealVectorStateSpace>(3));
  EXPECT_THROW(RegionValidityChecker(r3, nullptr), InputError);
  EXPECT_THROW(RegionMotionValidator(r3, nullptr), InputError);
}

// The exact validator against OMPL's discrete one at a resolution far finer than its default:
// what the exact one accepts, the discrete one accepts; where the exact one cuts, the state
// just past the cut is invalid and lastValid is valid.
TEST(RegionMotionValidator, ExactAgainstFineDiscreteChecking) {
  const auto& b = test::SquareLoop();
  const RegionSetup rs = MakeRegionSetup(b.map, RobotShape::Sphere(0.05));
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  si->setStateValidityCheckingResolution(0.0005);
  si->setup();
  const auto exact = si->getMotionValidator();
  ob::DiscreteMotionValidator discrete(si);
  ob::StateSamplerPtr sampler = si->allocStateSampler();
  ob::State* a = si->allocState();
  ob::State* c = si->allocState();
  ob::State* last = si->allocState();
  const auto& checker = *si->getStateValidityChecker();
  int accepted = 0, cut = 0, both_cut = 0;
  for (int k = 0; k < 3000 && (accepted < 150 || cut < 150); ++k) {
    sampler->sampleUniform(a);
    if (!checker.isValid(a)) continue;
    sampler->sampleUniformNear(c, a, 2.0);
    if (!si->satisfiesBounds(c)) continue;
    std::pair<ob::State*, double> lv(last, -1.0);
    const bool ok = exact->checkMotion(a, c, lv);
    if (ok) {
      ++accepted;
      ASSERT_TRUE(discrete.checkMotion(a, c));
    } else {
      ++cut;
      ASSERT_GE(lv.second, 0.0);
      ASSERT_LT(lv.second, 1.0);
      ASSERT_TRUE(checker.isValid(last)) << "t " << lv.second;
      both_cut += !discrete.checkMotion(a, c);
    }
  }
  EXPECT_GE(accepted, 150);
  EXPECT_GE(cut, 150);
  // A discrete validator can step over a gap thinner than its resolution; the exact one
  // cannot. Here the two disagree on few motions only.
  EXPECT_GE(both_cut, cut * 95 / 100) << both_cut << " of " << cut;
  si->freeState(a);
  si->freeState(c);
  si->freeState(last);
}

// OMPL's own planners through SimpleSetup, and the region graph as an OMPL planner: each finds
// a path across the loop whose every motion the exact validator accepts.
TEST(OmplPlanners, SolveAcrossTheLoop) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_WARN);
  const auto& b = test::SquareLoop();
  const auto [start_x, goal_x] = test::FarApart(b.map);
  for (SpaceKind kind : {SpaceKind::kR3, SpaceKind::kSE3}) {
    for (int p = 0; p < 4; ++p) {
      const RegionSetup rs = MakeRegionSetup(b.map, RobotShape::Sphere(0.05), kind);
      const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
      ob::ScopedState<> start(si), goal(si);
      SetPosition(start_x, start.get(), kind == SpaceKind::kSE3);
      SetPosition(goal_x, goal.get(), kind == SpaceKind::kSE3);
      rs.setup->setStartAndGoalStates(start, goal);
      ob::PlannerPtr planner;
      if (p == 0) planner = std::make_shared<RegionGraphPlanner>(si, b.map, rs.queries);
      if (p == 1) planner = std::make_shared<og::RRTConnect>(si);
      if (p == 2) planner = std::make_shared<og::RRTstar>(si);
      if (p == 3) planner = std::make_shared<og::PRM>(si);
      rs.setup->setPlanner(planner);
      const ob::PlannerStatus status = rs.setup->solve(p == 2 || p == 3 ? 1.0 : 5.0);
      ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << planner->getName();
      const og::PathGeometric& path = rs.setup->getSolutionPath();
      EXPECT_TRUE(path.check()) << planner->getName();
      for (size_t k = 1; k < path.getStateCount(); ++k) {
        ASSERT_TRUE(si->checkMotion(path.getState(k - 1), path.getState(k))) << planner->getName();
      }
    }
  }
}

TEST(RegionGraphPlanner, StartOutsideIsInvalidStartWithTheNearestRegion) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const auto& b = test::SquareLoop();
  const RegionSetup rs = MakeRegionSetup(b.map, RobotShape::Point(), SpaceKind::kR3, 5.0);
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  auto planner = std::make_shared<RegionGraphPlanner>(si, b.map, rs.queries);
  ob::ScopedState<> start(si), goal(si);
  SetPosition(rs.queries->index().bounds().max() + Vec3(2.0, 0, 0), start.get(), false);
  SetPosition(b.map.regions.front().seed, goal.get(), false);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  planner->setProblemDefinition(pdef);
  planner->setup();
  EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::INVALID_START);
  EXPECT_EQ(planner->last_result().status, PlanStatus::kStartOutside);
  EXPECT_GT(planner->last_result().nearest.distance, 1.9);
}

// OMPL's benchmark tool runs the region graph beside RRTConnect and logs both.
TEST(RegionGraphPlanner, RunsInOmplsBenchmarkTool) {
  ::ompl::msg::setLogLevel(::ompl::msg::LOG_NONE);
  const auto& b = test::SquareLoop();
  const auto [start_x, goal_x] = test::FarApart(b.map);
  const RegionSetup rs = MakeRegionSetup(b.map, RobotShape::Sphere(0.05));
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  ob::ScopedState<> start(si), goal(si);
  SetPosition(start_x, start.get(), false);
  SetPosition(goal_x, goal.get(), false);
  rs.setup->setStartAndGoalStates(start, goal);
  ::ompl::tools::Benchmark bench(*rs.setup, "navspace square loop");
  bench.addPlanner(std::make_shared<RegionGraphPlanner>(si, b.map, rs.queries));
  bench.addPlanner(std::make_shared<og::RRTConnect>(si));
  ::ompl::tools::Benchmark::Request request(2.0, 1000.0, 3, 0.05, false, false, false);
  bench.benchmark(request);
  const std::string log = test::ScratchDir("ompl_benchmark") + "/run.log";
  ASSERT_TRUE(bench.saveResultsToFile(log.c_str()));
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("RegionGraph"), std::string::npos);
  EXPECT_NE(text.str().find("RRTConnect"), std::string::npos);
  ASSERT_EQ(bench.getRecordedExperimentData().planners.size(), 2u);
  for (const auto& planner : bench.getRecordedExperimentData().planners) {
    ASSERT_EQ(planner.runs.size(), 3u) << planner.name;
    for (const auto& run : planner.runs) EXPECT_EQ(run.at("solved BOOLEAN"), "1") << planner.name;
  }
}

// Box robots in SE(3): states and motions agree. A state isValid() accepts is reached by the
// motion validator (a zero-length motion is accepted exactly when the state is valid), every
// accepted motion is valid at every state along it, and a goal beside a wall, where the box fits
// but its bounding ball does not, is solved exactly by RRTConnect and by the region graph.
TEST(RegionMotionValidator, BoxStatesAndMotionsAgree) {
  const auto& b = test::SquareLoop();
  const RobotShape box = RobotShape::Box(Vec3(0.25, 0.06, 0.06));
  const RegionSetup rs = MakeRegionSetup(b.map, box, SpaceKind::kSE3);
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  si->setup();
  const auto& checker = *si->getStateValidityChecker();
  const auto& motion = *si->getMotionValidator();
  const RegionIndex& ball = rs.queries->motion_index();
  // Seed 3 draws a goal in a region too thin for the bounding ball (no anchor of its own), which
  // the region graph once reported as "the goal lies in no region".
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // States near the driven path with random orientations; keep those the box fits but the
  // bounding ball does not (beside a wall).
  std::vector<ob::State*> beside;
  ob::State* s = si->allocState();
  int valid = 0;
  for (int k = 0; k < 40000 && beside.size() < 60; ++k) {
    const Vec3 x = b.world.trajectory[k % b.world.trajectory.size()].position +
                   0.6 * Vec3(u(rng), u(rng), 0.3 * u(rng));
    SetPose(x, RandomRotation(rng), s);
    const bool v = checker.isValid(s);
    // Zero-length motions: accepted exactly when the state is valid.
    ASSERT_EQ(motion.checkMotion(s, s), v && si->satisfiesBounds(s));
    if (!v) continue;
    ++valid;
    if (!ball.Contains(x)) beside.push_back(si->cloneState(s));
  }
  ASSERT_GE(beside.size(), 30u) << valid;

  // Motions from each such state to a nearby valid one: every accepted motion is valid at 100
  // states along it, and most are accepted (the old bounding-ball check accepted none).
  int accepted = 0, tried = 0;
  ob::State* mid = si->allocState();
  for (ob::State* a : beside) {
    for (int k = 0; k < 20; ++k) {
      // Within 0.15 in position and 0.15 rad in orientation of a.
      const auto* sa = a->as<ob::SE3StateSpace::StateType>();
      const auto& ra = sa->rotation();
      const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
      SetPose(Vec3(sa->getX(), sa->getY(), sa->getZ()) + 0.15 * Vec3(u(rng), u(rng), u(rng)),
              Eigen::Quaterniond(ra.w, ra.x, ra.y, ra.z) *
                  Eigen::Quaterniond(Eigen::AngleAxisd(0.15 * u(rng), axis)),
              s);
      if (!checker.isValid(s)) continue;
      ++tried;
      if (!motion.checkMotion(a, s)) continue;
      ++accepted;
      for (int j = 1; j < 100; ++j) {
        si->getStateSpace()->interpolate(a, s, j / 100.0, mid);
        ASSERT_TRUE(checker.isValid(mid)) << j;
      }
    }
  }
  EXPECT_GT(accepted, tried / 4) << accepted << " of " << tried;

  // A goal beside a wall: exact solutions, every state along the paths valid.
  ob::ScopedState<> start(si);
  start = *beside.front();
  const Vec3 s0 = b.world.trajectory.front().position;
  SetPosition(s0, start.get(), true);
  ASSERT_TRUE(checker.isValid(start.get()));
  auto path_valid = [&](const og::PathGeometric& path) {
    for (size_t i = 0; i + 1 < path.getStateCount(); ++i) {
      if (!motion.checkMotion(path.getState(i), path.getState(i + 1))) return false;
      for (int j = 0; j <= 50; ++j) {
        si->getStateSpace()->interpolate(path.getState(i), path.getState(i + 1), j / 50.0, mid);
        if (!checker.isValid(mid)) return false;
      }
    }
    return true;
  };
  int solved_graph = 0, solved_rrt = 0;
  for (size_t g = 0; g < beside.size(); g += 6) {
    ob::ScopedState<> goal(si);
    goal = *beside[g];
    rs.setup->clear();
    rs.setup->setStartAndGoalStates(start, goal);
    auto planner = std::make_shared<RegionGraphPlanner>(si, b.map, rs.queries);
    rs.setup->setPlanner(planner);
    const ob::PlannerStatus st = rs.setup->solve(1.0);
    if (st == ob::PlannerStatus::EXACT_SOLUTION) {
      ++solved_graph;
      EXPECT_TRUE(path_valid(rs.setup->getSolutionPath())) << g;
    }
    rs.setup->clear();
    rs.setup->setPlanner(std::make_shared<og::RRTConnect>(si));
    // Until an exact solution, within a minute: the test asserts reachability, not speed (the
    // sanitizer builds run many times slower).
    const ob::PlannerTerminationCondition until_solved = ob::plannerOrTerminationCondition(
        ob::exactSolnPlannerTerminationCondition(rs.setup->getProblemDefinition()),
        ob::timedPlannerTerminationCondition(60.0));
    if (rs.setup->solve(until_solved) == ob::PlannerStatus::EXACT_SOLUTION) {
      ++solved_rrt;
      EXPECT_TRUE(path_valid(rs.setup->getSolutionPath())) << g;
    }
  }
  const int goals = static_cast<int>((beside.size() + 5) / 6);
  EXPECT_EQ(solved_graph, goals);
  EXPECT_EQ(solved_rrt, goals);
  si->freeState(s);
  si->freeState(mid);
  for (ob::State* a : beside) si->freeState(a);
}

TEST(RegionValidityChecker, ThreadSafe) {
  const auto& b = test::SquareLoop();
  const RegionSetup rs =
      MakeRegionSetup(b.map, RobotShape::Box(Vec3(0.1, 0.05, 0.05)), SpaceKind::kSE3);
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  si->setup();
  std::vector<ob::State*> states(2000);
  ob::StateSamplerPtr sampler = si->allocStateSampler();
  for (auto& s : states) {
    s = si->allocState();
    sampler->sampleUniform(s);
  }
  const auto& checker = *si->getStateValidityChecker();
  std::vector<char> serial(states.size());
  for (size_t i = 0; i < states.size(); ++i) serial[i] = checker.isValid(states[i]);
  std::vector<std::vector<char>> parallel(4, std::vector<char>(states.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = 0; i < states.size(); ++i) parallel[t][i] = checker.isValid(states[i]);
    });
  }
  for (auto& th : threads) th.join();
  for (const auto& p : parallel) EXPECT_EQ(p, serial);
  for (auto* s : states) si->freeState(s);
}

}  // namespace
}  // namespace navspace::ompl
