// The unknown-space policy: under `occupied`, regions stay inside space the map has seen free.
#include <gtest/gtest.h>

#include "navspace/pipeline/build.h"
#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"

#include <random>
#include "obstacle_check.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

//   y = +1   . . . . . . . . . . . . . . . . . . .   wall, seen
//            o---------------------------------->    path, camera height 1 (z up, floor 0,
//   y = -1   . . . . . . . .           . . . . . .   ceiling 2); the lower wall has a gap at
//                             (gap)                  x in [4, 6] where the map has no points
// Every point is seen from the pose nearest to it.
MapPoints Corridor(Trajectory* trajectory) {
  MapPoints map;
  trajectory->clear();
  for (int i = 0; i <= 50; ++i) {
    Pose p;
    p.position = Vec3(0.2 * i, 0.0, 1.0);
    trajectory->push_back(p);
  }
  auto add = [&](const Vec3& x) {
    map.points.push_back(x);
    const int pose = std::clamp(static_cast<int>(std::lround(x.x() / 0.2)), 0, 50);
    map.observations.push_back({pose, static_cast<int>(map.points.size()) - 1});
  };
  for (int k = 0; k <= 100; ++k) {
    const double x = 0.1 * k;
    for (double z = 0.1; z < 2.0; z += 0.2) {
      add(Vec3(x, 1.0, z));
      if (x < 4.0 || x > 6.0) add(Vec3(x, -1.0, z));
    }
    for (double y = -0.9; y < 1.0; y += 0.3) {
      add(Vec3(x, y, 0.0));  // floor
      add(Vec3(x, y, 2.0));  // ceiling
    }
  }
  return map;
}

BuildOptions Options(UnknownPolicy policy) {
  BuildOptions o;
  o.unknown = policy;
  o.seed_spacing = 0.5;
  o.box_half_extent = 2.5;
  o.filters.statistical_outlier_removal = false;
  o.filters.swept_radius = 0.2;
  o.filters.trajectory_distance = 5.0;
  o.observed_free.cell_size = 0.2;
  o.vertical.up = Vec3::UnitZ();  // a straight path without orientations cannot tell
  return o;
}

// Furthest any region reaches below the wall line y = -1 over the gap.
double ReachThroughGap(const FreeSpaceMap& map) {
  double reach = 0.0;
  for (const Region& r : map.regions) {
    for (const Vec3& v : r.vertices) {
      if (v.x() > 4.2 && v.x() < 5.8) reach = std::max(reach, -1.0 - v.y());
    }
  }
  return reach;
}

TEST(UnknownPolicy, NoRegionThroughAWallGapUnlessUnknownIsFree) {
  Trajectory t;
  const MapPoints map = Corridor(&t);
  BuildReport occ_report, free_report;
  const FreeSpaceMap occupied =
      BuildFreeSpace(map, t, Options(UnknownPolicy::kOccupied), &occ_report);
  const FreeSpaceMap free = BuildFreeSpace(map, t, Options(UnknownPolicy::kFree), &free_report);
  ASSERT_FALSE(occupied.regions.empty());
  // Under `free` regions bulge through the gap; under `occupied` they stop at the frontier
  // (frontier walls stand on the edges between seen and unseen columns).
  EXPECT_GT(ReachThroughGap(free), 0.2);
  EXPECT_LT(ReachThroughGap(occupied), 0.1);
  EXPECT_GT(occ_report.frontier_walls, 0);
  EXPECT_GT(occ_report.observed_free.rays, 0);
  EXPECT_EQ(occ_report.observed_free.inferred_observations, 0);
  EXPECT_EQ(occ_report.certificate_violations, 0);
}

// The certificate covers frontier walls as well as kept points; regions stay between floor
// and ceiling.
TEST(UnknownPolicy, CertifiedAgainstFrontierAndBoundedByFloorAndCeiling) {
  Trajectory t;
  const MapPoints map = Corridor(&t);
  BuildReport rep;
  const FreeSpaceMap m = BuildFreeSpace(map, t, Options(UnknownPolicy::kOccupied), &rep);
  ASSERT_FALSE(m.frontier_walls.empty());
  for (const Region& r : m.regions) {
    EXPECT_GT(r.certificate.segments_checked, 0) << "region " << r.id;
    for (const Segment& g : m.frontier_walls) {
      ASSERT_GE(test::SegmentClearance(r.polytope, g), -1e-9) << "region " << r.id;
    }
    for (const Vec3& p : m.obstacles) ASSERT_GE(r.polytope.SignedViolation(p), -1e-9);
    for (const Vec3& v : r.vertices) {
      EXPECT_GE(v.z(), rep.vertical.floor_height - 1e-6);
      EXPECT_LE(v.z(), rep.vertical.ceiling_height + 1e-6);
    }
  }
  EXPECT_NEAR(rep.vertical.floor_height, 0.0, 0.05);
  EXPECT_NEAR(rep.vertical.ceiling_height, 2.0, 0.05);
}

// Property on the built-in world: no point of any region lies in an unknown column that is not
// on the frontier, i.e. regions reach at most one cell into unknown space (the frontier
// obstacles stand on the edges between seen and unseen columns).
TEST(UnknownPolicy, RegionsReachNoDeeperThanTheFrontierCell) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  BuildOptions o;  // the defaults: unknown = occupied
  o.observed_free.cell_size = 0.15;
  BuildReport rep;
  const FreeSpaceMap m = BuildFreeSpace(w.map, w.trajectory, o, &rep);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  // The same observed-free map the builder used.
  std::vector<int> kept;
  {
    FilterOptions f = o.filters;
    f.swept_radius = rep.filters.swept_radius;
    kept = FilterPoints(w.map.points, w.trajectory, scale, f, nullptr);
  }
  ObservedFreeOptions of = o.observed_free;
  of.swept_radius = rep.filters.swept_radius;
  const ObservedFreeMap seen =
      BuildObservedFree(w.map, kept, w.trajectory, rep.vertical, scale, of);
  ASSERT_EQ(seen.free_columns(), rep.observed_free.free_columns);
  std::mt19937_64 rng(4);
  int inside = 0, deep = 0;
  for (const Region& r : m.regions) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : r.vertices) box.extend(v);
    std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()),
        uy(box.min().y(), box.max().y()), uz(box.min().z(), box.max().z());
    for (int k = 0; k < 400; ++k) {
      const Vec3 p = test::Draw3(ux, uy, uz, rng);
      if (!r.polytope.Contains(p, 0.0)) continue;
      ++inside;
      const auto [i, j] = seen.ColumnOf(p);
      if (seen.state(i, j) == ObservedFreeMap::Column::kFree) continue;
      bool borders_free = false;
      for (long di = -1; di <= 1; ++di) {
        for (long dj = -1; dj <= 1; ++dj) {
          borders_free |= seen.state(i + di, j + dj) == ObservedFreeMap::Column::kFree;
        }
      }
      deep += !borders_free;
    }
  }
  EXPECT_GT(inside, 10000);
  EXPECT_EQ(deep, 0) << "of " << inside << " sampled region points";
}

// Orientations that are not rotations are rejected, naming the pose.
TEST(UnknownPolicy, NonRotationOrientationIsAnError) {
  SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  w.trajectory[7].orientation.coeffs() *= 1.5;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(w.map, w.trajectory), InputError,
                                "pose 7 has an orientation that is not a rotation");
}

TEST(UnknownPolicy, ParsedByName) {
  EXPECT_EQ(ParseUnknownPolicy("occupied"), UnknownPolicy::kOccupied);
  EXPECT_EQ(ParseUnknownPolicy("free"), UnknownPolicy::kFree);
  EXPECT_STREQ(ToString(UnknownPolicy::kOccupied), "occupied");
  NAVSPACE_EXPECT_THROW_MESSAGE(ParseUnknownPolicy("maybe"), OptionError, "unknown = maybe");
}

}  // namespace
}  // namespace navspace
