// The whole pipeline on real third-party SLAM maps in ../shared/data: the certificate holds
// (checked here again by brute force against every kept point) and consecutive regions overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "navspace/pipeline/build.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "obstacle_check.h"
#include "test_util.h"

namespace navspace {
namespace {

// The shared ORB-SLAM2 map: its points with their observations, and its keyframes.
struct OrbSlam2Map {
  MapPoints points;
  Trajectory trajectory;
};
OrbSlam2Map LoadOrbSlam2(const std::string& shared) {
  const std::string base = shared + "/orbslam2_mono_keyframes_mappoints/";
  return {ReadMapPoints(base + "MapPointsInKeyFrames.txt"),
          ReadTrajectory(base + "KeyFrameTrajectory.txt")};
}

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
  const auto [pts, traj] = LoadOrbSlam2(dir);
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

// A live map's first keyframes: the auto lengths taken from them (what the incremental builder
// fixes) are near the whole map's. No floor or ceiling plane is found in the first 20 keyframes;
// their height caps once made the box three times the whole map's (2.17 against 0.72).
TEST(RealDataBuild, OrbSlam2LengthsFromTheFirstKeyframes) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const auto [all, traj] = LoadOrbSlam2(dir);
  BuildReport whole;
  BuildFreeSpace(all, traj, {}, &whole);
  constexpr int kFirst = 20;
  std::vector<int> first(all.points.size(), kFirst);
  for (const Observation& o : all.observations) first[o.point] = std::min(first[o.point], o.pose);
  MapPoints early;
  std::vector<int> index(all.points.size(), -1);
  for (size_t i = 0; i < all.points.size(); ++i) {
    if (first[i] >= kFirst) continue;
    index[i] = static_cast<int>(early.points.size());
    early.points.push_back(all.points[i]);
  }
  for (const Observation& o : all.observations) {
    if (o.pose < kFirst && index[o.point] >= 0)
      early.observations.push_back({o.pose, index[o.point]});
  }
  const Trajectory start(traj.begin(), traj.begin() + kFirst);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(early, start, {}, &rep);
  EXPECT_FALSE(map.regions.empty());
  const double box = *rep.options.box_half_extent, whole_box = *whole.options.box_half_extent;
  EXPECT_GT(box, 0.75 * whole_box) << box << " against " << whole_box;
  EXPECT_LT(box, 1.25 * whole_box) << box << " against " << whole_box;
  EXPECT_GT(*rep.options.seed_spacing, 0.75 * *whole.options.seed_spacing);
  EXPECT_LT(*rep.options.seed_spacing, 1.25 * *whole.options.seed_spacing);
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
  const auto [pts, traj] = LoadOrbSlam2(dir);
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
