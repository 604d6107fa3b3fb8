#include "navspace/filtering/filters.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "filtering/filters_internal.h"
#include "navspace/core/error.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

//   . . . . . . . . . .    wall at y = 1 (dense)
//   o-------------------->  path along x at y = 0
//            x              a point 0.05 from the path (the robot was there)
//                                         * far outlier, 40 away from everything
struct Scene {
  Points points;
  Trajectory trajectory;
  int near_path = -1;
  int far = -1;
};

// 51 poses along x from 0 to 10.
Trajectory PathAlongX() {
  Trajectory t;
  for (int i = 0; i <= 50; ++i) {
    Pose p;
    p.position = Vec3(0.2 * i, 0.0, 0.0);
    t.push_back(p);
  }
  return t;
}

Scene MakeScene() {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene s;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 r = test::Draw3(u, rng);
    s.points.emplace_back(10.0 * r.x(), 1.0 + 0.01 * r.y(), 2.0 * r.z() - 1.0);
  }
  s.near_path = static_cast<int>(s.points.size());
  s.points.emplace_back(5.0, 0.05, 0.0);
  s.far = static_cast<int>(s.points.size());
  s.points.emplace_back(5.0, 40.0, 30.0);
  s.trajectory = PathAlongX();
  return s;
}

bool Kept(const std::vector<int>& kept, int i) {
  return std::binary_search(kept.begin(), kept.end(), i);
}

TEST(Filters, EachFilterRemovesWhatItShouldAndReportsIt) {
  const Scene s = MakeScene();
  const MapScale scale{1.0, 1.0};
  FilterOptions o;
  o.swept_radius = 0.2;
  o.trajectory_distance = 5.0;
  FilterReport rep;
  const std::vector<int> kept = FilterPoints(s.points, s.trajectory, scale, o, &rep);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_FALSE(Kept(kept, s.near_path));
  EXPECT_FALSE(Kept(kept, s.far));
  EXPECT_EQ(rep.input_points, static_cast<int>(s.points.size()));
  EXPECT_EQ(rep.kept_points, static_cast<int>(kept.size()));
  EXPECT_EQ(rep.input_points, rep.kept_points + rep.removed_statistical + rep.removed_trajectory +
                                  rep.removed_clearance + rep.removed_non_finite);
  EXPECT_GE(rep.removed_clearance + rep.removed_statistical, 1);
  // Wall points stay: almost all of them.
  EXPECT_GT(rep.kept_points, 1900);
}

// The per-point queries run in parallel; the kept points and the counts do not depend on the
// thread count (the trajectory filter removes some here: its distance is below the scene's).
TEST(Filters, SameResultOnAnyNumberOfThreads) {
  const Scene s = MakeScene();
  FilterOptions o;
  o.swept_radius = 0.2;
  o.trajectory_distance = 1.0;
  FilterReport one;
  const std::vector<int> serial = FilterPoints(s.points, s.trajectory, {1.0, 1.0}, o, &one, 1);
  EXPECT_GT(one.removed_trajectory, 0);
  EXPECT_GT(one.removed_clearance + one.removed_statistical, 0);
  for (const int threads : {2, 3, 0}) {
    FilterReport rep;
    EXPECT_EQ(FilterPoints(s.points, s.trajectory, {1.0, 1.0}, o, &rep, threads), serial)
        << threads;
    EXPECT_EQ(rep.removed_statistical, one.removed_statistical);
    EXPECT_EQ(rep.removed_trajectory, one.removed_trajectory);
    EXPECT_EQ(rep.removed_clearance, one.removed_clearance);
  }
}

TEST(Filters, SwitchedOffFiltersRemoveNothing) {
  const Scene s = MakeScene();
  FilterOptions o;
  o.statistical_outlier_removal = false;
  o.trajectory_filter = false;
  o.clearance_filter = false;
  FilterReport rep;
  const std::vector<int> kept = FilterPoints(s.points, s.trajectory, {1.0, 1.0}, o, &rep);
  EXPECT_EQ(kept.size(), s.points.size());
  EXPECT_EQ(rep.removed_statistical + rep.removed_trajectory + rep.removed_clearance, 0);
}

// The trajectory filter alone: a point beyond its distance from the path goes when it is also
// beyond it from the centroid of the points around its nearest path sample. A wall near the path
// (its points within the distance) or beyond it (every point compared with its centroid: many
// samples needed), with 10 or 40 points of noise high above the path (few or many samples).
TEST(Filters, TrajectoryFilterRemovesFarNoiseWithFewOrManySamplesNeeded) {
  for (const double wall_y : {1.0, 3.5}) {
    for (const int noise : {10, 40}) {
      std::mt19937_64 rng(11);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      Points pts;
      for (int i = 0; i < 2000; ++i) {
        const Vec3 r = test::Draw3(u, rng);
        pts.emplace_back(10.0 * r.x(), wall_y + 0.01 * r.y(), 2.0 * r.z() - 1.0);
      }
      for (int i = 0; i < noise; ++i) pts.emplace_back(10.0 * (i + 0.5) / noise, 0.0, 20.0);
      const Trajectory traj = PathAlongX();
      FilterOptions o;
      o.statistical_outlier_removal = false;
      o.clearance_filter = false;
      o.trajectory_distance = 3.0;
      o.swept_radius = 0.2;
      FilterReport rep;
      const std::vector<int> kept = FilterPoints(pts, traj, {1.0, 1.0}, o, &rep);
      EXPECT_EQ(rep.removed_trajectory, noise) << "wall at " << wall_y << ", " << noise;
      ASSERT_EQ(kept.size(), 2000u) << "wall at " << wall_y << ", " << noise;
      EXPECT_EQ(kept.back(), 1999);
    }
  }
}

// The clearance filter alone removes exactly the points within the robot radius of the path.
TEST(Filters, ClearanceFilterMatchesBruteForce) {
  Scene s = MakeScene();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 500; ++i) {
    const Vec3 r = test::Draw3(u, rng);
    s.points.emplace_back(10.0 * (r.x() + 0.5), r.y(), r.z());
  }
  FilterOptions o;
  o.statistical_outlier_removal = false;
  o.trajectory_filter = false;
  o.swept_radius = 0.3;
  const std::vector<int> kept = FilterPoints(s.points, s.trajectory, {1.0, 1.0}, o, nullptr);
  for (int i = 0; i < static_cast<int>(s.points.size()); ++i) {
    const Vec3& p = s.points[i];
    const double d = std::hypot(p.y(), p.z()) * (p.x() >= 0 && p.x() <= 10) +
                     (p.x() < 0 || p.x() > 10) * 1e9;  // the path is the x axis from 0 to 10
    if (std::abs(d - 0.3) < 1e-9) continue;
    EXPECT_EQ(Kept(kept, i), d >= 0.3) << "point " << i << " at distance " << d;
  }
}

TEST(Filters, TinyCloudsAndBadOptions) {
  Trajectory t(2);
  t[1].position = Vec3(1, 0, 0);
  for (size_t n = 1; n <= 3; ++n) {
    Points pts;
    for (size_t i = 0; i < n; ++i) pts.emplace_back(0.5, 2.0 + i, 0.0);
    FilterOptions o;
    o.trajectory_filter = false;
    EXPECT_EQ(FilterPoints(pts, t, {1.0, 1.0}, o, nullptr).size(), n) << n << " points";
  }
  EXPECT_EQ(StatisticalOutlierRemoval({Vec3(1, 2, 3)}, 20, 1.0).size(), 1u);
  NAVSPACE_EXPECT_THROW_MESSAGE(FilterPoints({Vec3::Zero()}, {}, {1.0, 1.0}, {}, nullptr),
                                InputError, "no poses");
  FilterOptions bad;
  bad.sor_mean_k = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate(), OptionError, "filters.sor_mean_k = 0");
  bad = FilterOptions();
  bad.swept_radius = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(bad.Validate(), OptionError, "swept_radius");
}

// One point far from the rest inflates the deviation of the mean neighbour distances so much
// that PCL's statistic alone keeps every other outlier (1 point removed instead of 150 on the
// demo map): the gross outlier is removed and left out of the statistic, and the rest is judged
// as without it.
TEST(Filters, OneFarPointDoesNotSwitchTheStatisticalFilterOff) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng) * 5, u(rng) * 5, 0.02 * g(rng));  // a wall
  for (int i = 0; i < 100; ++i) pts.emplace_back(u(rng) * 5, u(rng) * 5, 1.0 + u(rng));    // noise
  const std::vector<int> clean = StatisticalOutlierRemoval(pts, 20, 1.0);
  ASSERT_GT(pts.size() - clean.size(), 50u);  // the noise is judged
  for (const double far : {30.0, 1e3, 1e9}) {
    SCOPED_TRACE(far);
    Points with = pts;
    with.emplace_back(far, 0.0, 0.0);
    const std::vector<int> kept = StatisticalOutlierRemoval(with, 20, 1.0);
    EXPECT_EQ(kept, clean);  // the same points kept, the far one (index 3100) not among them
  }
}

// A live map's statistical filter brings its neighbours up to date as points arrive: after each
// chunk (one point to a few hundred, past the size where it searches afresh) the same kept points,
// neighbour distances and mean distances as a fresh pass; duplicates, a far map, and a shift of
// the median that moves the origin included.
TEST(Filters, StatisticalFilterGrownEqualsAFreshPass) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const double offset : {0.0, 1e6}) {
    Points all;
    for (int i = 0; i < 2500; ++i) {
      Vec3 p = test::Draw3(g, rng) + Vec3::Constant(offset);
      if (i % 97 == 0) p *= 25.0;                       // outliers, some gross
      if (i % 50 == 1 && !all.empty()) p = all.back();  // duplicates
      if (i > 1800) p += Vec3(6.0, 0.0, 0.0);           // the median moves: a new origin
      all.push_back(p);
    }
    internal::StatisticalState state;
    Points grown;
    size_t at = 0;
    int chunks = 0, grew = 0;
    for (const size_t chunk : {30, 1, 1, 7, 40, 300, 3, 120, 1000, 5, 993}) {
      if (at >= all.size()) break;
      const size_t end = std::min(all.size(), at + chunk);
      grown.insert(grown.end(), all.begin() + at, all.begin() + end);
      at = end;
      SCOPED_TRACE(::testing::Message()
                   << "offset " << offset << ", " << grown.size() << " points");
      const std::vector<int> live = internal::StatisticalOutlierRemoval(grown, 20, 1.0, 2, &state);
      internal::StatisticalState fresh;
      EXPECT_EQ(live, internal::StatisticalOutlierRemoval(grown, 20, 1.0, 1, &fresh));
      EXPECT_EQ(live, StatisticalOutlierRemoval(grown, 20, 1.0));
      EXPECT_EQ(state.origin, fresh.origin);
      EXPECT_EQ(state.nearest, fresh.nearest);
      EXPECT_EQ(state.distance, fresh.distance);
      ++chunks;
      grew += state.grown;
    }
    EXPECT_GE(chunks, 10);
    EXPECT_GE(grew, 5);  // brought up to date, not searched afresh, in most chunks
  }
  // The origin is the median rounded to a power of two below a quarter of the widest
  // interquartile range: it stays while the median moves a little.
  Points a;
  for (int i = 0; i < 400; ++i) a.push_back(Vec3(0.01 * i, 0.002 * i, 5.0 + 0.001 * i));
  const Vec3 o = internal::StatisticalOrigin(a);
  a.push_back(Vec3(10.0, 10.0, 10.0));
  EXPECT_EQ(internal::StatisticalOrigin(a), o);
  EXPECT_LE((o - Vec3(2.0, 0.4, 5.2)).cwiseAbs().maxCoeff(), 0.5);
}

}  // namespace
}  // namespace navspace
