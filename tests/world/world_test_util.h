#pragma once
// Helpers shared by the synthetic world tests: geometry helpers, and the checks that every built-in
// world must pass (each takes the world and whatever differs between the worlds; each failure
// names the world through a scoped trace, and the wall or patch where there is one).
//
// The checks stop at their first fatal failure like a test body does; callers that go on after a
// check wrap it in ASSERT_NO_FATAL_FAILURE so that the test stops there too.

#include <gtest/gtest.h>

#include <random>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "navspace/world/ground_truth.h"
#include "navspace/world/synthetic_world.h"
#include "random_draws.h"

namespace navspace::test {

inline int Count(const SyntheticWorld& w, PointKind kind) {
  return static_cast<int>(std::count(w.point_kind.begin(), w.point_kind.end(), kind));
}

/// Wall-local coordinate t (from a, along a -> b) and signed offset s (into the free space).
inline void WallCoordinates(const WallSegment& w, const Vec3& p, double* t, double* s) {
  const Vec2 q = p.head<2>() - w.a;
  *t = q.dot(w.Direction());
  *s = q.dot(w.InwardNormal());
}

inline bool InAnyPatch(const std::vector<WallPatch>& patches, int wall, double t, double z) {
  for (const WallPatch& p : patches)
    if (p.wall == wall && t >= p.t0 && t <= p.t1 && z >= p.z0 && z <= p.z1) return true;
  return false;
}

inline double DistanceToNearestTurn(const SyntheticWorld& w, const Vec2& q) {
  double d = 1e9;
  for (const Vec2& t : w.turns) d = std::min(d, (q - t).norm());
  return d;
}

/// Distance from p to the polyline of the trajectory's positions.
inline double PathDistance(const Trajectory& traj, const Vec3& p) {
  double best = 1e9;
  for (size_t k = 0; k + 1 < traj.size(); ++k) {
    const Vec3 a = traj[k].position, ab = traj[k + 1].position - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

/// Length of the polyline of the trajectory's positions.
inline double PathLength(const Trajectory& traj) {
  double length = 0.0;
  for (size_t k = 1; k < traj.size(); ++k)
    length += (traj[k].position - traj[k - 1].position).norm();
  return length;
}

/// Total signed change of heading (camera z axis, about +z) along the trajectory.
inline double TotalHeadingChange(const Trajectory& traj) {
  double turn = 0.0;
  for (size_t k = 1; k < traj.size(); ++k) {
    const Vec3 f0 = traj[k - 1].orientation * Vec3::UnitZ(),
               f1 = traj[k].orientation * Vec3::UnitZ();
    turn += std::atan2(f0.cross(f1).z(), f0.dot(f1));
  }
  return turn;
}

/// The free volume of `t` by Monte Carlo: `samples` points uniform in `box` (fixed seed).
inline double MonteCarloFreeVolume(const GroundTruth& t, const Eigen::AlignedBox3d& box,
                                   int samples) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0;
  for (int i = 0; i < samples; ++i) {
    inside += t.IsFree(box.min() + box.sizes().cwiseProduct(test::Draw3(u, rng)));
  }
  return box.volume() * inside / samples;
}

inline std::string WorldTrace(const SyntheticWorld& w) { return "world " + w.truth.name; }

// ---------------------------------------------------------------------------------------------
// Checks shared by the built-in worlds.

/// A built-in world's maker (MakeSquareLoopWorld, MakeTwoLoopsWorld).
using WorldMaker = SyntheticWorld (*)(const SquareLoopOptions&);

/// Two worlds from seed 42 (a, b) and one from seed 43 (c), default options otherwise.
struct SeededWorlds {
  SyntheticWorld a, b, c;
};

inline SeededWorlds MakeSeededWorlds(WorldMaker make) {
  SquareLoopOptions o;
  o.seed = 42;
  SeededWorlds s{make(o), make(o), {}};
  o.seed = 43;
  s.c = make(o);
  return s;
}

/// Same seed (s.a, s.b): bitwise the same points, kinds and observations; another seed (s.c):
/// other points, the same drive length.
inline void ExpectDeterministicGivenSeed(const SeededWorlds& s) {
  const SyntheticWorld &a = s.a, &b = s.b, &c = s.c;
  SCOPED_TRACE(WorldTrace(a));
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
  const size_t n = std::min(a.map.points.size(), c.map.points.size());
  size_t same = 0;
  for (size_t i = 0; i < n; ++i) same += a.map.points[i] == c.map.points[i];
  EXPECT_LT(same, n / 100);
  // The geometry and the drive do not depend on the seed.
  ASSERT_EQ(a.trajectory.size(), c.trajectory.size());
}

/// The built-in world by name is the one its maker builds.
inline void ExpectNamedWorldIsTheDirectOne(const SyntheticWorld& direct,
                                           const SyntheticWorld& named) {
  SCOPED_TRACE(WorldTrace(direct));
  ASSERT_EQ(direct.map.points.size(), named.map.points.size());
  EXPECT_EQ(direct.map.points[100], named.map.points[100]);
}

/// Every pose of the true drive: in the free space at least `min_edge_distance` from the walls
/// (2-D), at camera height 0.35, 0.1-0.15 m after the previous one and later in time, camera z
/// along the motion, x right, y down. Adds the drive's length to *length.
inline void ExpectPosesFollowTheDrive(const SyntheticWorld& w, double min_edge_distance,
                                      double* length) {
  SCOPED_TRACE(WorldTrace(w));
  const Trajectory& truth = w.true_trajectory;
  for (size_t k = 0; k < truth.size(); ++k) {
    const Pose& p = truth[k];
    ASSERT_TRUE(w.truth.IsFree(p.position)) << k;
    EXPECT_GE(w.truth.DistanceToEdges2D(p.position.head<2>()), min_edge_distance) << k;
    EXPECT_NEAR(p.position.z(), 0.35, 1e-12);
    EXPECT_TRUE(p.has_orientation);
    if (k > 0) {
      const double step = (p.position - truth[k - 1].position).norm();
      EXPECT_GT(step, 0.1);
      EXPECT_LE(step, 0.15 + 1e-9);
      *length += step;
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
}

/// The loop closes, in the true and in the estimated drive.
inline void ExpectTheLoopCloses(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
  const Trajectory& truth = w.true_trajectory;
  EXPECT_LT((truth.back().position - truth.front().position).norm(), 1e-9);
  EXPECT_LT(truth.back().orientation.angularDistance(truth.front().orientation), 1e-9);
  EXPECT_LT((w.trajectory.back().position - w.trajectory.front().position).norm(), 1e-9);
}

/// The estimated drive leaves the true one by up to 0.15 m, slowly (< 1 cm per pose).
inline void ExpectSlowDrift(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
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

/// Between min_points and max_points points, 10 % far outliers and 3 % misleading ones; more than
/// min_floor surface points on the floor and more than min_ceiling (but sparse) on the ceiling.
inline void ExpectPointCountsAndProportions(const SyntheticWorld& w, int min_points, int max_points,
                                            int min_floor, int min_ceiling) {
  SCOPED_TRACE(WorldTrace(w));
  const int n = static_cast<int>(w.map.points.size());
  EXPECT_GE(n, min_points);
  EXPECT_LE(n, max_points);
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
  EXPECT_GT(floor, min_floor);
  EXPECT_GT(ceiling, min_ceiling);
  EXPECT_LT(ceiling, floor / 2);
}

/// Surface points: the true ones exactly on a surface, the measured ones near it.
inline void ExpectSurfacePointsNearTheSurfaces(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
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

/// Far outliers in the solid, misleading points in the free space 0.1-0.6 m off the path (more
/// than min_misleading of them). `path_length` is the drive's length (m), which bounds how fast
/// the drift changes.
inline void ExpectOutliersWhereTheyShouldBe(const SyntheticWorld& w, double path_length,
                                            int min_misleading) {
  SCOPED_TRACE(WorldTrace(w));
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
      // drift_max * pi / L per metre (L = path_length).
      const double seen = PathDistance(w.trajectory, w.map.points[i]);
      EXPECT_NEAR(seen, d, 4.5 * 0.15 * M_PI / path_length + 1e-3) << i;
    }
  }
  ASSERT_GT(misleading, min_misleading);
  EXPECT_GT(near_path, misleading / 5);  // some inside a robot radius of 0.3 m, by design
}

/// Observations refer to existing poses and points, in front of the camera; every point is seen
/// 1-8 times, most more than once; a surface point's first observation is the pose that generated
/// it, within its field of view (tan half angles 1.0 and 0.75) and depth range [0.3, 7].
inline void ExpectObservationsValidAndInFront(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
  const int n_points = static_cast<int>(w.map.points.size());
  const int n_poses = static_cast<int>(w.trajectory.size());
  std::vector<int> seen(n_points, 0);
  std::vector<int> first(n_points, -1);
  for (const Observation& o : w.map.observations) {
    ASSERT_GE(o.pose, 0);
    ASSERT_LT(o.pose, n_poses);
    ASSERT_GE(o.point, 0);
    ASSERT_LT(o.point, n_points);
    ++seen[o.point];
    if (first[o.point] < 0) first[o.point] = o.pose;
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

// Measured points may be pushed into a barren gap by depth noise along grazing rays; the checks
// compare the gap's interior (kBarrenMargin from its ends) with kBarrenWindow windows beside it.
constexpr double kBarrenMargin = 0.4, kBarrenWindow = 1.0;

/// Each barren stretch is at least 1.4 m long, has no true surface point, and its interior holds
/// under a quarter of the measured density beside it (where there are more than 40 points).
inline void ExpectBarrenStretchesHaveNoPoints(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
  constexpr double kMargin = kBarrenMargin, kWindow = kBarrenWindow;
  for (const WallPatch& b : w.barren) {
    const WallSegment& wall = w.truth.walls[b.wall];
    ASSERT_GE(b.t1 - b.t0, 1.4) << "wall " << b.wall;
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

/// Both ends of a patch on `wall` (t0, t1 along it) lie at least min_distance from every turn.
inline void ExpectPatchEndsAwayFromTurns(const SyntheticWorld& w, const WallPatch& patch,
                                         double min_distance, const char* what) {
  SCOPED_TRACE(WorldTrace(w));
  const WallSegment& wall = w.truth.walls[patch.wall];
  for (const double t : {patch.t0, patch.t1})
    EXPECT_GE(DistanceToNearestTurn(w, wall.a + t * wall.Direction()), min_distance)
        << what << " wall " << patch.wall;
}

/// Textured patches hold more than 2.5 x the base wall density of 30 / m^2.
inline void ExpectTexturedPatchesDenser(const SyntheticWorld& w) {
  SCOPED_TRACE(WorldTrace(w));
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

/// Points per square metre of wall, from true positions, split by distance to the nearest turn
/// (within 1.2 m: corner; beyond 2.4 m: straight), outside barren and textured patches: corners
/// have more than min_corner points, straights more than min_straight; corners are under 0.6 x as
/// dense and over 1.5 x as wrong on average.
inline void ExpectCornersHaveFewerAndWorsePoints(const SyntheticWorld& w, int min_corner,
                                                 int min_straight) {
  SCOPED_TRACE(WorldTrace(w));
  constexpr double kZone = 1.2;
  const int n_walls = static_cast<int>(w.truth.walls.size());
  // Wall area in each zone (outside barren and textured patches), by 1 cm x 5 cm cells.
  double area_corner = 0, area_straight = 0;
  for (int i = 0; i < n_walls; ++i) {
    const WallSegment& wall = w.truth.walls[i];
    for (double t = 0.005; t < wall.Length(); t += 0.01) {
      const double d = DistanceToNearestTurn(w, wall.a + t * wall.Direction());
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
    for (int i = 0; i < n_walls && wall < 0; ++i) {
      WallCoordinates(w.truth.walls[i], p, &t, &s);
      if (std::abs(s) < 1e-9 && t >= 0 && t <= w.truth.walls[i].Length()) wall = i;
    }
    ASSERT_GE(wall, 0) << "point " << k;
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
  ASSERT_GT(n_corner, min_corner);
  ASSERT_GT(n_straight, min_straight);
  const double density_corner = n_corner / area_corner,
               density_straight = n_straight / area_straight;
  EXPECT_LT(density_corner, 0.6 * density_straight)
      << density_corner << " vs " << density_straight << " points/m^2";
  EXPECT_GT(err_corner / n_corner, 1.5 * err_straight / n_straight);
}

/// The truth survives JSON exactly (read back from `source` into *back): name, floor, ceiling,
/// obstacles, walls, bounds, and the JSON text itself.
inline void ExpectGroundTruthJsonRoundTrip(const GroundTruth& t, const std::string& source,
                                           GroundTruth* back_out) {
  SCOPED_TRACE("world " + t.name);
  const std::string text = GroundTruthToJson(t);
  GroundTruth& back = *back_out;
  back = GroundTruthFromJson(text, source);
  EXPECT_EQ(back.name, t.name);
  EXPECT_EQ(back.floor_z, t.floor_z);
  EXPECT_EQ(back.ceiling_z, t.ceiling_z);
  ASSERT_EQ(back.outer_boundaries.size(), t.outer_boundaries.size());
  ASSERT_EQ(back.obstacles.size(), t.obstacles.size());
  for (size_t i = 0; i < t.obstacles.size(); ++i) EXPECT_EQ(back.obstacles[i], t.obstacles[i]);
  ASSERT_EQ(back.walls.size(), t.walls.size());
  for (size_t i = 0; i < t.walls.size(); ++i) {
    EXPECT_EQ(back.walls[i].a, t.walls[i].a) << "wall " << i;
    EXPECT_EQ(back.walls[i].b, t.walls[i].b) << "wall " << i;
    EXPECT_EQ(back.walls[i].area, t.walls[i].area) << "wall " << i;
    EXPECT_EQ(back.walls[i].outer, t.walls[i].outer) << "wall " << i;
    EXPECT_EQ(back.walls[i].band_depth, t.walls[i].band_depth) << "wall " << i;
  }
  EXPECT_TRUE(back.bounds.min() == t.bounds.min() && back.bounds.max() == t.bounds.max());
  EXPECT_EQ(back.map_from_world.matrix(), t.map_from_world.matrix());
  EXPECT_EQ(GroundTruthToJson(back), text);
}

}  // namespace navspace::test
