#include "navspace/ompl/region_graph_planner.h"

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>

namespace navspace::ompl {

namespace ob = ::ompl::base;
namespace og = ::ompl::geometric;

RegionGraphPlanner::RegionGraphPlanner(const ob::SpaceInformationPtr& si, const FreeSpaceMap& map,
                                       std::shared_ptr<const RegionQueries> queries)
    : ob::Planner(si, "RegionGraph"), queries_(std::move(queries)), reader_(si->getStateSpace()) {
  // Share the queries' motion index: the graph's waypoints are valid for the robot's shape.
  std::shared_ptr<const RegionIndex> index(queries_, &queries_->motion_index());
  graph_ = std::make_shared<RegionGraph>(map, index);
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = false;
  specs_.multithreaded = false;
}

void RegionGraphPlanner::clear() {
  ob::Planner::clear();
  last_ = RegionPath();
}

ob::PlannerStatus RegionGraphPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  // The raw start and goal: OMPL's input-state helper drops invalid ones silently, and the
  // nearest region is exactly what a user of an invalid start needs to hear about.
  if (pdef_->getStartStateCount() == 0) return ob::PlannerStatus::INVALID_START;
  const ob::State* start = pdef_->getStartState(0);
  const ob::State* goal = nullptr;
  if (const auto* g = dynamic_cast<const ob::GoalState*>(pdef_->getGoal().get())) {
    goal = g->getState();
  } else {
    goal = pis_.nextGoal(ptc);
  }
  if (goal == nullptr) return ob::PlannerStatus::INVALID_GOAL;
  last_ = graph_->Plan(reader_.Position(start), reader_.Position(goal), options_);
  // OMPL_WARN spells ompl::msg, which inside this namespace would be navspace::ompl.
  auto warn = [&] {
    ::ompl::msg::log(__FILE__, __LINE__, ::ompl::msg::LOG_WARN, "%s: %s", getName().c_str(),
                     last_.message.c_str());
  };
  switch (last_.status) {
    case PlanStatus::kStartOutside:
      warn();
      return ob::PlannerStatus::INVALID_START;
    case PlanStatus::kGoalOutside:
      warn();
      return ob::PlannerStatus::INVALID_GOAL;
    case PlanStatus::kNoPath:
      warn();
      return ob::PlannerStatus::ABORT;  // OMPL 1.5 has no INFEASIBLE status
    case PlanStatus::kSolved:
      break;
  }
  // Waypoints as states; orientations (SE(3)) interpolated from start to goal by arc length.
  auto path = std::make_shared<og::PathGeometric>(si_);
  double along = 0.0;
  for (size_t k = 0; k < last_.waypoints.size(); ++k) {
    if (k > 0) along += (last_.waypoints[k] - last_.waypoints[k - 1]).norm();
    ob::State* s = si_->allocState();
    const double t = last_.length > 0.0 ? along / last_.length : 1.0;
    si_->getStateSpace()->interpolate(start, goal, t, s);
    const Vec3& w = last_.waypoints[k];
    if (reader_.is_se3()) {
      s->as<ob::SE3StateSpace::StateType>()->setXYZ(w.x(), w.y(), w.z());
    } else {
      double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
      v[0] = w.x();
      v[1] = w.y();
      v[2] = w.z();
    }
    path->append(s);
    si_->freeState(s);
  }
  pdef_->addSolutionPath(path, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

}  // namespace navspace::ompl
