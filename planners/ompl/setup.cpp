#include "navspace/ompl/setup.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

namespace navspace::ompl {

namespace ob = ::ompl::base;

RegionSetup MakeRegionSetup(const FreeSpaceMap& map, const RobotShape& shape, SpaceKind kind,
                            double pad) {
  RegionSetup out;
  out.queries = std::make_shared<RegionQueries>(map, shape);
  ob::StateSpacePtr space;
  if (kind == SpaceKind::kSE3) {
    space = std::make_shared<ob::SE3StateSpace>();
  } else {
    space = std::make_shared<ob::RealVectorStateSpace>(3);
  }
  SetBoundsFromRegions(out.queries->index(), pad, space.get());
  out.setup = std::make_shared<::ompl::geometric::SimpleSetup>(space);
  const ob::SpaceInformationPtr& si = out.setup->getSpaceInformation();
  out.setup->setStateValidityChecker(std::make_shared<RegionValidityChecker>(si, out.queries));
  si->setMotionValidator(std::make_shared<RegionMotionValidator>(si, out.queries));
  return out;
}

}  // namespace navspace::ompl
