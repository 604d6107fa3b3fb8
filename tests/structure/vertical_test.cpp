#include "navspace/structure/vertical.h"

#include <gtest/gtest.h>

#include "navspace/pipeline/build.h"
#include "navspace/core/error.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

#include <algorithm>
#include <limits>
#include <random>
#include "random_draws.h"

namespace navspace {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// The built-in world (z up, floor 0, ceiling 2.5) turned by R, points and poses alike.
struct Scene {
  Points points;
  Trajectory trajectory;
};
Scene Rotated(const SyntheticWorld& w, const Mat3& R, bool keep_ceiling = true) {
  Scene s;
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    const bool on_ceiling = std::abs(w.true_points[i].z() - w.truth.ceiling_z) < 1e-9;
    if (!keep_ceiling && on_ceiling) continue;
    s.points.push_back(R * w.map.points[i]);
  }
  for (Pose p : w.trajectory) {
    p.position = R * p.position;
    p.orientation = Eigen::Quaterniond(R) * p.orientation;
    s.trajectory.push_back(p);
  }
  return s;
}

double AngleDeg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDegree;
}

// A square loop whose ceiling the cameras see well (the default world's is barely seen).
SyntheticWorld WorldWithCeiling(std::uint64_t seed) {
  SquareLoopOptions o;
  o.seed = seed;
  o.ceiling_density = 12.0;
  return MakeSquareLoopWorld(o);
}

// The hall of the high_hall world gets a ceiling of its own, between the corridors' and its
// true one; no tile outside the hall gets one, and the worlds of one height get none at all.
TEST(Vertical, LocalCeilingOverTheHallOnly) {
  const SyntheticWorld w = MakeBuiltInWorld("high_hall", 1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  const VerticalEstimate v = EstimateVertical(w.map.points, w.trajectory, scale);
  EXPECT_NEAR(v.ceiling_height, 2.5, 0.1);
  ASSERT_FALSE(v.tiles.empty());
  const Vec3 e1 = Vec3::UnitX() - v.up.x() * v.up;  // the tiles' first axis, x across up
  for (const VerticalEstimate::Tile& t : v.tiles) {
    // The tile's own rectangle lies over the hall [9.4, 13.4] x [11.1, 15.1], to the noise of
    // the points that span it (up to 0.3 at the hall's range): the rest of the tile, and the
    // corridors beside the hall, keep the global ceiling.
    auto at = [&](const Eigen::Vector2d& q) {
      return Vec3(v.tile_origin + q.x() * e1.normalized() + q.y() * v.up.cross(e1.normalized()));
    };
    for (const Eigen::Vector2d& q : {t.min, t.max}) {
      const Vec3 x = at(q);
      EXPECT_GT(x.x(), 9.4 - 0.3) << t.i << " " << t.j;
      EXPECT_LT(x.x(), 13.4 + 0.3) << t.i << " " << t.j;
      EXPECT_GT(x.y(), 11.1 - 0.3) << t.i << " " << t.j;
      EXPECT_LT(x.y(), 15.1 + 0.3) << t.i << " " << t.j;
    }
    EXPECT_EQ(v.CeilingAt(at(0.5 * (t.min + t.max))), t.ceiling_height);
    EXPECT_GT(t.ceiling_height, v.ceiling_height + 0.5);
    EXPECT_LT(t.ceiling_height, 3.75);  // errs low: walls end below the ceiling
    EXPECT_EQ(t.floor_height, v.floor_height);
  }
  EXPECT_EQ(v.CeilingAt(Vec3(13.9, 13.1, 1.0)), v.ceiling_height);  // the corridor beside it
  EXPECT_EQ(v.CeilingAt(Vec3(5.0, 0.75, 1.0)), v.ceiling_height);
  EXPECT_EQ(v.HighestCeiling(),
            std::max_element(v.tiles.begin(), v.tiles.end(), [](const auto& a, const auto& b) {
              return a.ceiling_height < b.ceiling_height;
            })->ceiling_height);
  for (const char* name : {"square_loop", "two_loops"}) {
    const SyntheticWorld flat = MakeBuiltInWorld(name, 1);
    const VerticalEstimate f = EstimateVertical(flat.map.points, flat.trajectory,
                                                EstimateScale(flat.map.points, flat.trajectory));
    EXPECT_TRUE(f.tiles.empty()) << name;
  }
  VerticalOptions off;
  off.local_heights = false;
  EXPECT_TRUE(EstimateVertical(w.map.points, w.trajectory, scale, off).tiles.empty());
  off.min_tile_support = 2;
  NAVSPACE_EXPECT_THROW_MESSAGE(off.Validate(), OptionError, "3 <= min_tile_support <= 1000");
  off = {};
  off.tile_size = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(off.Validate(), OptionError, "tile_size > 0");
}

TEST(Vertical, BuiltInWorldUpFloorCeiling) {
  const SyntheticWorld w = WorldWithCeiling(1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  const VerticalEstimate v = EstimateVertical(w.map.points, w.trajectory, scale);
  EXPECT_LT(AngleDeg(v.up, Vec3::UnitZ()), 3.0) << v.up.transpose() << " from " << v.up_source;
  EXPECT_TRUE(v.floor_from_points);
  EXPECT_TRUE(v.ceiling_from_points);
  EXPECT_NEAR(v.floor_height, w.truth.floor_z, 0.1);
  EXPECT_NEAR(v.ceiling_height, w.truth.ceiling_z, 0.15);
  EXPECT_LT(v.floor_height, v.path_min_height);
  EXPECT_GT(v.ceiling_height, v.path_max_height);
}

// Never assume z is up: turn the world so that +y or -y is up.
TEST(Vertical, FollowsTheWorldWhenYOrMinusYIsUp) {
  const SyntheticWorld w = WorldWithCeiling(2);
  for (const double sign : {1.0, -1.0}) {
    // Rotation about x taking +z to sign * y.
    const Mat3 R = Eigen::AngleAxisd(-sign * 90.0 * kDegree, Vec3::UnitX()).toRotationMatrix();
    ASSERT_LT((R * Vec3::UnitZ() - sign * Vec3::UnitY()).norm(), 1e-12);
    const Scene s = Rotated(w, R);
    const MapScale scale = EstimateScale(s.points, s.trajectory);
    const VerticalEstimate v = EstimateVertical(s.points, s.trajectory, scale);
    EXPECT_LT(AngleDeg(v.up, sign * Vec3::UnitY()), 3.0)
        << "sign " << sign << " up " << v.up.transpose();
    EXPECT_NEAR(v.floor_height, w.truth.floor_z, 0.1) << "sign " << sign;
    EXPECT_NEAR(v.ceiling_height, w.truth.ceiling_z, 0.15) << "sign " << sign;
  }
}

// A given up of unit length to rounding comes back bit for bit (a live map holds its up by
// giving it to the next update: normalised again, a third of such vectors moved in their last
// bits, and every region was computed afresh); a longer one is normalised.
TEST(Vertical, GivenUnitUpComesBackBitForBit) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  int moved_by_normalising = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 up = Vec3(g(rng), g(rng), 3.0 + g(rng)).normalized();
    if (up.normalized() != up) ++moved_by_normalising;
    EXPECT_EQ(EstimateUp(w.map.points, w.trajectory, scale, up).up, up) << k;
  }
  EXPECT_GT(moved_by_normalising, 0);  // the case this guards against occurs
  const Vec3 longer(0.0, 0.0, 2.0);
  EXPECT_EQ(EstimateUp(w.map.points, w.trajectory, scale, longer).up, Vec3::UnitZ());
}

// Without orientations the sign comes from the points (floors are seen more than ceilings).
TEST(Vertical, PositionsOnlyStillFindUp) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 3);
  Scene s = Rotated(w, Eigen::AngleAxisd(90.0 * kDegree, Vec3::UnitX()).toRotationMatrix());
  for (Pose& p : s.trajectory) p.has_orientation = false;
  const VerticalEstimate v =
      EstimateVertical(s.points, s.trajectory, EstimateScale(s.points, s.trajectory));
  EXPECT_EQ(v.up_source, "motion plane");
  EXPECT_LT(AngleDeg(v.up, -Vec3::UnitY()), 3.0) << v.up.transpose();
}

// Outdoors: a road (z = 0) with trees and poles of random heights beside it, and no ceiling.
// The floor comes from the points; above the path a height cap stands in, and says so.
TEST(Vertical, NoCeilingGivesAHeightCap) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 r = test::Draw3(u, rng);
    s.points.emplace_back(60.0 * r.x(), 16.0 * r.y() - 8.0, 0.01 * r.z());
  }
  for (int tree = 0; tree < 60; ++tree) {
    const double side = u(rng);
    const Vec3 base(60.0 * u(rng), (tree % 2 ? 1 : -1) * (4.0 + 4.0 * side), 0.0);
    const double height = 2.0 + 10.0 * u(rng);
    for (int k = 0; k < 40; ++k) {
      s.points.push_back(base + Vec3(0.3, 0.3, height).cwiseProduct(test::Draw3(u, rng)));
    }
  }
  for (int i = 0; i <= 120; ++i) {
    Pose p;
    p.position = Vec3(0.5 * i, 0.0, 1.5);
    s.trajectory.push_back(p);
  }
  VerticalOptions o;
  o.height_cap = 3.0;
  const VerticalEstimate v =
      EstimateVertical(s.points, s.trajectory, EstimateScale(s.points, s.trajectory), o);
  // A straight path gives no plane of motion: the road's plane gives up.
  EXPECT_EQ(v.up_source, "dominant plane");
  EXPECT_LT(AngleDeg(v.up, Vec3::UnitZ()), 3.0) << v.up.transpose();
  EXPECT_TRUE(v.floor_from_points);
  EXPECT_NEAR(v.floor_height, 0.0, 0.05);
  EXPECT_FALSE(v.ceiling_from_points) << "ceiling at " << v.ceiling_height;
  EXPECT_NEAR(v.ceiling_height, v.path_max_height + 3.0, 1e-12);
}

// Indoors without ceiling points the walls still end at the ceiling, and their tops say where
// it is: the estimate falls within the top of the walls' observed extent.
TEST(Vertical, WallTopsStandInForAnUnseenCeiling) {
  const SyntheticWorld w = WorldWithCeiling(4);
  const Scene s = Rotated(w, Mat3::Identity(), /*keep_ceiling=*/false);
  const VerticalEstimate v =
      EstimateVertical(s.points, s.trajectory, EstimateScale(s.points, s.trajectory));
  EXPECT_GT(v.ceiling_height, v.path_max_height);
  EXPECT_LE(v.ceiling_height, w.truth.ceiling_z + 0.15);
}

TEST(Vertical, OptionsOverrideAndAreValidated) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  VerticalOptions o;
  o.up = Vec3(0, 0, 2);
  o.floor_height = -0.5;
  o.ceiling_height = 3.0;
  const VerticalEstimate v = EstimateVertical(w.map.points, w.trajectory, scale, o);
  EXPECT_EQ(v.up_source, "option");
  EXPECT_EQ(v.up, Vec3::UnitZ());
  EXPECT_EQ(v.floor_height, -0.5);
  EXPECT_EQ(v.ceiling_height, 3.0);
  o.up = Vec3::Zero();
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "vertical.up");
  o = VerticalOptions();
  o.floor_height = 2.0;
  o.ceiling_height = 1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "ceiling_height > floor_height");
  NAVSPACE_EXPECT_THROW_MESSAGE(EstimateVertical(w.map.points, {}, scale), InputError, "no poses");
}

// A held floor (ceiling) stands while the fit finds a plane within two plane tolerances of it or
// none, and gives way to a fit beyond that or a trajectory that reaches it; tiles are still
// estimated about a held height (unlike a given one), and a held estimate says so.
TEST(Vertical, HeldPlanesStandWhileTheFitStaysNear) {
  const SyntheticWorld w = MakeBuiltInWorld("high_hall", 1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  const VerticalEstimate fit = EstimateVertical(w.map.points, w.trajectory, scale);
  ASSERT_TRUE(fit.floor_from_points && fit.ceiling_from_points);
  ASSERT_FALSE(fit.floor_held || fit.ceiling_held);
  ASSERT_FALSE(fit.tiles.empty()) << "the hall's ceiling is a tile of its own";
  const double tolerance = *ResolveVerticalOptions({}, scale).plane_tolerance;
  auto held = [&](double floor, double ceiling) {
    VerticalOptions o;
    o.held_floor_height = floor;
    o.held_ceiling_height = ceiling;
    return EstimateVertical(w.map.points, w.trajectory, scale, o);
  };
  // Near the fit: held, tiles as before.
  const VerticalEstimate near =
      held(fit.floor_height - 1.5 * tolerance, fit.ceiling_height + 1.5 * tolerance);
  EXPECT_TRUE(near.floor_held && near.ceiling_held);
  EXPECT_TRUE(near.floor_from_points && near.ceiling_from_points);
  EXPECT_EQ(near.floor_height, fit.floor_height - 1.5 * tolerance);
  EXPECT_EQ(near.ceiling_height, fit.ceiling_height + 1.5 * tolerance);
  EXPECT_EQ(near.tiles.size(), fit.tiles.size());
  // Far from it: the fit stands.
  const VerticalEstimate far =
      held(fit.floor_height - 2.5 * tolerance, fit.ceiling_height + 2.5 * tolerance);
  EXPECT_FALSE(far.floor_held || far.ceiling_held);
  EXPECT_EQ(far.floor_height, fit.floor_height);
  EXPECT_EQ(far.ceiling_height, fit.ceiling_height);
  // A trajectory reaching the held height: the fit stands.
  const VerticalEstimate reached = held(fit.path_min_height, fit.path_max_height);
  EXPECT_FALSE(reached.floor_held || reached.ceiling_held);
  EXPECT_EQ(reached.floor_height, fit.floor_height);
  // Where the fit finds no plane (no ceiling points), a held ceiling stands instead of the cap.
  const Scene open = Rotated(WorldWithCeiling(4), Mat3::Identity(), /*keep_ceiling=*/false);
  VerticalOptions few;
  few.min_plane_support = 1.0;  // no plane has every column: none is found
  const MapScale open_scale = EstimateScale(open.points, open.trajectory);
  const VerticalEstimate capped = EstimateVertical(open.points, open.trajectory, open_scale, few);
  ASSERT_FALSE(capped.ceiling_from_points);
  few.held_ceiling_height = capped.path_max_height + 0.5;
  const VerticalEstimate kept = EstimateVertical(open.points, open.trajectory, open_scale, few);
  EXPECT_TRUE(kept.ceiling_held && kept.ceiling_from_points);
  EXPECT_EQ(kept.ceiling_height, capped.path_max_height + 0.5);
  // Given heights win over held ones; held ones are validated.
  VerticalOptions both;
  both.floor_height = -0.5;
  both.held_floor_height = fit.floor_height;
  EXPECT_EQ(EstimateVertical(w.map.points, w.trajectory, scale, both).floor_height, -0.5);
  both = VerticalOptions();
  both.held_ceiling_height = std::numeric_limits<double>::infinity();
  NAVSPACE_EXPECT_THROW_MESSAGE(both.Validate(), OptionError, "vertical.held_ceiling_height");
}

// The real ORB-SLAM2 map has camera y down: up comes out near the cameras' -y, not +z.
TEST(Vertical, OrbSlam2MapUpFromCameras) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const std::string base = dir + "/orbslam2_mono_keyframes_mappoints/";
  const MapPoints pts = ReadMapPoints(base + "MapPointsInKeyFrames.txt");
  const Trajectory traj = ReadTrajectory(base + "KeyFrameTrajectory.txt");
  const VerticalEstimate v = EstimateVertical(pts.points, traj, EstimateScale(pts.points, traj));
  Vec3 mean_up = Vec3::Zero();
  for (const Pose& p : traj) mean_up += p.orientation * Vec3(0, -1, 0);
  EXPECT_LT(AngleDeg(v.up, mean_up), 25.0) << v.up.transpose() << " from " << v.up_source;
  EXPECT_LT(v.floor_height, v.ceiling_height);
}

}  // namespace
}  // namespace navspace
