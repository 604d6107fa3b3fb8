#include "navspace/world/ground_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"
#include "world/world_test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

// The square loop's floor plan, from the documented dimensions (synthetic_world.h):
//
//   10.4 +------------------+
//        |  +------------+  |     block [1.6, 8.5] x [1.6, 8.7], ceiling 2.5
//        |  |   solid    |  |
//    1.6 |  +------------+  |
//      0 +------------------+
//        0  1.6        8.5  10.0
const GroundTruth& Truth() {
  static const GroundTruth truth = MakeSquareLoopWorld().truth;
  return truth;
}

constexpr double kExact = 1e-12;

TEST(GroundTruth, SquareLoopDimensions) {
  const GroundTruth& t = Truth();
  EXPECT_EQ(t.name, "square_loop");
  ASSERT_EQ(t.walls.size(), 8u);
  EXPECT_DOUBLE_EQ(t.floor_z, 0.0);
  EXPECT_DOUBLE_EQ(t.ceiling_z, 2.5);
  EXPECT_NEAR(t.FreeVolume(), (10.0 * 10.4 - 6.9 * 7.1) * 2.5, 1e-9);
  EXPECT_TRUE(t.bounds.min().isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(t.bounds.max().isApprox(Vec3(10.0, 10.4, 2.5)));
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(t.walls[i].area, i + 1);
    EXPECT_EQ(t.walls[i].outer, i < 4);
    // Free space just left of every wall, solid just right of it.
    const WallSegment& w = t.walls[i];
    const Vec2 mid = 0.5 * (w.a + w.b);
    EXPECT_TRUE(t.IsFree2D(mid + 0.01 * w.InwardNormal())) << "wall " << i;
    EXPECT_FALSE(t.IsFree2D(mid - 0.01 * w.InwardNormal())) << "wall " << i;
    // The band reaches exactly the corridor centreline: the band's inner edge is as far from
    // this wall as from the opposite one.
    const Vec2 centre = mid + w.band_depth * w.InwardNormal();
    EXPECT_NEAR(t.DistanceToEdges2D(centre), w.band_depth, 1e-9) << "wall " << i;
  }
  t.Validate("test");
}

TEST(GroundTruth, FreeSpaceAndDistances) {
  const GroundTruth& t = Truth();
  EXPECT_TRUE(t.IsFree(Vec3(5, 0.8, 1.0)));
  EXPECT_FALSE(t.IsFree(Vec3(5, 5, 1.0)));      // inside the block
  EXPECT_FALSE(t.IsFree(Vec3(5, -0.1, 1.0)));   // beyond the south wall
  EXPECT_FALSE(t.IsFree(Vec3(5, 0.8, 2.6)));    // above the ceiling
  EXPECT_FALSE(t.IsFree(Vec3(5, 0.8, -0.01)));  // below the floor
  // Inside: the nearest of south wall (0.8), block wall (0.8), floor (1.0), ceiling (1.5).
  EXPECT_NEAR(t.DistanceToWalls(Vec3(5, 0.8, 1.0)), 0.8, kExact);
  EXPECT_NEAR(t.DistanceToWalls(Vec3(9.5, 5.0, 2.3)), 0.2, kExact);  // ceiling
  EXPECT_NEAR(t.SignedDistance(Vec3(9.5, 5.0, 2.3)), 0.2, kExact);
  // Outside.
  EXPECT_NEAR(t.DistanceToWalls(Vec3(5, -0.3, 1.0)), 0.3, kExact);
  EXPECT_NEAR(t.SignedDistance(Vec3(5, -0.3, 1.0)), -0.3, kExact);
  EXPECT_NEAR(t.DistanceToWalls(Vec3(5, 5, 1.0)), 3.4, kExact);  // block centre-ish
  EXPECT_NEAR(t.DistanceToFreeSpace(Vec3(5, 0.8, -0.5)), 0.5, kExact);
  EXPECT_NEAR(t.DistanceToFreeSpace(Vec3(-1, -1, 3.0)), 1.5, kExact);  // sqrt(1 + 1 + 0.25)
  EXPECT_EQ(t.DistanceToFreeSpace(Vec3(1, 1, 1)), 0.0);
}

// DistanceToFreeSpace against brute force: the minimum distance to a dense sample of free points.
TEST(GroundTruth, DistanceToFreeSpaceMatchesSampling) {
  const GroundTruth& t = Truth();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-1, 11), uy(-1, 11.4), uz(-1, 3.5);
  // Free grid at 0.05 m.
  Points free;
  for (double x = 0.0; x <= 10.0 + 1e-9; x += 0.05)
    for (double y = 0.0; y <= 10.4 + 1e-9; y += 0.05)
      for (double z = 0.0; z <= 2.5 + 1e-9; z += 0.25)
        if (t.IsFree(Vec3(x, y, z)) || t.DistanceToWalls(Vec3(x, y, z)) < 1e-9)
          free.emplace_back(x, y, z);
  for (int trial = 0; trial < 40; ++trial) {
    const Vec3 p = test::Draw3(ux, uy, uz, rng);
    double best = 1e9;
    for (const Vec3& q : free) best = std::min(best, (p - q).norm());
    // The grid's z step is 0.25 so brute force overestimates by at most ~0.13 (half diagonal).
    const double d = t.DistanceToFreeSpace(p);
    EXPECT_LE(d, best + 1e-9) << p.transpose();
    EXPECT_GE(d, best - 0.135) << p.transpose();
  }
}

TEST(GroundTruthJson, RoundTripIsExact) {
  const GroundTruth& t = Truth();
  GroundTruth back;
  ASSERT_NO_FATAL_FAILURE(test::ExpectGroundTruthJsonRoundTrip(t, "truth.json", &back));
  // Awkward values survive too.
  GroundTruth odd = t;
  odd.walls[0].band_depth = 0.1 + 0.2;  // not representable in short decimal
  EXPECT_EQ(GroundTruthFromJson(GroundTruthToJson(odd), "x").walls[0].band_depth, 0.1 + 0.2);
}

// The frame of a map in another frame (demo-data --map-frame y-down) survives the file; a motion
// that is not rigid is refused.
TEST(GroundTruthJson, MapFrameRoundTripsAndMustBeRigid) {
  const SyntheticWorld w = MakeSquareLoopWorld();
  const SyntheticWorld turned = InMapFrame(w, YDownMapFrame(w));
  EXPECT_EQ(turned.truth.map_from_world.linear() * Vec3::UnitZ(), Vec3(0, -1, 0));
  EXPECT_LT(turned.trajectory.front().position.norm(), 1e-12);  // origin at the first camera
  // Map points and truth still agree, through the recorded motion.
  const Eigen::Isometry3d world_from_map = turned.truth.map_from_world.inverse();
  EXPECT_LT((world_from_map * turned.true_points[10] - w.true_points[10]).norm(), 1e-12);
  // Cameras keep their y axis down: in the y-down map frame, that is +y.
  EXPECT_GT((turned.trajectory[5].orientation * Vec3::UnitY()).y(), 0.99);
  GroundTruth back;
  ASSERT_NO_FATAL_FAILURE(test::ExpectGroundTruthJsonRoundTrip(turned.truth, "truth.json", &back));
  EXPECT_EQ(GroundTruthToJson(w.truth).find("map_from_world"), std::string::npos);
  GroundTruth sheared = turned.truth;
  sheared.map_from_world.matrix()(0, 1) = 0.5;
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson(GroundTruthToJson(sheared), "t.json"),
                                InputError, "t.json: map_from_world must be a rotation");
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(InMapFrame(w, bad), OptionError);
}

// Replaces the first occurrence of `from` in the truth's JSON.
std::string Edited(const std::string& from, const std::string& to) {
  std::string text = GroundTruthToJson(Truth());
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(GroundTruthJson, BadInputNamesSourceAndRule) {
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson("{\n \"format\": \n", "truth.json"), InputError,
                                "^truth\\.json:[0-9]+: invalid JSON");
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson("{\"floor_z\": 1e999}", "big.json"), InputError,
                                "^big\\.json: invalid JSON: .*number overflow");
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson("[1, 2]", "t.json"), InputError,
                                "^t\\.json: top level must be a JSON object");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("navspace.truth/1", "navspace.regions/1"), "t.json"), InputError,
      "field 'format'.*expected \"navspace.truth/1\"");
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson(Edited("\"ceiling_z\"", "\"roof\""), "t.json"),
                                InputError, "missing field 'ceiling_z'");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("\"ceiling_z\": 2.5", "\"ceiling_z\": -1"), "t.json"), InputError,
      "ceiling_z > floor_z");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("\"ceiling_z\": 2.5", "\"ceiling_z\": \"x\""), "t.json"),
      InputError, "field 'ceiling_z' must be a number");
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson(Edited("\"area\": 1", "\"area\": 0"), "t.json"),
                                InputError, "walls\\[0\\]\\.area = 0: must be >= 1");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("\"area\": 1", "\"area\": 1.5"), "t.json"), InputError,
      "walls\\[0\\]\\.area' must be an integer");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("\"outer\": true", "\"outer\": 1"), "t.json"), InputError,
      "walls\\[0\\]\\.outer' must be true or false");

  // A wall with the free space on its right.
  GroundTruth flipped = Truth();
  std::swap(flipped.walls[2].a, flipped.walls[2].b);
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson(GroundTruthToJson(flipped), "t.json"),
                                InputError, "walls\\[2\\]: no free space to the left");
  GroundTruth degenerate = Truth();
  degenerate.obstacles[0].resize(2);
  NAVSPACE_EXPECT_THROW_MESSAGE(GroundTruthFromJson(GroundTruthToJson(degenerate), "t.json"),
                                InputError, "obstacles\\[0\\] has 2 vertices: need at least 3");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      GroundTruthFromJson(Edited("\"b\": [\n    10.0,", "\"b\": [\n    null,"), "t.json"),
      InputError, "walls\\[0\\]\\.b\\[0\\]' must be a number");
}

}  // namespace
}  // namespace navspace
