// A downstream user of the installed package: builds free space from its own map points (an L
// shaped corridor with walls, floor and ceiling, sparse and noisy) and the trajectory that drove
// it, plans across it with OMPL's RRTConnect through navspace::ompl::MakeRegionSetup, and
// checks the path against the kept points with FCL. Exit 0 only if all of it holds.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "navspace/pipeline/build.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/ompl/setup.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using navspace::Vec3;

int main() {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  // Corridor 2 wide, 2.5 high, along x from 0 to 10, then along y from 0 to 10 (x in 8..10).
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  navspace::Points points;
  auto add = [&](double x, double y, double z) {
    points.emplace_back(x + noise(rng), y + noise(rng), z + noise(rng));
  };
  for (int i = 0; i < 6000; ++i) {
    const double a = 12.0 * u(rng), z = 2.5 * u(rng);
    add(a - 1.0, -1.0, z);                     // outer wall of the first leg
    if (a < 8.0) add(a - 1.0, 1.0, z);         // inner wall of the first leg
    add(10.0 + 1.0, a - 1.0, z);               // outer wall of the second leg
    if (a > 2.0) add(10.0 - 1.0, a - 1.0, z);  // inner wall of the second leg
    const double s = 10.0 * u(rng), w = 2.0 * u(rng) - 1.0;
    for (double h : {0.0, 2.5}) {
      add(s, w, h);
      add(10.0 + w, s, h);
    }
  }
  navspace::Trajectory trajectory;
  for (double s = 0.0; s <= 20.0 + 1e-9; s += 0.25) {
    navspace::Pose p;
    p.timestamp = s;
    p.position = s <= 10.0 ? Vec3(s, 0.0, 1.2) : Vec3(10.0, s - 10.0, 1.2);
    trajectory.push_back(p);
  }

  navspace::BuildOptions options;
  options.inflation.margin = 0.05;
  navspace::BuildReport report;
  const navspace::FreeSpaceMap map = navspace::BuildFreeSpace(points, trajectory, options, &report);
  std::printf("downstream: %d regions, %d certified, from %zu kept points\n", report.regions,
              report.certified_regions, map.obstacles.size());
  if (report.regions == 0 || report.certified_regions != report.regions) return 1;

  const double radius = 0.1;
  const navspace::ompl::RegionSetup rs =
      navspace::ompl::MakeRegionSetup(map, navspace::RobotShape::Sphere(radius));
  const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
  ob::ScopedState<> start(si), goal(si);
  const Vec3 a = trajectory.front().position, b = trajectory.back().position;
  for (int k = 0; k < 3; ++k) {
    start[k] = a[k];
    goal[k] = b[k];
  }
  rs.setup->setStartAndGoalStates(start, goal);
  rs.setup->setPlanner(std::make_shared<og::RRTConnect>(si));
  if (rs.setup->solve(5.0) != ob::PlannerStatus::EXACT_SOLUTION) {
    std::printf("downstream: RRTConnect found no path\n");
    return 1;
  }
  const og::PathGeometric& path = rs.setup->getSolutionPath();
  navspace::Points waypoints;
  for (size_t k = 0; k < path.getStateCount(); ++k) {
    const double* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
    waypoints.emplace_back(v[0], v[1], v[2]);
  }
  // The corner is reached only by turning: a straight segment from start to goal leaves it.
  const navspace::fcl::PointCloudChecker fcl(map.obstacles);
  const bool free = fcl.PathFree(waypoints, radius + map.margin * (1.0 - 1e-9));
  const bool straight_free = fcl.PathFree({a, b}, radius);
  std::printf(
      "downstream: RRTConnect path of %zu states, length %.2f (straight line %.2f), "
      "clearance %.3f, FCL free: %s, straight line free: %s\n",
      waypoints.size(), path.length(), (b - a).norm(), fcl.PathClearance(waypoints),
      free ? "yes" : "NO", straight_free ? "yes" : "no");
  return free && !straight_free ? 0 : 1;
}
