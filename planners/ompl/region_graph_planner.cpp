#include "navspace/ompl/region_graph_planner.h"

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <optional>

#include "navspace/core/primitives.h"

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
  // A box or capsule beside a wall fits where its bounding ball (the graph's erosion) does not:
  // the path goes from there to an anchor in the same region at the state's own orientation.
  const Vec3 start_x = reader_.Position(start), goal_x = reader_.Position(goal);
  const std::optional<Vec3> start_anchor = queries_->Anchor(start_x, reader_.Orientation(start));
  const std::optional<Vec3> goal_anchor = queries_->Anchor(goal_x, reader_.Orientation(goal));
  last_ = graph_->Plan(start_anchor.value_or(start_x), goal_anchor.value_or(goal_x), options_);
  if (last_.solved()) {
    if (start_anchor) last_.waypoints.insert(last_.waypoints.begin(), start_x);
    if (goal_anchor) last_.waypoints.push_back(goal_x);
    last_.length = PathLength(last_.waypoints);
  }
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
    // From a state to its anchor the orientation stays the state's own.
    if (reader_.is_se3() && start_anchor && k <= 1) si_->getStateSpace()->copyState(s, start);
    if (reader_.is_se3() && goal_anchor && k + 2 >= last_.waypoints.size()) {
      si_->getStateSpace()->copyState(s, goal);
    }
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
