#include "navspace/fcl/octomap_baseline.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>

#include "navspace/core/error.h"
#include "test_util.h"

namespace navspace::fcl {
namespace {

// A closed room [0, 4] x [0, 4] x [0, 2] sampled on its six sides every 0.1, seen from one pose
// in its middle, and a second room beside it [6, 8] x [0, 4] x [0, 2] that nobody saw.
struct Rooms {
  Points points;
  Trajectory poses;
  std::vector<Observation> seen;  // every point of the first room from pose 0
  Eigen::AlignedBox3d bounds{Vec3(-1.0, -1.0, -0.5), Vec3(9.0, 5.0, 2.5)};
};

void AddBox(const Vec3& lo, const Vec3& hi, double step, Points* out) {
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += step) {
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += step) {
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += step) {
        const bool side = std::abs(x - lo.x()) < 1e-9 || std::abs(x - hi.x()) < 1e-9 ||
                          std::abs(y - lo.y()) < 1e-9 || std::abs(y - hi.y()) < 1e-9 ||
                          std::abs(z - lo.z()) < 1e-9 || std::abs(z - hi.z()) < 1e-9;
        if (side) out->push_back(Vec3(x, y, z));
      }
    }
  }
}

Rooms MakeRooms() {
  Rooms r;
  AddBox(Vec3(0, 0, 0), Vec3(4, 4, 2), 0.1, &r.points);
  const int first = static_cast<int>(r.points.size());
  AddBox(Vec3(6, 0, 0), Vec3(8, 4, 2), 0.1, &r.points);
  Pose p;
  p.position = Vec3(2.0, 2.0, 1.0);
  r.poses.push_back(p);
  for (int i = 0; i < first; ++i) r.seen.push_back({0, i});
  return r;
}

TEST(OctoMapBaseline, UnknownFreeHasOnlyThePointsOccupied) {
  const Rooms r = MakeRooms();
  OctoMapBaselineOptions o;
  o.resolution = 0.1;
  const OctoMapBaseline map(r.points, r.poses, r.seen, o);
  EXPECT_TRUE(map.SphereFree(Vec3(2.0, 2.0, 1.0), 0.3));
  EXPECT_FALSE(map.SphereFree(Vec3(2.0, 0.05, 1.0), 0.2));  // on the wall
  // The unseen room's inside and the space around both rooms are free too.
  EXPECT_TRUE(map.SphereFree(Vec3(7.0, 2.0, 1.0), 0.3));
  EXPECT_TRUE(map.SphereFree(Vec3(5.0, 2.0, 1.0), 0.3));
  EXPECT_GT(map.stats().occupied_cells, r.points.size() / 2);
}

TEST(OctoMapBaseline, UnknownOccupiedKeepsOnlyWhatRaysCarved) {
  const Rooms r = MakeRooms();
  OctoMapBaselineOptions o;
  o.resolution = 0.1;
  o.unknown = OctoMapBaselineOptions::Unknown::kOccupied;
  o.bounds = r.bounds;
  const OctoMapBaseline map(r.points, r.poses, r.seen, o);
  EXPECT_EQ(map.stats().rays, r.seen.size());
  EXPECT_TRUE(map.SphereFree(Vec3(2.0, 2.0, 1.0), 0.3));    // seen, in the first room
  EXPECT_TRUE(map.SphereFree(Vec3(1.0, 3.0, 0.5), 0.25));   // seen, near a corner
  EXPECT_FALSE(map.SphereFree(Vec3(2.0, 0.05, 1.0), 0.2));  // the wall
  EXPECT_FALSE(map.SphereFree(Vec3(7.0, 2.0, 1.0), 0.3));   // the unseen room
  EXPECT_FALSE(map.SphereFree(Vec3(5.0, 2.0, 1.0), 0.3));   // between them, behind the wall
  EXPECT_GT(map.stats().free_cells, 0u);
  // Without observations every point within range is taken as seen: the first room from its
  // middle (the second is beyond 3 units).
  o.max_range = 3.0;
  const OctoMapBaseline ranged(r.points, r.poses, {}, o);
  EXPECT_TRUE(ranged.SphereFree(Vec3(2.0, 2.0, 1.0), 0.3));
  EXPECT_FALSE(ranged.SphereFree(Vec3(7.0, 2.0, 1.0), 0.3));
  // The tree it checks against reads back with OctoMap.
  const std::string path = test::ScratchDir("octomap_baseline") + "/map.bt";
  map.WriteBinary(path);
  octomap::OcTree back(path);
  EXPECT_EQ(back.getResolution(), 0.1);
  EXPECT_GT(back.getNumLeafNodes(), 0u);
}

TEST(OctoMapBaseline, BadInputIsAClearError) {
  const Rooms r = MakeRooms();
  OctoMapBaselineOptions o;
  o.resolution = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline(r.points, r.poses, r.seen, o), OptionError,
                                "resolution");
  o.resolution = 0.1;
  o.unknown = OctoMapBaselineOptions::Unknown::kOccupied;
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline(r.points, r.poses, r.seen, o), OptionError,
                                "bounds");
  o.bounds = r.bounds;
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline(r.points, r.poses, {}, o), OptionError,
                                "max_range");
  o.resolution = 1e-4;
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline(r.points, r.poses, r.seen, o), OptionError,
                                "at most 5e7 cells");
  o.resolution = 0.1;
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline(r.points, r.poses, {{3, 0}}, o), InputError,
                                "missing pose");
  NAVSPACE_EXPECT_THROW_MESSAGE(OctoMapBaseline({}, r.poses, r.seen, o), InputError, "empty");
}

}  // namespace
}  // namespace navspace::fcl
