#pragma once
/// @file
/// One call from a navspace map to an OMPL SimpleSetup with region validity and exact motion
/// checking; pick any OMPL planner afterwards (ss->setPlanner(...)).

#include <ompl/geometric/SimpleSetup.h>

#include <memory>

#include "navspace/ompl/region_validity.h"

namespace navspace::ompl {

enum class SpaceKind { kR3, kSE3 };

struct RegionSetup {
  std::shared_ptr<::ompl::geometric::SimpleSetup> setup;
  std::shared_ptr<const RegionQueries> queries;
};

/// State space bounded by the regions' union (grown by `pad`), validity checker and exact
/// motion validator installed.
RegionSetup MakeRegionSetup(const FreeSpaceMap& map, const RobotShape& shape,
                            SpaceKind kind = SpaceKind::kR3, double pad = 0.0);

}  // namespace navspace::ompl
