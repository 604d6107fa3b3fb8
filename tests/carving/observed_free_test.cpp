#include "navspace/carving/observed_free.h"

#include <gtest/gtest.h>

#include <numeric>

#include "navspace/builder.h"
#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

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
  o.robot_radius = 0.2;
  ObservedFreeReport rep;
  const ObservedFreeMap m = BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical,
                                              {1.0, 1.0}, o, &rep);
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

// Without observations, viewers are inferred from the trajectory and carve much the same space.
TEST(ObservedFree, InferredViewersWhenTheInputHasNone) {
  Corridor c = MakeCorridor();
  ObservedFreeOptions o;
  o.cell_size = 0.2;
  ObservedFreeReport with, without;
  BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, &with);
  c.map.observations.clear();
  const ObservedFreeMap m =
      BuildObservedFree(c.map, All(c.map.points), c.trajectory, c.vertical, {1.0, 1.0}, o, &without);
  EXPECT_GT(without.inferred_observations, 0);
  EXPECT_GT(without.free_columns, with.free_columns / 2);
  EXPECT_FALSE(m.IsFree(Vec3(5.0, 1.5, 1.0)));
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
}

}  // namespace
}  // namespace navspace
