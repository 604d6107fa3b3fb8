// The "high_hall" built-in world: the two_loops world whose room is a hall 1.5 times as high as
// the corridors (a ground-truth ceiling zone), with walls, steps and ceiling points up there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "navspace/core/error.h"
#include "navspace/world/ground_truth.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"
#include "world/world_test_util.h"

namespace navspace {
namespace {

const SyntheticWorld& World() {
  static const SyntheticWorld world = MakeBuiltInWorld("high_hall", 1);
  return world;
}

constexpr double kFreeArea =
    8.0 * 7.0 + 9.6 * 8.7 - 1.6 * 1.7 + 4.0 * 1.1 - 4.8 * 3.8 - (6.5 * 5.2 - 4.0 * 1.1);
constexpr double kHall = 3.75;

bool InHall(const Vec2& q) { return q.x() > 9.4 && q.x() < 13.4 && q.y() > 11.1 && q.y() < 15.1; }

TEST(HighHallWorld, RegistryAndGeometry) {
  const SyntheticWorld& w = World();
  EXPECT_EQ(w.truth.name, "high_hall");
  const std::vector<std::string> names = BuiltInWorldNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "high_hall"), names.end());
  ASSERT_EQ(w.truth.ceiling_zones.size(), 1u);
  EXPECT_EQ(w.truth.ceiling_zones[0].ceiling_z, 1.5 * w.truth.ceiling_z);
  EXPECT_EQ(w.truth.CeilingAt(Vec2(11.4, 13.1)), kHall);
  EXPECT_EQ(w.truth.CeilingAt(Vec2(8.0, 13.1)), 2.5);
  EXPECT_TRUE(w.truth.IsFree(Vec3(11.4, 13.1, 3.5)));
  EXPECT_FALSE(w.truth.IsFree(Vec3(8.0, 13.1, 3.0)));  // the corridor's slab
  EXPECT_FALSE(w.truth.IsFree(Vec3(11.4, 13.1, 3.8)));
  EXPECT_NEAR(w.truth.FreeVolume(), kFreeArea * 2.5 + 16.0 * 1.25, 1e-9);
  EXPECT_NEAR(w.truth.bounds.max().z(), kHall, 0.0);
  // Same drive as two_loops.
  const SyntheticWorld two = MakeBuiltInWorld("two_loops", 1);
  ASSERT_EQ(w.true_trajectory.size(), two.true_trajectory.size());
  for (size_t i = 0; i < w.true_trajectory.size(); ++i) {
    EXPECT_EQ(w.true_trajectory[i].position, two.true_trajectory[i].position);
  }
}

//   corridor       |  hall (ceiling 3.75)
//   ceiling 2.5 ___|
//                  | step
//   (8.0, 13.1)  x=9.4     (11.4, 13.1)
TEST(HighHallWorld, DistancesAcrossTheStep) {
  const GroundTruth& t = World().truth;
  EXPECT_NEAR(t.DistanceToWalls(Vec3(11.4, 13.1, 3.5)), 0.25, 1e-12);  // to the hall ceiling
  EXPECT_NEAR(t.DistanceToWalls(Vec3(8.0, 13.1, 2.0)), 0.5, 1e-12);    // to the corridor ceiling
  EXPECT_NEAR(t.DistanceToWalls(Vec3(9.6, 13.1, 2.7)), 0.2, 1e-12);    // to the step
  EXPECT_NEAR(t.DistanceToWalls(Vec3(9.6, 13.1, 2.3)), std::hypot(0.2, 0.2), 1e-12);  // its edge
  EXPECT_NEAR(t.DistanceToFreeSpace(Vec3(9.2, 13.1, 3.0)), 0.2, 1e-12);  // in the slab, by the hall
  EXPECT_NEAR(t.DistanceToFreeSpace(Vec3(8.0, 13.1, 3.0)), 0.5, 1e-12);  // in the slab, above
  EXPECT_NEAR(t.SignedDistance(Vec3(11.4, 13.1, 4.0)), -0.25, 1e-12);
}

TEST(HighHallWorld, FreeVolumeMatchesMonteCarlo) {
  const GroundTruth& t = World().truth;
  const Eigen::AlignedBox3d box(Vec3(-0.5, -0.5, -0.2), Vec3(16.5, 15.6, 4.0));
  EXPECT_NEAR(test::MonteCarloFreeVolume(t, box, 400000), t.FreeVolume(),
              3.0);  // std. error ~0.6 m^3
}

TEST(HighHallWorld, TruthRoundTripsWithItsZone) {
  GroundTruth back;
  test::ExpectGroundTruthJsonRoundTrip(World().truth, "high_hall.json", &back);
  ASSERT_EQ(back.ceiling_zones.size(), 1u);
  EXPECT_EQ(back.ceiling_zones[0].area, World().truth.ceiling_zones[0].area);
  EXPECT_EQ(back.ceiling_zones[0].ceiling_z, kHall);
  GroundTruth bad = World().truth;
  bad.ceiling_zones[0].ceiling_z = 2.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate("t"), InputError,
                                "must be finite and above ceiling_z");
  bad = World().truth;
  bad.ceiling_zones[0].area[2] = Vec2(20.0, 20.0);
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate("t"), InputError, "leaves the floor plan");
  bad = World().truth;
  bad.ceiling_zones[0].area = {Vec2(10, 12), Vec2(13, 12), Vec2(11, 12.5), Vec2(13, 14),
                               Vec2(10, 14)};
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate("t"), InputError, "not convex");
}

// The hall's upper part carries points (walls, steps, ceiling), all on surfaces; and every
// observation is a clear line of sight: no ray runs through the slab over the corridors.
TEST(HighHallWorld, PointsUpInTheHallAndClearLinesOfSight) {
  const SyntheticWorld& w = World();
  test::ExpectSurfacePointsNearTheSurfaces(w);
  int high = 0, on_ceiling = 0;
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (w.point_kind[i] != PointKind::kSurface) continue;
    const Vec3& p = w.true_points[i];
    if (p.z() > 2.5 + 1e-9) {
      ++high;
      EXPECT_TRUE(InHall(p.head<2>()) || std::abs(p.x() - 9.4) < 1e-9 ||
                  std::abs(p.x() - 13.4) < 1e-9 || std::abs(p.y() - 15.1) < 1e-9 ||
                  std::abs(p.y() - 11.1) < 1e-9)
          << p.transpose();
    }
    on_ceiling += std::abs(p.z() - kHall) < 1e-9;
  }
  EXPECT_GT(high, 100);
  EXPECT_GT(on_ceiling, 5);
  int rays = 0;
  for (const Observation& o : w.map.observations) {
    if (w.point_kind[o.point] != PointKind::kSurface) continue;
    const Vec3 c = w.true_trajectory[o.pose].position, p = w.true_points[o.point];
    for (double s = 0.02; s < 0.98; s += 0.04) {
      ASSERT_TRUE(w.truth.IsFree(c + s * (p - c))) << "pose " << o.pose << " point " << o.point;
    }
    ++rays;
  }
  EXPECT_GT(rays, 10000);
}

}  // namespace
}  // namespace navspace
