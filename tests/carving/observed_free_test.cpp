#include "navspace/carving/observed_free.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "navspace/pipeline/build.h"
#include "navspace/core/error.h"
#include "navspace/structure/body_frame.h"
#include "navspace/world/synthetic_world.h"
#include "carving/observed_free_internal.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

std::vector<int> All(const Points& p) {
  std::vector<int> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  return idx;
}

//  y = +1  . . . . . . . . . . . . . wall (seen)
//          o-----------------------> path along x, camera looking +y and -y alternately
//  y = -1  . . . . .         . . . . wall with a gap for x in [4, 6]: nothing seen there
struct Corridor {
  MapPoints map;
  Trajectory trajectory;
  VerticalEstimate vertical;
};

Corridor MakeCorridor() {
  Corridor c;
  for (int i = 0; i <= 50; ++i) {
    Pose p;
    p.position = Vec3(0.2 * i, 0.0, 1.0);
    c.trajectory.push_back(p);
  }
  for (int k = 0; k <= 100; ++k) {
    const double x = 0.1 * k;
    for (double z = 0.2; z < 2.0; z += 0.3) {
      const int pose = std::min(50, static_cast<int>(std::lround(x / 0.2)));
      c.map.points.emplace_back(x, 1.0, z);
      c.map.observations.push_back({pose, static_cast<int>(c.map.points.size()) - 1});
      if (x < 4.0 || x > 6.0) {
        c.map.points.emplace_back(x, -1.0, z);
        c.map.observations.push_back({pose, static_cast<int>(c.map.points.size()) - 1});
      }
    }
  }
  c.vertical.up = Vec3::UnitZ();
  c.vertical.floor_height = 0.0;
  c.vertical.ceiling_height = 2.0;
  return c;
}

TEST(ObservedFree, RaysCarveTheCorridorAndNothingBehindWalls) {
  const Corridor c = MakeCorridor();
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  o.swept_radius = 0.2;
  ObservedFreeReport rep;
  const ObservedFreeMap m =
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, &rep);
  EXPECT_GT(rep.rays, 0);
  EXPECT_EQ(rep.inferred_observations, 0);
  // Along the path and half way to the seen walls: free.
  for (double x = 0.5; x < 9.5; x += 0.5) {
    EXPECT_TRUE(m.IsFree(Vec3(x, 0.0, 1.0))) << x;
    EXPECT_TRUE(m.IsFree(Vec3(x, 0.5, 1.0))) << x;
  }
  // Behind the walls: unknown. Through the gap (nothing seen there): unknown beyond the path.
  for (double x = 0.5; x < 9.5; x += 0.5) {
    EXPECT_FALSE(m.IsFree(Vec3(x, 1.5, 1.0))) << x;
    EXPECT_FALSE(m.IsFree(Vec3(x, -1.5, 1.0))) << x;
  }
  EXPECT_FALSE(m.IsFree(Vec3(5.0, -0.7, 1.0)));
  EXPECT_TRUE(m.IsFree(Vec3(2.0, -0.7, 1.0)));
  // The frontier borders the free columns with walls from floor to ceiling.
  const Segments frontier = m.FrontierWalls();
  EXPECT_FALSE(frontier.empty());
  for (const Segment& g : frontier) {
    // On the edge of an unknown column (or at its centre): some point right beside it is unknown.
    bool touches_unknown = false;
    for (const Vec3& d : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0),
                          Vec3(1, 1, 0), Vec3(1, -1, 0), Vec3(-1, 1, 0), Vec3(-1, -1, 0)}) {
      touches_unknown |= !m.IsFree(g.a + 1e-6 * d);
    }
    EXPECT_TRUE(touches_unknown) << g.a.transpose();
    // Vertical, floor to ceiling.
    EXPECT_NEAR(g.a.x(), g.b.x(), 1e-12);
    EXPECT_NEAR(g.a.y(), g.b.y(), 1e-12);
    EXPECT_NEAR(g.a.z(), c.vertical.floor_height, 1e-9);
    EXPECT_NEAR(g.b.z(), c.vertical.ceiling_height, 1e-9);
  }
  EXPECT_NEAR(rep.free_area, rep.free_columns * 0.04, 1e-12);
}

// A point in front of another blocks the farther point's ray: that ray is not trusted.
TEST(ObservedFree, BlockedRaysAreNotTrusted) {
  MapPoints map;
  Trajectory t(2);
  t[1].position = Vec3(0.1, 0, 0);
  map.points = {Vec3(0, 2.0, 0.5), Vec3(0, 4.0, 1.0)};  // in line with the first camera
  map.observations = {{0, 0}, {0, 1}};
  VerticalEstimate v;
  v.floor_height = 0.0;
  v.ceiling_height = 2.0;
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  o.max_range = 10.0;
  ObservedFreeReport rep;
  const ObservedFreeMap m = BuildObservedFree(map, {0, 1}, t, v, {1.0, 1.0}, o, &rep);
  EXPECT_EQ(rep.rays, 2);
  EXPECT_EQ(rep.rays_blocked, 1);
  EXPECT_TRUE(m.IsFree(Vec3(0.0, 1.0, 0.25)));
  EXPECT_FALSE(m.IsFree(Vec3(0.0, 3.0, 0.75)));  // only the blocked ray crossed it
}

// Without observations, viewers are inferred by geometry and carve much the same space.
TEST(ObservedFree, InferredViewersWhenTheInputHasNone) {
  Corridor c = MakeCorridor();
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  ObservedFreeReport with, without;
  BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, &with);
  c.map.observations.clear();
  const ObservedFreeMap m = BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical,
                                              {1.0, 1.0}, o, &without);
  EXPECT_GT(without.inferred_observations, 0);
  EXPECT_EQ(without.points_with_inferred_viewers, static_cast<int>(c.map.points.size()));
  EXPECT_LE(without.inferred_observations,
            o.max_inferred_viewers * static_cast<int>(c.map.points.size()));
  EXPECT_GT(without.free_columns, 0.8 * with.free_columns);
  EXPECT_FALSE(m.IsFree(Vec3(5.0, 1.5, 1.0)));
  EXPECT_TRUE(m.IsFree(Vec3(5.0, 0.6, 1.0)));
}

// 51 poses along x from 0 to 10 at height 1, without orientations; floor 0, ceiling 2; 0.2 cells
// and rays of at most 4.
Trajectory StraightDrive() {
  Trajectory t;
  for (int i = 0; i <= 50; ++i) {
    Pose p;
    p.position = Vec3(0.2 * i, 0.0, 1.0);
    t.push_back(p);
  }
  return t;
}

VerticalEstimate FloorAndCeiling() {
  VerticalEstimate v;
  v.floor_height = 0.0;
  v.ceiling_height = 2.0;
  return v;
}

ObservedFreeOptions ShortRange() {
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  o.max_range = 4.0;
  return o;
}

// A camera looking straight down the corridor has the wall point beside it at 90 degrees: out
// of view. Poses further back see it: viewers are searched over the whole path, by geometry.
//
//   wall  . . . . . . . x . . . . . .      y = 1
//         o---o---o---o---o---o--->        cameras looking +x
TEST(ObservedFree, ViewersComeFromWhereverThePointIsInView) {
  MapPoints map;
  map.points = {Vec3(5.0, 1.0, 1.0)};
  Trajectory t = StraightDrive();
  for (Pose& p : t) {
    // Camera z along +x, x right (-y), y down (-z).
    p.orientation = Eigen::Quaterniond(RobotFromCamera());
    p.has_orientation = true;
  }
  const VerticalEstimate v = FloorAndCeiling();
  ObservedFreeOptions o = ShortRange();
  o.min_points_per_column = 1;
  o.max_inferred_viewers = 8;
  ObservedFreeReport rep;
  const ObservedFreeMap m = BuildObservedFree(map, {0}, t, v, {1.0, 1.0}, o, &rep);
  EXPECT_EQ(rep.points_with_inferred_viewers, 1);
  EXPECT_EQ(rep.inferred_observations, 8);
  EXPECT_TRUE(m.IsFree(Vec3(4.5, 0.7, 1.0)));  // crossed by rays from behind
  // Only poses that have it within 45 degrees of their axis: at least 1 m back, none ahead.
  o.max_inferred_viewers = 64;
  BuildObservedFree(map, {0}, t, v, {1.0, 1.0}, o, &rep);
  const int in_view = rep.inferred_observations;
  EXPECT_GT(in_view, 10);
  o.field_of_view_deg = 30.0;
  BuildObservedFree(map, {0}, t, v, {1.0, 1.0}, o, &rep);
  EXPECT_LT(rep.inferred_observations, in_view);
  EXPECT_GT(rep.inferred_observations, 0);
  o.max_inferred_viewers = 1;  // the one in the middle of where it is in view
  BuildObservedFree(map, {0}, t, v, {1.0, 1.0}, o, &rep);
  EXPECT_EQ(rep.inferred_observations, 1);
  EXPECT_EQ(rep.rays, 1);
}

// The same drive sampled every 0.05, 0.2 or 0.8 along the path carves the same columns to within
// a few per cent: candidate viewpoints come every cell of path length, not per pose.
TEST(ObservedFree, CarveDoesNotDependOnPoseDensity) {
  Corridor c = MakeCorridor();
  c.map.observations.clear();
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  std::vector<int> free;
  for (double step : {0.05, 0.2, 0.8}) {
    Trajectory t;
    for (double x = 0.0; x <= 10.0 + 1e-9; x += step) {
      Pose p;
      p.position = Vec3(x, 0.0, 1.0);
      t.push_back(p);
    }
    ObservedFreeReport rep;
    BuildObservedFree(c.map, All(c.map.points), t, c.vertical, {1.0, 1.0}, o, &rep);
    EXPECT_NEAR(rep.candidate_viewers, 51, 2) << step;
    free.push_back(rep.free_columns);
  }
  EXPECT_NEAR(free[0], free[1], 0.03 * free[1]);
  EXPECT_NEAR(free[2], free[1], 0.03 * free[1]);
}

// Two far outliers behind a stretch of wall without features: the pose in front of the gap sees
// them through it, every other pose's ray crosses the wall's points. Their rays are distrusted,
// so the space behind the wall stays unknown; trusting every unblocked ray would carve it.
//
//              o o             outliers at y = 2.5
//  y = 1 . . . . .   . . . . . wall, no features for x in [4.6, 5.4]
//        ------------------->  path
TEST(ObservedFree, PointsSeenOnlyThroughAGapAreDistrusted) {
  MapPoints map;
  for (double x = 0.0; x <= 10.0 + 1e-9; x += 0.1) {
    if (x > 4.6 && x < 5.4) continue;
    for (double z = 0.1; z < 2.0; z += 0.2) map.points.emplace_back(x, 1.0, z);
  }
  map.points.emplace_back(4.95, 2.5, 1.0);
  map.points.emplace_back(5.05, 2.5, 1.1);
  const Trajectory t = StraightDrive();
  const VerticalEstimate v = FloorAndCeiling();
  ObservedFreeOptions o = ShortRange();
  o.max_inferred_viewers = 64;  // every viewpoint in range: several see through the gap
  ObservedFreeReport rep;
  const ObservedFreeMap m = BuildObservedFree(map, All(map.points), t, v, {1.0, 1.0}, o, &rep);
  EXPECT_GE(rep.distrusted_points, 2);
  // Columns seen free behind the wall, between it and the outliers.
  auto behind = [](const ObservedFreeMap& f) {
    int n = 0;
    for (double x = 4.6; x <= 5.4; x += 0.05) {
      for (double y = 1.3; y <= 2.3; y += 0.05) n += f.IsFree(Vec3(x, y, 1.0));
    }
    return n;
  };
  EXPECT_EQ(behind(m), 0);
  o.max_blocked_share = 1.0;
  const ObservedFreeMap trusting =
      BuildObservedFree(map, All(map.points), t, v, {1.0, 1.0}, o, &rep);
  EXPECT_GT(behind(trusting), 0);
}

TEST(ObservedFree, SameColumnsForAnyThreadCount) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  MapPoints map = w.map;
  map.observations.clear();
  const MapScale scale = EstimateScale(map.points, w.trajectory);
  const VerticalEstimate v = EstimateVertical(map.points, w.trajectory, scale);
  ObservedFreeOptions o;
  o.num_threads = 1;
  const ObservedFreeMap one = BuildObservedFree(map, All(map.points), w.trajectory, v, scale, o);
  o.num_threads = 3;
  const ObservedFreeMap three = BuildObservedFree(map, All(map.points), w.trajectory, v, scale, o);
  EXPECT_GT(one.free_columns(), 1000);
  EXPECT_EQ(one.free_list(), three.free_list());
}

// A live map's carve, the state of the last carve passed on, equals a fresh carve at every step:
// the map growing keyframe by keyframe (new points, new observations of old points), the kept
// points thinned (cells freed: rays they blocked pass), a pose moved and a point moved (their
// points' rays traced again). Points whose rays cannot have changed are taken from the state.
TEST(ObservedFree, CarveStateEqualsAFreshCarve) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  const MapScale scale = EstimateScale(w.map.points, w.trajectory);
  const VerticalEstimate v = EstimateVertical(w.map.points, w.trajectory, scale);
  ObservedFreeOptions o;
  o.num_threads = 2;
  MapPoints map;
  Points all_points = w.map.points;
  std::vector<Observation> observations = w.map.observations;
  internal::CarveState state;
  bool have_state = false;
  int steps_reusing = 0;
  auto step = [&](int poses, const Trajectory& full, int thin, const char* what) {
    SCOPED_TRACE(std::string(what) + ", " + std::to_string(poses) + " poses");
    const Trajectory traj(full.begin(), full.begin() + poses);
    // The points up to the last one these poses see: the map grows as a live one does.
    map.observations.clear();
    int last = -1;
    for (const Observation& ob : observations) {
      if (ob.pose < poses) last = std::max(last, ob.point);
    }
    map.points.assign(all_points.begin(), all_points.begin() + (last + 1));
    std::vector<char> seen(map.points.size(), 0);
    for (const Observation& ob : observations) {
      if (ob.pose < poses) {
        map.observations.push_back(ob);
        seen[ob.point] = 1;
      }
    }
    std::vector<int> kept;
    for (int i = 0; i < static_cast<int>(map.points.size()); ++i) {
      if (seen[i] && (thin == 0 || i % thin != 0)) kept.push_back(i);
    }
    ObservedFreeReport fresh_report, live_report;
    const ObservedFreeMap fresh = BuildObservedFree(map, kept, traj, v, scale, o, &fresh_report);
    internal::CarveState next;
    const ObservedFreeMap live = internal::BuildObservedFree(
        map, kept, traj, v, scale, o, &live_report, have_state ? &state : nullptr, &next);
    EXPECT_GT(fresh.free_columns(), 0);
    EXPECT_EQ(live.free_list(), fresh.free_list());
    const Segments live_walls = live.FrontierWalls(), fresh_walls = fresh.FrontierWalls();
    EXPECT_EQ(live_walls.size(), fresh_walls.size());
    for (size_t i = 0; i < std::min(live_walls.size(), fresh_walls.size()); ++i) {
      if (live_walls[i].a != fresh_walls[i].a || live_walls[i].b != fresh_walls[i].b) {
        ADD_FAILURE() << "frontier wall " << i << " differs";
        break;
      }
    }
    EXPECT_EQ(live_report.rays, fresh_report.rays);
    EXPECT_EQ(live_report.rays_blocked, fresh_report.rays_blocked);
    EXPECT_EQ(live_report.rays_too_short, fresh_report.rays_too_short);
    EXPECT_EQ(next.reused + next.traced, static_cast<int>(kept.size()));
    steps_reusing += next.reused > 0;
    const int reused = next.reused;
    state = std::move(next);
    have_state = true;
    return reused;
  };
  const Trajectory& traj = w.trajectory;
  const int n = static_cast<int>(traj.size());
  EXPECT_EQ(step(40, traj, 0, "start"), 0);
  for (int poses = 41; poses < 60; ++poses) step(poses, traj, 0, "growing");
  EXPECT_GE(steps_reusing, 18);
  const int thinned = step(60, traj, 7, "thinned");  // every 7th point dropped
  EXPECT_GT(thinned, 0);
  EXPECT_GT(step(61, traj, 0, "all again"), 0);  // the dropped cells occupied again
  const int all = step(61, traj, 0, "unchanged");
  EXPECT_EQ(all, static_cast<int>(state.entries.size()));  // nothing traced
  Trajectory moved = traj;
  moved[30].position += Vec3(0.01, -0.02, 0.0);
  const int after_move = step(61, moved, 0, "pose 30 moved");
  EXPECT_GT(after_move, 0);
  EXPECT_LT(after_move, all);  // pose 30's points traced again
  const int point = observations[100].point;
  const Vec3 was = all_points[point];
  all_points[point] += Vec3(0.3, 0.3, 0.0);
  step(61, moved, 0, "a point moved");
  all_points[point] = was;
  observations[500].pose = (observations[500].pose + 30) % 61;  // another viewer, as many
  step(61, moved, 0, "a viewer changed");
  step(n, moved, 0, "every pose");
  // Another frame: nothing is taken from a state of another up, and the carve is the fresh one.
  VerticalEstimate tilted = v;
  tilted.up = Vec3(0.0, 0.01, 1.0).normalized();
  internal::CarveState other;
  const ObservedFreeMap turned = internal::BuildObservedFree(map, All(map.points), moved, tilted,
                                                             scale, o, nullptr, &state, &other);
  EXPECT_EQ(other.reused, 0);
  EXPECT_EQ(turned.free_list(),
            BuildObservedFree(map, All(map.points), moved, tilted, scale, o).free_list());
}

// The part of a clear ray above the ceiling marks nothing, but a point appearing there blocks
// the ray, and then the columns below the ceiling it marked are no longer seen free.
TEST(ObservedFree, CarveStateSeesAPointAppearAboveTheCeiling) {
  MapPoints map;
  Trajectory traj(1);
  traj[0].position = Vec3(0.0, 0.0, 1.0);
  map.points = {Vec3(4.0, 0.05, 3.5)};  // above the ceiling, seen from the pose
  map.observations = {{0, 0}};
  VerticalEstimate v;
  v.up = Vec3::UnitZ();
  v.floor_height = 0.0;
  v.ceiling_height = 2.0;
  MapScale scale;
  ObservedFreeOptions o;
  o.cell_size = 0.1;
  o.min_ray_stop = 0.05;
  o.max_range = 10.0;
  internal::CarveState state;
  const ObservedFreeMap seen =
      internal::BuildObservedFree(map, {0}, traj, v, scale, o, nullptr, nullptr, &state);
  // The ray rises from height 1 to 3.5 over x in [0, 4]: it crosses the ceiling near x = 1.2.
  auto column = [&](const ObservedFreeMap& m, double x) {
    const auto [i, j] = m.ColumnOf(Vec3(x, 0.0125 * x, 1.0));
    return m.state(i, j);
  };
  EXPECT_EQ(column(seen, 0.8), ObservedFreeMap::Column::kFree);
  EXPECT_EQ(column(seen, 2.0), ObservedFreeMap::Column::kUnknown);
  EXPECT_FALSE(state.outside.empty());
  // A point on the ray at x = 3, height 2.875: above the ceiling, and the ray is blocked.
  map.points.push_back(Vec3(3.0, 0.0375, 2.875));
  internal::CarveState next;
  const ObservedFreeMap blocked =
      internal::BuildObservedFree(map, {0, 1}, traj, v, scale, o, nullptr, &state, &next);
  EXPECT_EQ(next.reused, 0);
  EXPECT_EQ(column(blocked, 0.8), ObservedFreeMap::Column::kUnknown);
  EXPECT_EQ(blocked.free_list(), BuildObservedFree(map, {0, 1}, traj, v, scale, o).free_list());
  // And gone again: the blocked ray's cell emptied, the ray is traced and marks again.
  internal::CarveState again;
  const ObservedFreeMap clear =
      internal::BuildObservedFree(map, {0}, traj, v, scale, o, nullptr, &next, &again);
  EXPECT_EQ(again.reused, 0);
  EXPECT_EQ(clear.free_list(), seen.free_list());
}

// The built-in world turned so that y is up: the grid lies across y, and the corridor is seen.
TEST(ObservedFree, WorksWhenUpIsNotZ) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  const Mat3 R = Eigen::AngleAxisd(-90.0 * kDegree, Vec3::UnitX()).toRotationMatrix();  // z -> y
  MapPoints map = w.map;
  for (Vec3& p : map.points) p = R * p;
  Trajectory traj = w.trajectory;
  for (Pose& p : traj) {
    p.position = R * p.position;
    p.orientation = Eigen::Quaterniond(R) * p.orientation;
  }
  const MapScale scale = EstimateScale(map.points, traj);
  const VerticalEstimate v = EstimateVertical(map.points, traj, scale);
  ObservedFreeReport rep;
  const ObservedFreeMap m = BuildObservedFree(map, All(map.points), traj, v, scale, {}, &rep);
  // Most of the true corridor floor area (about 57 m^2) is seen free; the inner block is not.
  EXPECT_GT(rep.free_area, 30.0);
  EXPECT_FALSE(m.IsFree(R * Vec3(5.0, 5.0, 1.0)));
  int corridor_hits = 0, samples = 0;
  for (double s = 0.5; s < 9.5; s += 0.25) {
    ++samples;
    corridor_hits += m.IsFree(R * Vec3(s, 0.8, 1.0));  // the south corridor's centre line
  }
  EXPECT_GT(corridor_hits, samples * 9 / 10);
}

TEST(ObservedFree, BadObservationsAreErrors) {
  Corridor c = MakeCorridor();
  c.map.observations.push_back({99, 0});
  NAVSPACE_EXPECT_THROW_MESSAGE(
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, {}),
      InputError, "names pose 99, but the trajectory has 51 poses");
  c.map.observations.back() = {0, 100000};
  NAVSPACE_EXPECT_THROW_MESSAGE(
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, {}),
      InputError, "names point 100000");
  ObservedFreeOptions o;
  o.relative_depth_noise = 1.5;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "relative_depth_noise");
  for (double fov : {0.0, -10.0, 180.5, std::nan("")}) {
    ObservedFreeOptions f;
    f.field_of_view_deg = fov;
    NAVSPACE_EXPECT_THROW_MESSAGE(f.Validate(), OptionError, "0 < field_of_view_deg <= 180");
  }
  ObservedFreeOptions f;
  f.field_of_view_deg = 180.0;
  EXPECT_NO_THROW(f.Validate());
  f.max_inferred_viewers = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(f.Validate(), OptionError, "1 <= max_inferred_viewers <= 64");
  f = {};
  f.min_points_per_column = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(f.Validate(), OptionError, "min_points_per_column");
  f = {};
  f.max_blocked_share = 1.5;
  NAVSPACE_EXPECT_THROW_MESSAGE(f.Validate(), OptionError, "max_blocked_share");
  f = {};
  f.viewer_spacing = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(f.Validate(), OptionError, "viewer_spacing");
}

// A ray marks exactly the columns its segment crosses, from the camera's cell up to the cell
// holding its end (left out): the cell-by-cell traversal against dense sampling of the segment,
// for rays in every direction (up, down, steep and shallow).
TEST(ObservedFree, RayMarksTheColumnsItsSegmentCrosses) {
  const double cell = 0.2;
  VerticalEstimate v = FloorAndCeiling();
  v.ceiling_height = 3.0;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0), h(0.05, 2.95);
  for (int trial = 0; trial < 40; ++trial) {
    Trajectory t(2);
    t[0].position = Vec3(0.031, 0.017, 1.013);
    // The viewer off the grid's corners (the grid is anchored at the first pose, where a ray
    // through the corner would pick one of the two columns beside it).
    t[1].position = t[0].position + Vec3(0.013, 0.007, 0.011);
    MapPoints map;
    map.points = {test::Draw3(u, u, h, rng)};
    map.observations = {{1, 0}};
    ObservedFreeOptions o;
    o.cell_size = cell;
    o.max_range = 100.0;
    o.swept_radius = 0.0;
    const ObservedFreeMap m = BuildObservedFree(map, {0}, t, v, {1.0, 1.0}, o, nullptr);

    const Vec3 cam = t[1].position, x = map.points[0];
    const double depth = (x - cam).norm();
    const double stop = std::max(o.noise_sigmas * o.relative_depth_noise * depth, cell);
    std::set<std::pair<long, long>> expected = {m.ColumnOf(t[0].position), m.ColumnOf(cam)};
    if (depth > stop) {
      const Vec3 end = cam + (x - cam) * (1.0 - stop / depth);
      auto height_cell = [&](const Vec3& p) { return std::floor((p - t[0].position).z() / cell); };
      for (int k = 0; k < 200000; ++k) {
        const Vec3 p = cam + (end - cam) * (k / 200000.0);
        if (m.ColumnOf(p) == m.ColumnOf(end) && height_cell(p) == height_cell(end)) continue;
        expected.insert(m.ColumnOf(p));
      }
    }
    const std::set<std::pair<long, long>> got(m.free_list().begin(), m.free_list().end());
    EXPECT_EQ(got, expected) << "point " << x.transpose();
  }
}

// Coordinates far beyond any map (1e20, where OctoMap's ray casting crashed): such a ray is not
// cast, and the rest of the map is carved as usual.
TEST(ObservedFree, FarCoordinatesCastNoRay) {
  Corridor c = MakeCorridor();
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  const ObservedFreeMap reference =
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, nullptr);
  c.map.points.emplace_back(1e20, 0.0, 1.0);
  c.map.observations.push_back({0, static_cast<int>(c.map.points.size()) - 1});
  o.max_range = 1e300;
  ObservedFreeReport rep;
  const ObservedFreeMap m =
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, &rep);
  EXPECT_EQ(m.free_columns(), reference.free_columns());
  EXPECT_TRUE(m.IsFree(Vec3(5.0, 0.5, 1.0)));
}

}  // namespace
}  // namespace navspace
