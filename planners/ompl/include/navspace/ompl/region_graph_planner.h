#pragma once
/// @file
/// The region-adjacency graph as an OMPL planner, so OMPL's benchmark tools can run it beside
/// RRTConnect and friends: A* over regions, then a piecewise linear path through the overlaps
/// (see navspace/planning/region_graph.h), inside the regions by construction.

#include <ompl/base/Planner.h>

#include <memory>

#include "navspace/ompl/region_validity.h"
#include "navspace/planning/region_graph.h"

namespace navspace::ompl {

class RegionGraphPlanner : public ::ompl::base::Planner {
 public:
  /// The graph is built on the queries' motion index, so every waypoint and piece is valid for
  /// the robot shape (in any orientation for boxes).
  RegionGraphPlanner(const ::ompl::base::SpaceInformationPtr& si, const FreeSpaceMap& map,
                     std::shared_ptr<const RegionQueries> queries);
  /// EXACT_SOLUTION with the path; INVALID_START / INVALID_GOAL where either lies in no region
  /// (the nearest region and its distance are in last_result()); ABORT (OMPL 1.5 has no
  /// INFEASIBLE) where no chain of overlaps joins them; last_result() says which.
  ::ompl::base::PlannerStatus solve(const ::ompl::base::PlannerTerminationCondition& ptc) override;
  using ::ompl::base::Planner::solve;
  void clear() override;

  /// The region path of the last solve().
  const RegionPath& last_result() const { return last_; }
  const RegionGraph& graph() const { return *graph_; }
  /// Shortcut the overlap path with exact straight segments (default on).
  void setShortcut(bool on) { options_.shortcut = on; }

 private:
  std::shared_ptr<const RegionQueries> queries_;
  std::shared_ptr<const RegionGraph> graph_;
  StateReader reader_;
  RegionPlanOptions options_;
  RegionPath last_;
};

}  // namespace navspace::ompl
