// Plan with OMPL's own planners on navspace regions: build the built-in world's map, hand it to
// an OMPL SimpleSetup (region validity checker, exact motion validator), solve with RRTConnect,
// RRT* and PRM and with the region graph as an OMPL planner, and check every path against the
// kept map points with FCL.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <cstdio>

#include "navspace/pipeline/build.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/ompl/region_graph_planner.h"
#include "navspace/ompl/setup.h"
#include "navspace/world/synthetic_world.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using navspace::Vec3;

int main() {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  // 1. Regions, built with a margin so that a sphere robot of radius 0.1 fits.
  const navspace::SyntheticWorld world = navspace::MakeBuiltInWorld("square_loop", 1);
  navspace::BuildOptions options;
  options.inflation.margin = 0.1;
  const navspace::FreeSpaceMap map = navspace::BuildFreeSpace(world.map, world.trajectory, options);

  // 2. Start at the first pose, goal at the pose farthest from it.
  const Vec3 start = map.trajectory.front().position;
  Vec3 goal = start;
  for (const navspace::Pose& p : map.trajectory) {
    if ((p.position - start).norm() > (goal - start).norm()) goal = p.position;
  }

  // 3. The independent check: swept spheres against the kept points.
  const navspace::fcl::PointCloudChecker fcl(map.obstacles);
  const double radius = 0.05;  // the robot; regions are eroded by it, the margin comes on top
  int failures = 0;
  for (const char* name : {"RegionGraph", "RRTConnect", "RRTstar", "PRM"}) {
    const navspace::ompl::RegionSetup rs =
        navspace::ompl::MakeRegionSetup(map, navspace::RobotShape::Sphere(radius));
    const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
    ob::ScopedState<> s(si), g(si);
    for (int k = 0; k < 3; ++k) {
      s[k] = start[k];
      g[k] = goal[k];
    }
    rs.setup->setStartAndGoalStates(s, g);
    const std::string n = name;
    if (n == "RegionGraph")
      rs.setup->setPlanner(
          std::make_shared<navspace::ompl::RegionGraphPlanner>(si, map, rs.queries));
    if (n == "RRTConnect") rs.setup->setPlanner(std::make_shared<og::RRTConnect>(si));
    if (n == "RRTstar") rs.setup->setPlanner(std::make_shared<og::RRTstar>(si));
    if (n == "PRM") rs.setup->setPlanner(std::make_shared<og::PRM>(si));
    const ob::PlannerStatus status = rs.setup->solve(1.0);
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      std::printf("%-12s %s\n", name, status.asString().c_str());
      ++failures;
      continue;
    }
    const og::PathGeometric& path = rs.setup->getSolutionPath();
    navspace::Points waypoints;
    for (size_t k = 0; k < path.getStateCount(); ++k) {
      const double* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
      waypoints.emplace_back(v[0], v[1], v[2]);
    }
    const bool free = fcl.PathFree(waypoints, radius + map.margin * (1.0 - 1e-9));
    std::printf(
        "%-12s solved in %7.2f ms, length %6.3f, clearance to kept points %.3f, FCL free: %s\n",
        name, 1e3 * rs.setup->getLastPlanComputationTime(), path.length(),
        fcl.PathClearance(waypoints), free ? "yes" : "NO");
    failures += !free;
  }
  return failures == 0 ? 0 : 1;
}
