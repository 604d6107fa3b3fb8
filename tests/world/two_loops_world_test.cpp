// The "two_loops" built-in world: geometry from the documented dimensions (synthetic_world.h),
// the figure-eight drive, and the same point model as the square loop.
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

using test::Count;
using test::DistanceToNearestTurn;
using test::PathDistance;
using test::WallCoordinates;

const SyntheticWorld& World() {
  static const SyntheticWorld world = MakeBuiltInWorld("two_loops", 1);
  return world;
}

// Documented layout.
constexpr double kFreeArea = 8.0 * 7.0 + 9.6 * 8.7 - 1.6 * 1.7 + 4.0 * 1.1  // outer boundary
                             - 4.8 * 3.8                                    // block A
                             - (6.5 * 5.2 - 4.0 * 1.1);                     // block B with notch
const Vec2 kCrossing(7.2, 6.15);
const Vec2 kRoomMin(9.4, 11.1), kRoomMax(13.4, 15.1);
// Centreline segments of the corridors (between the corridor ends, through the room for B north).
struct Corridor {
  const char* name;
  Vec2 a, b;
  double half_width;
};
const Corridor kCorridors[] = {
    {"A south", Vec2(0.8, 0.75), Vec2(7.2, 0.75), 0.75},
    {"A east", Vec2(7.2, 0.75), Vec2(7.2, 5.3), 0.8},
    {"B west", Vec2(7.2, 7.0), Vec2(7.2, 13.1), 0.8},
    {"B north", Vec2(7.2, 13.1), Vec2(15.25, 13.1), 0.9},
    {"B east", Vec2(15.25, 13.1), Vec2(15.25, 6.15), 0.75},
    {"B south", Vec2(15.25, 6.15), Vec2(8.0, 6.15), 0.85},
    {"A north", Vec2(6.4, 6.15), Vec2(0.8, 6.15), 0.85},
    {"A west", Vec2(0.8, 6.15), Vec2(0.8, 0.75), 0.8},
};

Vec3 Forward(const Pose& p) { return p.orientation * Vec3::UnitZ(); }

bool InRoom(const Vec2& q) {
  return q.x() > kRoomMin.x() && q.x() < kRoomMax.x() && q.y() > kRoomMin.y() &&
         q.y() < kRoomMax.y();
}

/// Length of the free straight ray from q in direction d (2-D), up to `limit`, in 1 cm steps.
double FreeRay(const GroundTruth& t, const Vec2& q, const Vec2& d, double limit) {
  double s = 0.0;
  while (s < limit && t.IsFree2D(q + (s + 0.01) * d)) s += 0.01;
  return s;
}

TEST(TwoLoopsWorld, RegistryAndOptions) {
  const std::vector<std::string> names = BuiltInWorldNames();
  EXPECT_EQ(names, (std::vector<std::string>{"square_loop", "two_loops", "high_hall"}));
  SquareLoopOptions o;
  o.seed = 5;
  const SyntheticWorld direct = MakeTwoLoopsWorld(o);
  const SyntheticWorld named = MakeBuiltInWorld("two_loops", 5);
  EXPECT_EQ(named.truth.name, "two_loops");
  ASSERT_NO_FATAL_FAILURE(test::ExpectNamedWorldIsTheDirectOne(direct, named));
  NAVSPACE_EXPECT_THROW_MESSAGE(MakeBuiltInWorld("triangle", 1), OptionError,
                                "^world = triangle\\. Violated constraint: one of: square_loop, "
                                "two_loops, high_hall$");
  SquareLoopOptions bad;
  bad.turn_radius = 0.6;
  NAVSPACE_EXPECT_THROW_MESSAGE(MakeTwoLoopsWorld(bad), OptionError,
                                "^SquareLoopOptions\\.turn_radius = 0\\.59999999999999998\\. "
                                "Violated constraint: 0 <= turn_radius <= 0\\.55");
  bad = {};
  bad.pose_spacing = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(MakeTwoLoopsWorld(bad), OptionError, "pose_spacing = 0\\.");
}

TEST(TwoLoopsWorld, DeterministicGivenSeed) {
  const test::SeededWorlds s = test::MakeSeededWorlds(MakeTwoLoopsWorld);
  ASSERT_NO_FATAL_FAILURE(test::ExpectDeterministicGivenSeed(s));
  const SyntheticWorld &a = s.a, &b = s.b, &c = s.c;
  for (size_t i = 0; i < a.map.points.size(); ++i)
    ASSERT_EQ(a.true_points[i], b.true_points[i]) << i;
  for (size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.true_trajectory[k].position, c.true_trajectory[k].position);
    EXPECT_EQ(a.trajectory[k].position, c.trajectory[k].position);
  }
  EXPECT_EQ(GroundTruthToJson(a.truth), GroundTruthToJson(c.truth));
}

TEST(TwoLoopsWorld, Dimensions) {
  const GroundTruth& t = World().truth;
  t.Validate("two_loops");
  EXPECT_EQ(t.name, "two_loops");
  EXPECT_EQ(t.floor_z, 0.0);
  EXPECT_EQ(t.ceiling_z, 2.5);
  ASSERT_EQ(t.outer_boundaries.size(), 1u);
  EXPECT_EQ(t.outer_boundaries[0].size(), 12u);
  ASSERT_EQ(t.obstacles.size(), 2u);
  EXPECT_EQ(t.obstacles[0].size(), 4u);
  EXPECT_EQ(t.obstacles[1].size(), 8u);
  EXPECT_NEAR(kFreeArea, 93.56, 1e-9);
  EXPECT_NEAR(t.FreeVolume(), 233.9, 1e-9);
  EXPECT_TRUE(t.bounds.min().isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(t.bounds.max().isApprox(Vec3(16.0, 15.1, 2.5)));
  // One wall per polygon edge, numbered as documented.
  ASSERT_EQ(t.walls.size(), 24u);
  double perimeter = 0.0;
  for (const auto* set : {&t.outer_boundaries, &t.obstacles})
    for (const Polygon2& poly : *set)
      for (size_t i = 0; i < poly.size(); ++i)
        perimeter += (poly[(i + 1) % poly.size()] - poly[i]).norm();
  double wall_length = 0.0;
  for (int i = 0; i < 24; ++i) {
    const WallSegment& w = t.walls[i];
    wall_length += w.Length();
    EXPECT_EQ(w.area, i + 1);
    EXPECT_EQ(w.outer, i < 12) << "wall " << i;
    const Vec2 mid = 0.5 * (w.a + w.b);
    EXPECT_TRUE(t.IsFree2D(mid + 0.01 * w.InwardNormal())) << "wall " << i;
    EXPECT_FALSE(t.IsFree2D(mid - 0.01 * w.InwardNormal())) << "wall " << i;
    // The band reaches the corridor centreline (the room's centre for the room walls) and stays in
    // the free space.
    const Vec2 inner = mid + w.band_depth * w.InwardNormal();
    EXPECT_TRUE(t.IsFree2D(inner)) << "wall " << i;
    const bool room_wall = InRoom(mid + 0.01 * w.InwardNormal());
    if (room_wall) {
      EXPECT_EQ(w.band_depth, 2.0) << "wall " << i;
    } else {
      EXPECT_NEAR(t.DistanceToEdges2D(inner), w.band_depth, 1e-9) << "wall " << i;
    }
  }
  EXPECT_NEAR(wall_length, perimeter, 1e-9);
  const int room_walls[] = {5, 6, 7, 19, 20, 21};
  for (const int i : room_walls) EXPECT_EQ(t.walls[i].band_depth, 2.0) << i;
  EXPECT_EQ(t.walls[6].a, Vec2(13.4, 15.1));
  EXPECT_EQ(t.walls[6].b, Vec2(9.4, 15.1));
  EXPECT_EQ(t.walls[20].a, Vec2(9.4, 11.1));
  EXPECT_EQ(t.walls[20].b, Vec2(13.4, 11.1));
  // Spot checks of the floor plan.
  EXPECT_TRUE(t.IsFree(Vec3(11.4, 13.1, 1.0)));   // room centre
  EXPECT_TRUE(t.IsFree(Vec3(11.4, 11.2, 1.0)));   // room, in block B's notch
  EXPECT_TRUE(t.IsFree(Vec3(11.4, 15.0, 1.0)));   // room, north of the corridor
  EXPECT_FALSE(t.IsFree(Vec3(11.4, 15.2, 1.0)));  // beyond the room
  EXPECT_FALSE(t.IsFree(Vec3(8.7, 11.6, 1.0)));   // block B beside the notch
  EXPECT_FALSE(t.IsFree(Vec3(14.0, 11.6, 1.0)));
  EXPECT_FALSE(t.IsFree(Vec3(11.0, 9.0, 1.0)));  // block B
  EXPECT_FALSE(t.IsFree(Vec3(4.0, 3.4, 1.0)));   // block A
  EXPECT_TRUE(t.IsFree(Vec3(7.2, 6.15, 1.0)));   // crossing
  EXPECT_FALSE(t.IsFree(Vec3(3.0, 10.0, 1.0)));  // outside, north-west
  EXPECT_FALSE(t.IsFree(Vec3(12.0, 2.0, 1.0)));  // outside, south-east
  EXPECT_FALSE(t.IsFree(Vec3(7.2, 14.5, 1.0)));  // beyond B north, west of the room
  EXPECT_NEAR(t.DistanceToWalls(Vec3(11.4, 13.1, 1.0)), 1.0, 1e-12);  // floor 1.0, walls 2.0
  for (const Corridor& c : kCorridors) {
    const Vec2 mid = 0.5 * (c.a + c.b);
    if (InRoom(mid)) continue;
    EXPECT_NEAR(t.DistanceToEdges2D(mid), c.half_width, 1e-9) << c.name;
  }
}

TEST(TwoLoopsWorld, FreeVolumeMatchesMonteCarlo) {
  const GroundTruth& t = World().truth;
  const Eigen::AlignedBox3d box(Vec3(-0.5, -0.5, -0.2), Vec3(16.5, 15.6, 2.7));
  // Standard error ~0.5 m^3.
  EXPECT_NEAR(test::MonteCarloFreeVolume(t, box, 400000), t.FreeVolume(), 2.5);
  EXPECT_NEAR(t.FreeVolume(), kFreeArea * 2.5, 1e-9);
}

TEST(TwoLoopsWorld, JunctionWhereFourCorridorsMeet) {
  const SyntheticWorld& w = World();
  const GroundTruth& t = w.truth;
  // From the crossing, free corridors lead east, west, north and south (each further than 3 m);
  // it is a junction of corridors, not a room: the nearest wall corners are 0.8-1.2 m away.
  int open = 0;
  for (const Vec2& d : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)})
    open += FreeRay(t, kCrossing, d, 3.0) >= 3.0;
  EXPECT_GE(open, 3);
  EXPECT_EQ(open, 4);
  EXPECT_NEAR(t.DistanceToEdges2D(kCrossing), std::hypot(0.8, 0.85), 1e-9);
  // Diagonals hit the blocks' corners and the outer corners soon.
  for (const Vec2& d : {Vec2(1, 1), Vec2(1, -1), Vec2(-1, 1), Vec2(-1, -1)})
    EXPECT_LT(FreeRay(t, kCrossing, d.normalized(), 3.0), 1.3);
  // The drive goes straight through it twice: heading north, and later heading west.
  bool north = false, west = false;
  for (const Pose& p : w.true_trajectory) {
    if ((p.position.head<2>() - kCrossing).norm() > 0.1) continue;
    const Vec3 f = Forward(p);
    north = north || f.y() > 0.999;
    west = west || f.x() < -0.999;
  }
  EXPECT_TRUE(north);
  EXPECT_TRUE(west);
  EXPECT_GT(DistanceToNearestTurn(w, kCrossing), 5.0);  // not a corner zone
}

TEST(TwoLoopsWorld, TrajectoryDrivesTheFigureEightInsideTheFreeSpace) {
  const SyntheticWorld& w = World();
  const Trajectory& truth = w.true_trajectory;
  ASSERT_EQ(truth.size(), w.trajectory.size());
  EXPECT_EQ(truth.size(), 400u);
  double length = 0.0;
  // Corridors are at least 1.5 m wide and the drive keeps to the centrelines (0.9 m off the
  // room's walls in the room).
  ASSERT_NO_FATAL_FAILURE(test::ExpectPosesFollowTheDrive(w, 0.75 - 1e-9, &length));
  // Centreline polyline 62.4 m with 12 quarter arcs of radius 0.5.
  const double expected = 62.4 - 12 * 0.5 * (2.0 - M_PI / 2.0);
  EXPECT_NEAR(length, expected, 0.06);
  EXPECT_EQ(w.turns.size(), 11u);  // the lap's entry and exit corner once
  test::ExpectTheLoopCloses(w);
  EXPECT_TRUE(truth.front().position.isApprox(Vec3(2.5, 0.75, 0.35)));
  // Loop A counter-clockwise (+2 pi), loop B and the room lap clockwise (-2 pi each).
  EXPECT_NEAR(test::TotalHeadingChange(truth), -2 * M_PI, 1e-9);
}

TEST(TwoLoopsWorld, DriveVisitsEveryCorridorAndTheRoom) {
  const SyntheticWorld& w = World();
  const GroundTruth& t = w.truth;
  for (const Corridor& c : kCorridors) {
    const double len = (c.b - c.a).norm();
    for (double s = 0.0; s <= len + 1e-9; s += 0.1) {
      const Vec2 q = c.a + s * (c.b - c.a) / len;
      ASSERT_TRUE(t.IsFree2D(q)) << c.name << " " << s;
      EXPECT_LE(PathDistance(w.true_trajectory, Vec3(q.x(), q.y(), 0.35)), 0.5)
          << c.name << " at " << s;
    }
  }
  // The room: the drive laps it, facing each of its walls, within 1 m of each side.
  int in_room = 0;
  bool faces[4] = {false, false, false, false};  // +x, +y, -x, -y
  double near_side[4] = {1e9, 1e9, 1e9, 1e9};    // west, south, east, north sides
  for (const Pose& p : w.true_trajectory) {
    const Vec2 q = p.position.head<2>();
    if (!InRoom(q)) continue;
    ++in_room;
    const Vec3 f = Forward(p);
    faces[0] = faces[0] || f.x() > 0.999;
    faces[1] = faces[1] || f.y() > 0.999;
    faces[2] = faces[2] || f.x() < -0.999;
    faces[3] = faces[3] || f.y() < -0.999;
    near_side[0] = std::min(near_side[0], q.x() - kRoomMin.x());
    near_side[1] = std::min(near_side[1], q.y() - kRoomMin.y());
    near_side[2] = std::min(near_side[2], kRoomMax.x() - q.x());
    near_side[3] = std::min(near_side[3], kRoomMax.y() - q.y());
  }
  EXPECT_GT(in_room, 60);  // the lap is 8.8 m, plus 4 m of corridor through the room
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(faces[i]) << i;
    EXPECT_LE(near_side[i], 1.0) << i;
  }
}

TEST(TwoLoopsWorld, EstimatedTrajectoryDriftsSlowly) { test::ExpectSlowDrift(World()); }

TEST(TwoLoopsWorld, PointCountsAndProportions) {
  const SyntheticWorld& w = World();
  ASSERT_NO_FATAL_FAILURE(test::ExpectPointCountsAndProportions(
      w, /*min_points=*/5500, /*max_points=*/7500, /*min_floor=*/300, /*min_ceiling=*/40));
  // Every wall is seen, the room's too (all of the room is in corner zones: ~10 per m^2).
  std::vector<int> per_wall(w.truth.walls.size(), 0);
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (w.point_kind[i] != PointKind::kSurface) continue;
    const Vec3& p = w.true_points[i];
    if (p.z() == 0.0 || p.z() == 2.5) continue;
    for (size_t k = 0; k < w.truth.walls.size(); ++k) {
      double t, s;
      WallCoordinates(w.truth.walls[k], p, &t, &s);
      if (std::abs(s) < 1e-9 && t >= -1e-9 && t <= w.truth.walls[k].Length() + 1e-9) {
        ++per_wall[k];
        break;
      }
    }
  }
  for (size_t k = 0; k < per_wall.size(); ++k) {
    EXPECT_GT(per_wall[k], 2.0 * w.truth.walls[k].Length() * 2.5) << "wall " << k;
  }
}

TEST(TwoLoopsWorld, SurfacePointsLieNearTheSurfaces) {
  test::ExpectSurfacePointsNearTheSurfaces(World());
}

TEST(TwoLoopsWorld, OutliersAreWhereTheyShouldBe) {
  const SyntheticWorld& w = World();
  test::ExpectOutliersWhereTheyShouldBe(w, test::PathLength(w.true_trajectory),
                                        /*min_misleading=*/100);
}

TEST(TwoLoopsWorld, ObservationsAreValidAndInFrontOfTheCamera) {
  const SyntheticWorld& w = World();
  ASSERT_NO_FATAL_FAILURE(test::ExpectObservationsValidAndInFront(w));
  // Points are ordered by their generating pose (the first to see them).
  std::vector<bool> seen(w.map.points.size(), false);
  int previous_first = 0;
  for (const Observation& o : w.map.observations) {
    if (seen[o.point]) continue;
    seen[o.point] = true;
    EXPECT_GE(o.pose, previous_first) << "point " << o.point;
    previous_first = o.pose;
  }
}

TEST(TwoLoopsWorld, BarrenStretchesHaveNoPoints) {
  const SyntheticWorld& w = World();
  ASSERT_EQ(w.barren.size(), 7u);
  // Here the windows beside each stretch fit on its wall, and the stretch is away from the turns.
  for (const WallPatch& b : w.barren) {
    const WallSegment& wall = w.truth.walls[b.wall];
    EXPECT_GE(b.t0 - test::kBarrenMargin - test::kBarrenWindow, 0.0) << "wall " << b.wall;
    EXPECT_LE(b.t1 + test::kBarrenMargin + test::kBarrenWindow, wall.Length()) << "wall " << b.wall;
    test::ExpectPatchEndsAwayFromTurns(w, b, 2.4, "barren stretch on");
  }
  test::ExpectBarrenStretchesHaveNoPoints(w);
}

TEST(TwoLoopsWorld, TexturedPatchesAreDenser) {
  const SyntheticWorld& w = World();
  ASSERT_EQ(w.textured.size(), 5u);
  for (const WallPatch& patch : w.textured)
    test::ExpectPatchEndsAwayFromTurns(w, patch, 2.4, "patch on");
  test::ExpectTexturedPatchesDenser(w);
}

TEST(TwoLoopsWorld, CornersHaveFewerAndWorsePoints) {
  test::ExpectCornersHaveFewerAndWorsePoints(World(), /*min_corner=*/100, /*min_straight=*/1000);
}

TEST(TwoLoopsWorld, GroundTruthJsonRoundTripIsExact) {
  const GroundTruth& t = World().truth;
  GroundTruth back;
  ASSERT_NO_FATAL_FAILURE(test::ExpectGroundTruthJsonRoundTrip(t, "two_loops.json", &back));
  EXPECT_EQ(back.name, "two_loops");
  for (size_t i = 0; i < t.outer_boundaries.size(); ++i)
    EXPECT_EQ(back.outer_boundaries[i], t.outer_boundaries[i]);
  EXPECT_EQ(back.FreeVolume(), t.FreeVolume());
}

}  // namespace
}  // namespace navspace
