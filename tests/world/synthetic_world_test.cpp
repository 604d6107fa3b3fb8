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
using test::DistanceToNearestTurn;
using test::InAnyPatch;
using test::PathDistance;
using test::WallCoordinates;

TEST(SquareLoopWorld, DeterministicGivenSeed) {
  SquareLoopOptions o;
  o.seed = 42;
  const SyntheticWorld a = MakeSquareLoopWorld(o), b = MakeSquareLoopWorld(o);
  ASSERT_EQ(a.map.points.size(), b.map.points.size());
  for (size_t i = 0; i < a.map.points.size(); ++i) {
    ASSERT_EQ(a.map.points[i], b.map.points[i]) << i;  // bitwise identical
    ASSERT_EQ(a.point_kind[i], b.point_kind[i]);
  }
  ASSERT_EQ(a.map.observations.size(), b.map.observations.size());
  for (size_t i = 0; i < a.map.observations.size(); ++i) {
    EXPECT_EQ(a.map.observations[i].pose, b.map.observations[i].pose);
    EXPECT_EQ(a.map.observations[i].point, b.map.observations[i].point);
  }
  o.seed = 43;
  const SyntheticWorld c = MakeSquareLoopWorld(o);
  const size_t n = std::min(a.map.points.size(), c.map.points.size());
  size_t same = 0;
  for (size_t i = 0; i < n; ++i) same += a.map.points[i] == c.map.points[i];
  EXPECT_LT(same, n / 100);
  // The geometry and the drive do not depend on the seed.
  ASSERT_EQ(a.trajectory.size(), c.trajectory.size());
  EXPECT_EQ(a.true_trajectory.back().position, c.true_trajectory.back().position);
}

TEST(SquareLoopWorld, RegistryAndOptions) {
  const std::vector<std::string> names = BuiltInWorldNames();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names[0], "square_loop");
  SquareLoopOptions o;
  o.seed = 5;
  const SyntheticWorld direct = MakeSquareLoopWorld(o);
  const SyntheticWorld named = MakeBuiltInWorld("square_loop", 5);
  ASSERT_EQ(direct.map.points.size(), named.map.points.size());
  EXPECT_EQ(direct.map.points[100], named.map.points[100]);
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
  for (size_t k = 0; k < truth.size(); ++k) {
    const Pose& p = truth[k];
    ASSERT_TRUE(w.truth.IsFree(p.position)) << k;
    // Corridors are 1.5 m wide at the narrowest and the drive keeps to the centreline.
    EXPECT_GE(w.truth.DistanceToEdges2D(p.position.head<2>()), 0.7) << k;
    EXPECT_NEAR(p.position.z(), 0.35, 1e-12);
    EXPECT_TRUE(p.has_orientation);
    if (k > 0) {
      const double step = (p.position - truth[k - 1].position).norm();
      EXPECT_GT(step, 0.1);
      EXPECT_LE(step, 0.15 + 1e-9);
      length += step;
      EXPECT_GT(p.timestamp, truth[k - 1].timestamp);
    }
    // Camera axes: z forward along the motion, x right, y down.
    const Mat3 R = p.orientation.toRotationMatrix();
    EXPECT_NEAR(R.col(1).dot(Vec3(0, 0, -1)), 1.0, 1e-12);
    if (k + 1 < truth.size()) {
      const Vec3 motion = (truth[k + 1].position - p.position).normalized();
      EXPECT_GT(R.col(2).dot(motion), 0.98) << k;
      EXPECT_GT(R.col(0).dot(motion.cross(Vec3::UnitZ())), 0.98) << k;  // right = fwd x up
    }
  }
  // Centreline rectangle 8.45 x 8.75 with four quarter arcs of radius 0.5.
  const double expected = 2 * (8.45 + 8.75) - 8 * 0.5 + 2 * M_PI * 0.5;
  EXPECT_NEAR(length, expected, 0.05);  // chords are slightly shorter than arcs
  // The loop closes.
  EXPECT_LT((truth.back().position - truth.front().position).norm(), 1e-9);
  EXPECT_LT(truth.back().orientation.angularDistance(truth.front().orientation), 1e-9);
  EXPECT_LT((w.trajectory.back().position - w.trajectory.front().position).norm(), 1e-9);
  // Counter-clockwise: total heading change +2 pi.
  double turn = 0.0;
  for (size_t k = 1; k < truth.size(); ++k) {
    const Vec3 f0 = truth[k - 1].orientation * Vec3::UnitZ(),
               f1 = truth[k].orientation * Vec3::UnitZ();
    turn += std::atan2(f0.cross(f1).z(), f0.dot(f1));
  }
  EXPECT_NEAR(turn, 2 * M_PI, 1e-9);
}

TEST(SquareLoopWorld, EstimatedTrajectoryDriftsSlowly) {
  const SyntheticWorld& w = World();
  double max_offset = 0.0;
  for (size_t k = 0; k < w.trajectory.size(); ++k) {
    const double off = (w.trajectory[k].position - w.true_trajectory[k].position).norm();
    max_offset = std::max(max_offset, off);
    EXPECT_LE(off, 0.15 + 1e-12);
    if (k > 0) {
      const double prev = (w.trajectory[k - 1].position - w.true_trajectory[k - 1].position).norm();
      EXPECT_LT(std::abs(off - prev), 0.01);  // slow: < 1 cm per pose
    }
  }
  EXPECT_GT(max_offset, 0.14);
}

TEST(SquareLoopWorld, PointCountsAndProportions) {
  const SyntheticWorld& w = World();
  const int n = static_cast<int>(w.map.points.size());
  EXPECT_GE(n, 4000);
  EXPECT_LE(n, 6000);
  ASSERT_EQ(w.point_kind.size(), w.map.points.size());
  ASSERT_EQ(w.true_points.size(), w.map.points.size());
  // Rounding the counts moves each share by at most 1 / n.
  EXPECT_NEAR(Count(w, PointKind::kFarOutlier) / double(n), 0.10, 1.0 / n + 1e-12);
  EXPECT_NEAR(Count(w, PointKind::kMisleading) / double(n), 0.03, 1.0 / n + 1e-12);
  // Floor and ceiling points exist; ceiling sparse.
  int floor = 0, ceiling = 0;
  for (int i = 0; i < n; ++i) {
    if (w.point_kind[i] != PointKind::kSurface) continue;
    floor += w.true_points[i].z() == 0.0;
    ceiling += w.true_points[i].z() == 2.5;
  }
  EXPECT_GT(floor, 150);
  EXPECT_GT(ceiling, 10);
  EXPECT_LT(ceiling, floor / 2);
}

TEST(SquareLoopWorld, SurfacePointsLieNearTheSurfaces) {
  const SyntheticWorld& w = World();
  std::vector<double> dist;
  // Worst case: range 7 m, corner noise 2.5, truncation at 3 sigma in depth and both lateral axes.
  const double sigma_max = (0.01 + 0.005 * 49) * 2.5;
  const double lateral_max = 0.002 * 7 * 2.5;
  const double bound = 3 * std::sqrt(sigma_max * sigma_max + 2 * lateral_max * lateral_max) + 0.15;
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (w.point_kind[i] != PointKind::kSurface) continue;
    EXPECT_LT(w.truth.DistanceToWalls(w.true_points[i]), 1e-9) << i;  // exactly on a surface
    const double d = w.truth.DistanceToWalls(w.map.points[i]);
    EXPECT_LT(d, bound) << i;
    dist.push_back(d);
  }
  std::sort(dist.begin(), dist.end());
  EXPECT_LT(dist[dist.size() / 2], 0.08);       // median
  EXPECT_LT(dist[dist.size() * 9 / 10], 0.25);  // 90th percentile
}

TEST(SquareLoopWorld, OutliersAreWhereTheyShouldBe) {
  const SyntheticWorld& w = World();
  int misleading = 0, near_path = 0;
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    const Vec3& t = w.true_points[i];
    if (w.point_kind[i] == PointKind::kFarOutlier) {
      EXPECT_FALSE(w.truth.IsFree(t)) << i;
      EXPECT_GT(w.truth.DistanceToFreeSpace(t), 0.0) << i;
    } else if (w.point_kind[i] == PointKind::kMisleading) {
      ++misleading;
      EXPECT_TRUE(w.truth.IsFree(t)) << i;
      const double d = PathDistance(w.true_trajectory, t);
      EXPECT_GE(d, 0.1 - 1e-9) << i;
      EXPECT_LE(d, 0.6 + 1e-9) << i;
      near_path += d < 0.3;
      // What a filter sees: the drifted point against the drifted path. The point carries the
      // drift of the pose that saw it, up to 4.5 m of path earlier; drift changes by at most
      // drift_max * pi / L per metre (L ~ 33.5 m).
      const double seen = PathDistance(w.trajectory, w.map.points[i]);
      EXPECT_NEAR(seen, d, 4.5 * 0.15 * M_PI / 33.5 + 1e-3) << i;
    }
  }
  ASSERT_GT(misleading, 0);
  EXPECT_GT(near_path, misleading / 5);  // some inside a robot radius of 0.3 m, by design
}

TEST(SquareLoopWorld, ObservationsAreValidAndInFrontOfTheCamera) {
  const SyntheticWorld& w = World();
  const int n_points = static_cast<int>(w.map.points.size());
  const int n_poses = static_cast<int>(w.trajectory.size());
  std::vector<int> seen(n_points, 0);
  for (const Observation& o : w.map.observations) {
    ASSERT_GE(o.pose, 0);
    ASSERT_LT(o.pose, n_poses);
    ASSERT_GE(o.point, 0);
    ASSERT_LT(o.point, n_points);
    ++seen[o.point];
    const Pose& pose = w.trajectory[o.pose];
    const Vec3 p_c = pose.orientation.conjugate() * (w.map.points[o.point] - pose.position);
    EXPECT_GT(p_c.z(), 0.0) << "point " << o.point << " pose " << o.pose;
  }
  int multi = 0;
  for (int i = 0; i < n_points; ++i) {
    EXPECT_GE(seen[i], 1) << i;
    EXPECT_LE(seen[i], 8) << i;
    multi += seen[i] > 1;
  }
  EXPECT_GT(multi, n_points / 2);
  // The first observation of each surface point is the pose that generated it: the true point is
  // inside its field of view (tan half angles 1.0 and 0.75) and depth range [0.3, 7].
  std::vector<int> first(n_points, -1);
  for (const Observation& o : w.map.observations)
    if (first[o.point] < 0) first[o.point] = o.pose;
  for (int i = 0; i < n_points; ++i) {
    if (w.point_kind[i] != PointKind::kSurface) continue;
    const Pose& pose = w.true_trajectory[first[i]];
    const Vec3 p_c = pose.orientation.conjugate() * (w.true_points[i] - pose.position);
    EXPECT_GE(p_c.z(), 0.3 - 1e-9);
    EXPECT_LE(p_c.z(), 7.0 + 1e-9);
    EXPECT_LE(std::abs(p_c.x()), 1.0 * p_c.z() + 1e-9);
    EXPECT_LE(std::abs(p_c.y()), 0.75 * p_c.z() + 1e-9);
  }
}

TEST(SquareLoopWorld, BarrenStretchesHaveNoPoints) {
  const SyntheticWorld& w = World();
  ASSERT_GE(w.barren.size(), 4u);
  // Measured points may be pushed into a gap by depth noise along grazing rays; compare the
  // gap's interior (0.4 m from its ends) with 1 m windows beside it.
  constexpr double kMargin = 0.4, kWindow = 1.0;
  for (const WallPatch& b : w.barren) {
    const WallSegment& wall = w.truth.walls[b.wall];
    ASSERT_GE(b.t1 - b.t0, 1.4);
    int in_gap = 0, inside_measured = 0, beside_measured = 0;
    for (size_t i = 0; i < w.map.points.size(); ++i) {
      if (w.point_kind[i] != PointKind::kSurface) continue;
      double t, s;
      WallCoordinates(wall, w.true_points[i], &t, &s);
      if (std::abs(s) < 1e-9 && t >= b.t0 && t <= b.t1) ++in_gap;
      WallCoordinates(wall, w.map.points[i], &t, &s);
      if (std::abs(s) > 0.2) continue;
      if (t > b.t0 + kMargin && t < b.t1 - kMargin) ++inside_measured;
      if ((t > b.t1 + kMargin && t < b.t1 + kMargin + kWindow) ||
          (t < b.t0 - kMargin && t > b.t0 - kMargin - kWindow))
        ++beside_measured;
    }
    EXPECT_EQ(in_gap, 0) << "wall " << b.wall;
    const double inside_density = inside_measured / (b.t1 - b.t0 - 2 * kMargin);
    const double beside_density = beside_measured / (2 * kWindow);
    EXPECT_GT(beside_measured, 40) << "wall " << b.wall;
    EXPECT_LT(inside_density, 0.25 * beside_density) << "wall " << b.wall;
  }
}

// Points per square metre of wall, from true positions, split by distance to the nearest turn.
TEST(SquareLoopWorld, CornersHaveFewerAndWorsePoints) {
  const SyntheticWorld& w = World();
  constexpr double kZone = 1.2;
  // Wall area in each zone (outside barren and textured patches), by 1 cm x 5 cm cells.
  double area_corner = 0, area_straight = 0;
  for (int i = 0; i < 8; ++i) {
    const WallSegment& wall = w.truth.walls[i];
    for (double t = 0.005; t < wall.Length(); t += 0.01) {
      const Vec2 q = wall.a + t * wall.Direction();
      const double d = DistanceToNearestTurn(w, q);
      for (double z = 0.025; z < 2.5; z += 0.05) {
        if (InAnyPatch(w.barren, i, t, z) || InAnyPatch(w.textured, i, t, z)) continue;
        if (d <= kZone) area_corner += 0.01 * 0.05;
        if (d >= 2 * kZone) area_straight += 0.01 * 0.05;
      }
    }
  }
  int n_corner = 0, n_straight = 0;
  double err_corner = 0, err_straight = 0;
  for (size_t k = 0; k < w.map.points.size(); ++k) {
    if (w.point_kind[k] != PointKind::kSurface) continue;
    const Vec3& p = w.true_points[k];
    if (p.z() == 0.0 || p.z() == 2.5) continue;  // floor / ceiling
    int wall = -1;
    double t = 0, s = 0;
    for (int i = 0; i < 8 && wall < 0; ++i) {
      WallCoordinates(w.truth.walls[i], p, &t, &s);
      if (std::abs(s) < 1e-9 && t >= 0 && t <= w.truth.walls[i].Length()) wall = i;
    }
    ASSERT_GE(wall, 0);
    if (InAnyPatch(w.barren, wall, t, p.z()) || InAnyPatch(w.textured, wall, t, p.z())) continue;
    const double d = DistanceToNearestTurn(w, p.head<2>());
    const double err = (w.map.points[k] - p).norm();
    if (d <= kZone) {
      ++n_corner;
      err_corner += err;
    }
    if (d >= 2 * kZone) {
      ++n_straight;
      err_straight += err;
    }
  }
  ASSERT_GT(n_corner, 30);
  ASSERT_GT(n_straight, 300);
  const double density_corner = n_corner / area_corner,
               density_straight = n_straight / area_straight;
  EXPECT_LT(density_corner, 0.6 * density_straight)
      << density_corner << " vs " << density_straight << " points/m^2";
  EXPECT_GT(err_corner / n_corner, 1.5 * err_straight / n_straight);
}

TEST(SquareLoopWorld, TexturedPatchesAreDenser) {
  const SyntheticWorld& w = World();
  for (const WallPatch& patch : w.textured) {
    const WallSegment& wall = w.truth.walls[patch.wall];
    int inside = 0;
    for (size_t k = 0; k < w.map.points.size(); ++k) {
      if (w.point_kind[k] != PointKind::kSurface) continue;
      double t, s;
      WallCoordinates(wall, w.true_points[k], &t, &s);
      if (std::abs(s) < 1e-9 && InAnyPatch({patch}, patch.wall, t, w.true_points[k].z())) ++inside;
    }
    const double area = (patch.t1 - patch.t0) * (patch.z1 - patch.z0);
    // 4x the base wall density of 30 / m^2 (away from corners); allow for sampling noise.
    EXPECT_GT(inside / area, 2.5 * 30) << "patch on wall " << patch.wall;
  }
}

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
