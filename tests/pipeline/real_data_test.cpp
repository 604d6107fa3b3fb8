// The whole pipeline on real third-party SLAM maps in ../shared/data: the certificate holds
// (checked here again by brute force against every kept point) and consecutive regions overlap.
#include <gtest/gtest.h>

#include "navspace/pipeline/build.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "obstacle_check.h"
#include "test_util.h"

namespace navspace {
namespace {

void ExpectSafeChain(const FreeSpaceMap& map, const BuildReport& rep) {
  ASSERT_GE(map.regions.size(), 5u);
  EXPECT_EQ(rep.certificate_violations, 0);
  EXPECT_EQ(rep.certified_regions, rep.regions);
  EXPECT_EQ(rep.consecutive_overlaps, rep.consecutive_pairs);
  for (const Region& r : map.regions) {
    EXPECT_TRUE(r.polytope.Contains(r.seed, 0.0)) << "region " << r.id;
    int inside = 0;
    for (const Vec3& p : map.obstacles) inside += r.polytope.SignedViolation(p) < -1e-9;
    for (const Segment& g : map.frontier_walls)
      inside += test::SegmentClearance(r.polytope, g) < -1e-9;
    EXPECT_EQ(inside, 0) << "region " << r.id;
  }
  // Consecutive regions share a point: the next seed lies in the region before it, wherever the
  // segment between them was free.
  int kept = 0;
  for (size_t i = 0; i + 1 < map.regions.size(); ++i) {
    if (map.regions[i].contains_next_seed) {
      ++kept;
      EXPECT_TRUE(map.regions[i].polytope.Contains(map.regions[i + 1].seed, 1e-9)) << i;
    }
  }
  EXPECT_GT(kept, 0);
}

TEST(RealDataBuild, OrbSlam2MonocularMap) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const std::string base = dir + "/orbslam2_mono_keyframes_mappoints/";
  const MapPoints pts = ReadMapPoints(base + "MapPointsInKeyFrames.txt");
  const Trajectory traj = ReadTrajectory(base + "KeyFrameTrajectory.txt");
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(pts, traj, {}, &rep);  // unknown = occupied
  ExpectSafeChain(map, rep);
  EXPECT_EQ(rep.filters.input_points, 8386);
  // The keyframes' own observations carve the seen space; the report says how much.
  EXPECT_EQ(rep.observed_free.inferred_observations, 0);
  EXPECT_GT(rep.observed_free.rays, 10000);
  EXPECT_GT(rep.observed_free.free_area, 0.0);
  EXPECT_GT(rep.observed_free.unknown_area, 0.0);
  EXPECT_FALSE(map.frontier_walls.empty());
}

TEST(RealDataBuild, BalLadybugStreet) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const std::string file = dir + "/bal/problem-49-7776-pre.txt";
  const MapPoints pts = ReadMapPoints(file);
  const Trajectory traj = ReadTrajectory(file, TrajectoryFormat::kBal);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(pts, traj, {}, &rep);  // unknown = occupied
  ExpectSafeChain(map, rep);
  EXPECT_EQ(rep.filters.input_points, 7776);
  EXPECT_GT(rep.observed_free.rays, 10000);
  EXPECT_GT(rep.observed_free.free_area, 0.0);
  // The paper's behaviour, for comparison, is certified too.
  BuildOptions free_policy;
  free_policy.unknown = UnknownPolicy::kFree;
  BuildReport rep_free;
  ExpectSafeChain(BuildFreeSpace(pts, traj, free_policy, &rep_free), rep_free);
}

// With a margin, every kept point stays that far outside every region.
TEST(RealDataBuild, OrbSlam2WithMargin) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const std::string base = dir + "/orbslam2_mono_keyframes_mappoints/";
  const MapPoints pts = ReadMapPoints(base + "MapPointsInKeyFrames.txt");
  const Trajectory traj = ReadTrajectory(base + "KeyFrameTrajectory.txt");
  BuildOptions o;
  o.inflation.margin = 0.02;
  o.filters.swept_radius = 0.03;
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(pts.points, traj, o, &rep);
  EXPECT_EQ(rep.certificate_violations, 0);
  for (const Region& r : map.regions) {
    for (const Vec3& p : map.obstacles) {
      ASSERT_GE(r.polytope.SignedViolation(p), o.inflation.margin - 1e-9) << "region " << r.id;
    }
  }
}

}  // namespace
}  // namespace navspace
