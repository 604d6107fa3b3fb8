// The property the planning integration rests on: whenever the region checker says a state or a
// motion is valid, FCL against the kept points says the robot is free.
#include <gtest/gtest.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <random>

#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/ompl/setup.h"
#include "planning/planning_fixture.h"

namespace navspace::ompl {
namespace {

namespace ob = ::ompl::base;

// Regions built with margin 0.1; robots whose extent plus the checker's erosion fit within it.
TEST(RegionsVersusFcl, ValidStatesAndMotionsAreFreeOfKeptPoints) {
  const auto& b = test::SquareLoopWithMargin();
  const fcl::PointCloudChecker checker(b.map.obstacles);
  struct Case {
    RobotShape shape;
    SpaceKind kind;
  };
  // Kept points stay `margin` outside every face; the checker erodes the regions by the robot's
  // extent; so the robot grown by the margin is free.
  const double margin = b.map.margin;
  ASSERT_NEAR(margin, 0.1, 1e-12);
  const std::vector<Case> cases{{RobotShape::Sphere(0.05), SpaceKind::kR3},
                                {RobotShape::Sphere(0.1), SpaceKind::kSE3},
                                {RobotShape::Box(Vec3(0.2, 0.08, 0.05)), SpaceKind::kSE3},
                                {RobotShape::Capsule(0.05, 0.15), SpaceKind::kSE3}};
  for (const Case& c : cases) {
    const RegionSetup rs = MakeRegionSetup(b.map, c.shape, c.kind);
    const ob::SpaceInformationPtr& si = rs.setup->getSpaceInformation();
    si->setup();
    ob::StateSamplerPtr sampler = si->allocStateSampler();
    ob::State* s = si->allocState();
    ob::State* t = si->allocState();
    ob::State* mid = si->allocState();
    const StateReader reader(si->getStateSpace());
    // The robot FCL checks: grown by the margin. A box grown by margin / sqrt(3) along each
    // axis lies inside the box swept by a ball of radius margin, which the certificate clears.
    RobotShape grown = c.shape;
    if (grown.kind == RobotShape::Kind::kSphere || grown.kind == RobotShape::Kind::kCapsule) {
      grown.radius += margin * (1.0 - 1e-6);  // a capsule grown by a ball is a capsule
    }
    if (grown.kind == RobotShape::Kind::kBox) {
      grown.half_extents.array() += margin / std::sqrt(3.0) * (1.0 - 1e-6);
    }
    int valid_states = 0, valid_motions = 0;
    for (int k = 0; k < 4000; ++k) {
      sampler->sampleUniform(s);
      if (!si->isValid(s)) continue;
      ++valid_states;
      const Vec3 x = reader.Position(s);
      ASSERT_TRUE(checker.Free(grown, x, reader.Orientation(s))) << x.transpose();
      sampler->sampleUniformNear(t, s, 1.5);
      if (!si->satisfiesBounds(t) || !si->checkMotion(s, t)) continue;
      ++valid_motions;
      if (c.shape.kind == RobotShape::Kind::kSphere) {
        const double swept = c.shape.BoundingRadius() + margin * (1.0 - 1e-6);
        ASSERT_TRUE(checker.PathFree({x, reader.Position(t)}, swept)) << x.transpose();
      } else {
        // Boxes and capsules turn along the motion: FCL checks the grown shape at the
        // interpolated states (position linear, orientation along the shorter arc).
        for (int j = 0; j <= 40; ++j) {
          si->getStateSpace()->interpolate(s, t, j / 40.0, mid);
          ASSERT_TRUE(checker.Free(grown, reader.Position(mid), reader.Orientation(mid)))
              << x.transpose() << " at " << j;
        }
      }
    }
    EXPECT_GT(valid_states, 400);
    EXPECT_GT(valid_motions, 100);
    si->freeState(s);
    si->freeState(t);
    si->freeState(mid);
  }
}

}  // namespace
}  // namespace navspace::ompl
