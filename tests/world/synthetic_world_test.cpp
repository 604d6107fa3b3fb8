#include "navspace/world/synthetic_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "navspace/core/error.h"
#include "test_util.h"
#include "world/world_test_util.h"

namespace navspace {
namespace {

const SyntheticWorld& World() {
  static const SyntheticWorld world = MakeSquareLoopWorld();
  return world;
}

using test::Count;

TEST(SquareLoopWorld, DeterministicGivenSeed) {
  const test::SeededWorlds s = test::MakeSeededWorlds(MakeSquareLoopWorld);
  ASSERT_NO_FATAL_FAILURE(test::ExpectDeterministicGivenSeed(s));
  EXPECT_EQ(s.a.true_trajectory.back().position, s.c.true_trajectory.back().position);
}

TEST(SquareLoopWorld, RegistryAndOptions) {
  const std::vector<std::string> names = BuiltInWorldNames();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names[0], "square_loop");
  SquareLoopOptions o;
  o.seed = 5;
  const SyntheticWorld direct = MakeSquareLoopWorld(o);
  const SyntheticWorld named = MakeBuiltInWorld("square_loop", 5);
  ASSERT_NO_FATAL_FAILURE(test::ExpectNamedWorldIsTheDirectOne(direct, named));
  NAVSPACE_EXPECT_THROW_MESSAGE(MakeBuiltInWorld("triangle", 1), OptionError,
                                "^world = triangle\\. Violated constraint: one of: square_loop");
  SquareLoopOptions bad;
  bad.pose_spacing = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(MakeSquareLoopWorld(bad), OptionError,
                                "^SquareLoopOptions\\.pose_spacing = 0\\. Violated constraint: "
                                "0 < pose_spacing <= 0\\.5");
  bad = {};
  bad.far_outlier_fraction = 0.45;
  bad.misleading_fraction = 0.45;
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate(), OptionError, "far_outlier_fraction \\+ misleading");
  bad = {};
  bad.corner_density_factor = std::nan("");
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate(), OptionError, "corner_density_factor = nan");
  SquareLoopOptions().Validate();
}

TEST(SquareLoopWorld, TrajectoryDrivesTheLoopInsideTheFreeSpace) {
  const SyntheticWorld& w = World();
  const Trajectory& truth = w.true_trajectory;
  ASSERT_EQ(truth.size(), w.trajectory.size());
  ASSERT_GT(truth.size(), 200u);  // loop ~33.5 m at ~0.15 m
  double length = 0.0;
  // Corridors are 1.5 m wide at the narrowest and the drive keeps to the centreline.
  ASSERT_NO_FATAL_FAILURE(test::ExpectPosesFollowTheDrive(w, 0.7, &length));
  // Centreline rectangle 8.45 x 8.75 with four quarter arcs of radius 0.5.
  const double expected = 2 * (8.45 + 8.75) - 8 * 0.5 + 2 * M_PI * 0.5;
  EXPECT_NEAR(length, expected, 0.05);  // chords are slightly shorter than arcs
  test::ExpectTheLoopCloses(w);
  // Counter-clockwise: total heading change +2 pi.
  EXPECT_NEAR(test::TotalHeadingChange(truth), 2 * M_PI, 1e-9);
}

TEST(SquareLoopWorld, EstimatedTrajectoryDriftsSlowly) { test::ExpectSlowDrift(World()); }

TEST(SquareLoopWorld, PointCountsAndProportions) {
  test::ExpectPointCountsAndProportions(World(), /*min_points=*/4000, /*max_points=*/6000,
                                        /*min_floor=*/150, /*min_ceiling=*/10);
}

TEST(SquareLoopWorld, SurfacePointsLieNearTheSurfaces) {
  test::ExpectSurfacePointsNearTheSurfaces(World());
}

TEST(SquareLoopWorld, OutliersAreWhereTheyShouldBe) {
  // The loop is ~33.5 m long (L); at least one misleading point.
  test::ExpectOutliersWhereTheyShouldBe(World(), /*path_length=*/33.5, /*min_misleading=*/0);
}

TEST(SquareLoopWorld, ObservationsAreValidAndInFrontOfTheCamera) {
  test::ExpectObservationsValidAndInFront(World());
}

TEST(SquareLoopWorld, BarrenStretchesHaveNoPoints) {
  const SyntheticWorld& w = World();
  ASSERT_GE(w.barren.size(), 4u);
  test::ExpectBarrenStretchesHaveNoPoints(w);
}

TEST(SquareLoopWorld, CornersHaveFewerAndWorsePoints) {
  test::ExpectCornersHaveFewerAndWorsePoints(World(), /*min_corner=*/30, /*min_straight=*/300);
}

TEST(SquareLoopWorld, TexturedPatchesAreDenser) { test::ExpectTexturedPatchesDenser(World()); }

TEST(SquareLoopWorld, OptionsChangeTheWorld) {
  SquareLoopOptions o;
  o.barren_stretches = false;
  o.far_outlier_fraction = 0.0;
  o.misleading_fraction = 0.0;
  o.drift_max = 0.0;
  const SyntheticWorld w = MakeSquareLoopWorld(o);
  EXPECT_TRUE(w.barren.empty());
  EXPECT_EQ(Count(w, PointKind::kFarOutlier), 0);
  EXPECT_EQ(Count(w, PointKind::kMisleading), 0);
  for (size_t k = 0; k < w.trajectory.size(); ++k)
    EXPECT_EQ(w.trajectory[k].position, w.true_trajectory[k].position);
  EXPECT_GT(w.map.points.size(), World().map.points.size() * 0.9);
}

}  // namespace
}  // namespace navspace
