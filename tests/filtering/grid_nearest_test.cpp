// The statistical filter's grid search: every list it settles is the brute force's to the bit,
// on surfaces (where it settles nearly everything), dense clumps (left to the kd-tree), sparse
// halos (settled from the wider block or left), ties, flat and line-like clouds, clouds whose
// cell is held by the key's range, far from the origin, and squares near float's ends; and in
// the filter every point's list, the grid's or the kd-tree's, is the brute force's (as the
// kd-tree's alone was: sor_reference_test.cpp), so it keeps the points it kept without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "core/kdtree_internal.h"
#include "filtering/filters_internal.h"
#include "filtering/grid_nearest_internal.h"
#include "navspace/io/map_reader.h"
#include "navspace/world/synthetic_world.h"
#include "corridor_scene.h"
#include "test_util.h"

namespace navspace {
namespace {

using Cloud = std::vector<Eigen::Vector3f>;

Cloud ToCloud(const Points& points) {
  const Vec3 origin = internal::StatisticalOrigin(points);
  Cloud cloud;
  for (const Vec3& p : points) cloud.push_back((p - origin).cast<float>());
  return cloud;
}

// The width smallest squared distances of point i, by brute force in the tree's arithmetic.
std::vector<float> BruteForce(const Cloud& cloud, size_t i, size_t width) {
  std::vector<float> all(cloud.size());
  for (size_t j = 0; j < cloud.size(); ++j) {
    all[j] = internal::TreeSquaredDistance(cloud[i], cloud[j]);
  }
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(width), all.end());
  all.resize(width);
  return all;
}

struct Outcome {
  internal::GridNearestReport report;
  size_t wrong = 0;  // settled lists that differ from the brute force's
};

Outcome Check(const Cloud& cloud, size_t width, int threads = 2) {
  Outcome out;
  std::vector<float> nearest(cloud.size() * width, -1.0f);
  std::vector<char> settled(cloud.size(), 0);
  out.report = internal::GridNearest(cloud, width, threads, nearest.data(), &settled);
  size_t count = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float* got = &nearest[i * width];
    if (!settled[i]) {
      // Left as it was.
      EXPECT_TRUE(std::all_of(got, got + width, [](float v) { return v == -1.0f; })) << i;
      continue;
    }
    ++count;
    const std::vector<float> want = BruteForce(cloud, i, width);
    out.wrong += !std::equal(want.begin(), want.end(), got);
  }
  EXPECT_EQ(count, out.report.settled);
  EXPECT_EQ(out.report.settled + out.report.left, cloud.size());
  return out;
}

TEST(GridNearest, SettlesNearlyEveryPointOfASurfaceExactly) {
  const Cloud cloud = ToCloud(test::MakeCorridor(7, 9000, 10.0).points);
  for (const int threads : {1, 2, 3}) {
    const Outcome o = Check(cloud, 21, threads);
    EXPECT_EQ(o.wrong, 0u) << threads << " threads";
    EXPECT_GT(o.report.settled, cloud.size() * 95 / 100) << threads << " threads";
    EXPECT_GT(o.report.cell, 0.0);
  }
}

// A surface, a dense clump (its blocks hold thousands: left to the kd-tree), a sparse halo
// (blocks with fewer than width points: the wider block or the tree) and 300 duplicates.
TEST(GridNearest, ClumpsAndHalosAreLeftOrSettledExactly) {
  Points pts = test::MakeCorridor(11, 6000, 8.0).points;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 3000; ++i)
    pts.emplace_back(2 + 0.01 * g(rng), 0.01 * g(rng), 1 + 0.01 * g(rng));
  for (int i = 0; i < 400; ++i) pts.emplace_back(3 * g(rng), 3 * g(rng), 3 * g(rng));
  for (int i = 0; i < 300; ++i) pts.push_back(pts[static_cast<size_t>(7 * i)]);
  const Cloud cloud = ToCloud(pts);
  for (const size_t width : {2u, 9u, 21u, 51u}) {
    const Outcome o = Check(cloud, width);
    EXPECT_EQ(o.wrong, 0u) << "width " << width;
    EXPECT_GT(o.report.settled, 0u) << "width " << width;
    EXPECT_GE(o.report.left, 3000u) << "width " << width << ": the clump goes to the kd-tree";
  }
}

// Flat (no extent across), on one line, a lattice of ties, one point repeated, and two clusters
// so far apart that the cell is held at the key's smallest.
TEST(GridNearest, DegenerateCloudsAreExact) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points flat, line, lattice, apart;
  for (int i = 0; i < 3000; ++i) {
    flat.emplace_back(5 * u(rng), 5 * u(rng), 0.0);
    line.emplace_back(20 * u(rng), 0.5, -0.25);
  }
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 20; ++y)
      for (int z = 0; z < 5; ++z) lattice.emplace_back(0.1 * x, 0.1 * y, 0.1 * z);
  // Two tight clusters 1e5 apart: the cell from the points' distances would be finer than the
  // key allows, and is held at the widest extent over 2^20 - 4.
  for (int i = 0; i < 400; ++i) {
    apart.emplace_back(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));
    apart.emplace_back(1e5 + 1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));
  }
  struct Case {
    const char* name;
    const Points* points;
  };
  for (const Case& c : {Case{"flat", &flat}, Case{"line", &line}, Case{"lattice", &lattice},
                        Case{"far apart", &apart}}) {
    const Outcome o = Check(ToCloud(*c.points), 21);
    EXPECT_EQ(o.wrong, 0u) << c.name;
    EXPECT_GT(o.report.settled, c.points->size() / 2) << c.name;
  }
  {
    const Cloud cloud = ToCloud(apart);
    float lo = cloud[0].x(), hi = lo;
    for (const Eigen::Vector3f& p : cloud) {
      lo = std::min(lo, p.x());
      hi = std::max(hi, p.x());
    }
    const double smallest = (static_cast<double>(hi) - lo) / ((1 << 20) - 4);
    EXPECT_NEAR(Check(cloud, 21).report.cell, smallest, 1e-9 * smallest);
  }
  // Raw float coordinates far from the origin (not centred first: coarse floats, large cell
  // coordinates relative to the cell).
  Cloud offset;
  for (const Vec3& p : flat) offset.push_back((p + Vec3(1e5, -3e4, 2e3)).cast<float>());
  const Outcome far = Check(offset, 21);
  EXPECT_EQ(far.wrong, 0u);
  EXPECT_GT(far.report.settled, 0u);
  // Squares near float's ends: overflowing to infinity (points 1e19 apart) and subnormal (a
  // cloud 1e-20 across). Sorted without buckets, settled only where exact.
  Cloud huge, tiny;
  for (int i = 0; i < 120; ++i) {
    huge.emplace_back(2e19 * u(rng), 2e19 * u(rng), 2e19 * u(rng));
    tiny.emplace_back(1e-20 * u(rng), 1e-20 * u(rng), 1e-20 * u(rng));
  }
  for (const Cloud* c : {&huge, &tiny}) {
    const Outcome o = Check(*c, 21);
    EXPECT_EQ(o.wrong, 0u) << (c == &huge ? "huge" : "tiny");
    EXPECT_GT(o.report.settled, c->size() / 2) << (c == &huge ? "huge" : "tiny");
  }
  // One point repeated: no extent, no grid.
  const Outcome same = Check(ToCloud(Points(500, Vec3(1, 2, 3))), 21);
  EXPECT_EQ(same.report.settled, 0u);
  EXPECT_EQ(same.report.cell, 0.0);
  // A coordinate that is not finite has no cell: every point is left to the kd-tree.
  Cloud with_nan = ToCloud(flat);
  with_nan[17].y() = std::numeric_limits<float>::quiet_NaN();
  const Outcome nan = Check(with_nan, 21);
  EXPECT_EQ(nan.report.settled, 0u);
  EXPECT_EQ(nan.report.left, with_nan.size());
  // Fewer than twice width points, width 0, and lists wider than a 27-cell block may hold: no
  // grid.
  const Outcome small = Check(ToCloud(Points(flat.begin(), flat.begin() + 30)), 21);
  EXPECT_EQ(small.report.settled, 0u);
  EXPECT_EQ(small.report.cell, 0.0);
  std::vector<char> settled(flat.size(), 0);
  const internal::GridNearestReport none =
      internal::GridNearest(ToCloud(flat), 0, 2, nullptr, &settled);
  EXPECT_EQ(none.settled, 0u);
  EXPECT_EQ(none.left, flat.size());
  EXPECT_EQ(Check(ToCloud(flat), 801).report.cell, 0.0);
  EXPECT_GT(Check(ToCloud(flat), 100).report.settled, 0u);
}

// The filter with the grid: every point's list the brute force's (the grid's and the kd-tree's
// alike), and the points kept the same on any number of threads.
void ExpectFilterExact(const std::string& name, const Points& points) {
  const Outcome o = Check(ToCloud(points), 21);
  EXPECT_EQ(o.wrong, 0u) << name;
  EXPECT_GT(o.report.settled, points.size() / 2) << name;
  internal::StatisticalState state;
  const std::vector<int> kept = internal::StatisticalOutlierRemoval(points, 20, 1.0, 2, &state);
  EXPECT_EQ(state.grid_settled, o.report.settled) << name;
  const Cloud cloud = ToCloud(points);
  size_t differ = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const std::vector<float> want = BruteForce(cloud, i, 21);
    differ += !std::equal(want.begin(), want.end(), &state.nearest[i * 21]);
  }
  EXPECT_EQ(differ, 0u) << name;
  EXPECT_EQ(kept, StatisticalOutlierRemoval(points, 20, 1.0, 1)) << name << ": 1 thread";
}

TEST(GridNearest, FilterOnTheBuiltInWorldAndACorridorEqualsTheBruteForce) {
  ExpectFilterExact("built-in world", MakeBuiltInWorld("square_loop", 1).map.points);
  ExpectFilterExact("corridor", test::MakeCorridor(3, 16000, 16.0).points);
}

// ORB-SLAM2's map is noisy in three dimensions, with dense clumps: part of it goes to the tree.
TEST(GridNearest, FilterOnOrbSlam2EqualsTheBruteForce) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  ExpectFilterExact(
      "ORB-SLAM2",
      ReadMapPoints(data + "/orbslam2_mono_keyframes_mappoints/MapPointsInKeyFrames.txt").points);
}

}  // namespace
}  // namespace navspace
