#include "navspace/regulation/regulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <random>

#include "core/kdtree_internal.h"
#include "navspace/core/error.h"
#include "planning/planning_fixture.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

Region BoxRegion(const Vec3& lo, const Vec3& hi) {
  Region r;
  r.polytope = Polytope::Box(lo, hi);
  r.seed = 0.5 * (lo + hi);
  r.ellipsoid.d = r.seed;
  r.ellipsoid.C = 0.1 * Mat3::Identity();
  for (int k = 0; k < 8; ++k) {
    r.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                            k & 4 ? hi.z() : lo.z());
  }
  return r;
}

const RegulatedCloud& BuiltInRegulated() {
  static const RegulatedCloud c = RegulatePoints(test::SquareLoop().map);
  return c;
}

const RefinedCloud& BuiltInRefined() {
  static const RefinedCloud c = RefinePoints(BuiltInRegulated());
  return c;
}

std::pair<double, double> MeanAndP95(std::vector<double> d) {
  double sum = 0.0;
  for (double x : d) sum += x;
  const size_t k = static_cast<size_t>(0.95 * (d.size() - 1));
  std::nth_element(d.begin(), d.begin() + k, d.end());
  return {sum / d.size(), d[k]};
}

// Every regulated point lies on a face of its own region and inside no other region: on the
// outer surface of the union.
TEST(Regulation, PointsLieOnTheOuterSurfaceOfTheUnion) {
  const FreeSpaceMap& map = test::SquareLoop().map;
  const RegulatedCloud& c = BuiltInRegulated();
  ASSERT_GT(c.points.size(), 1000u);
  EXPECT_EQ(c.projected, static_cast<int>(c.points.size()) + c.culled + c.unsupported);
  EXPECT_GT(c.unsupported, 0);  // projections onto the frontier of unseen space and the box
  EXPECT_GT(c.culled, 0);       // the regions overlap, so some projections fall inside neighbours
  for (size_t k = 0; k < c.points.size(); ++k) {
    const Vec3& x = c.points[k];
    const Polytope& own = map.regions[c.region[k]].polytope;
    ASSERT_NEAR(own.SignedViolation(x), 0.0, 1e-9) << k;
    // Its normal is the face it lies on.
    ASSERT_NEAR(c.normals[k].norm(), 1.0, 1e-12);
    for (size_t r = 0; r < map.regions.size(); ++r) {
      if (static_cast<int>(r) == c.region[k]) continue;
      ASSERT_GE(map.regions[r].polytope.SignedViolation(x), -1e-9)
          << "point " << k << " region " << r;
    }
    // On the segment from its seed to its source point, beyond neither.
    const Vec3 s = map.regions[c.region[k]].seed, p = map.obstacles[c.source[k]];
    ASSERT_LT(((x - s).cross(p - s)).norm(), 1e-9 * (1.0 + (p - s).squaredNorm()));
    ASSERT_LE((x - s).norm(), (p - s).norm() + 1e-12);
  }
}

// Regulated and refined clouds lie closer to the true walls than the raw points do.
TEST(Regulation, CloserToTheTrueWallsThanTheRawPoints) {
  const auto& b = test::SquareLoop();
  auto distances = [&](const Points& pts) {
    std::vector<double> d;
    for (const Vec3& p : pts) d.push_back(b.world.truth.DistanceToWalls(p));
    return MeanAndP95(d);
  };
  const auto raw = distances(b.world.map.points);
  const auto filtered = distances(b.map.obstacles);
  const auto regulated = distances(BuiltInRegulated().points);
  const auto refined = distances(BuiltInRefined().points);
  std::printf(
      "distance to the true walls, mean / 95th percentile: raw %.4f / %.4f, filtered "
      "%.4f / %.4f, regulated %.4f / %.4f, refined %.4f / %.4f\n",
      raw.first, raw.second, filtered.first, filtered.second, regulated.first, regulated.second,
      refined.first, refined.second);
  // Regulated and refined clouds lie closer to the walls than the raw points, and refinement
  // brings them closer still. (The regulated cloud is not closer than the filtered one: the hull
  // faces rest on the innermost noisy points, and the sparsely seen ceiling is estimated low.)
  EXPECT_LT(filtered.first, raw.first);
  EXPECT_LT(regulated.first, raw.first);
  EXPECT_LT(regulated.second, raw.second);
  EXPECT_LT(refined.first, regulated.first);
  EXPECT_LT(refined.second, regulated.second);
  EXPECT_LT(refined.first, filtered.first);
  EXPECT_LT(refined.second, filtered.second);
}

// Refinement: denser than the regulated cloud, and near the hull surfaces (within the smoothing
// radius plus a leaf of the regulated points, which lie on them).
TEST(Refinement, DenserAndNearTheHullSurfaces) {
  const RegulatedCloud& reg = BuiltInRegulated();
  const RefinedCloud& ref = BuiltInRefined();
  ASSERT_GT(ref.points.size(), 0u);
  EXPECT_GT(ref.triangles.size(), 100u);
  EXPECT_GT(ref.after_interpolation, ref.after_voxel_grid);
  auto spacing = [](const Points& pts) {
    const internal::KdTree tree(pts);
    std::vector<double> d;
    for (size_t i = 0; i < pts.size(); i += std::max<size_t>(1, pts.size() / 2000)) {
      std::vector<double> d2;
      tree.Nearest(pts[i], 5, &d2);
      d.push_back(std::sqrt(d2.back()));
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  // Denser: the typical spacing of the refined points at most 0.75 of the regulated ones'.
  EXPECT_LT(spacing(ref.points), 0.75 * spacing(reg.points));
  const internal::KdTree tree(reg.points);
  const double bound = ref.mls_radius + ref.leaf_size;
  for (const Vec3& p : ref.points) {
    std::vector<double> d2;
    tree.Nearest(p, 1, &d2);
    ASSERT_LE(std::sqrt(d2[0]), bound) << p.transpose();
  }
}

TEST(Regulation, SingleRegionKeepsEveryProjection) {
  FreeSpaceMap map;
  map.regions.push_back(BoxRegion(Vec3::Zero(), Vec3::Ones()));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p = test::Draw3(u, rng);
    if (map.regions[0].polytope.SignedViolation(p) > 0.0) map.obstacles.push_back(p);
  }
  RegulationOptions o;
  o.max_shift = std::numeric_limits<double>::infinity();
  const RegulatedCloud c = RegulatePoints(map, o);
  EXPECT_EQ(c.culled, 0);
  EXPECT_EQ(c.unsupported, 0);
  EXPECT_EQ(c.points.size(), map.obstacles.size() < 300 ? map.obstacles.size() : 300u);
  for (const Vec3& x : c.points)
    EXPECT_NEAR(map.regions[0].polytope.SignedViolation(x), 0.0, 1e-12);
}

// A projection onto a face that rests on no point, moving its point farther than max_shift, is
// dropped. The auto value is the kept points' median 4th-neighbour distance, which
// on a square grid of spacing h is h.
//
//   z = 1 + 0.05 + ...   grid of points, spacing 0.1, just above the box's top face (kept)
//   z = 3                one far point above the middle of the box (dropped)
TEST(Regulation, FarProjectionsAreDropped) {
  FreeSpaceMap map;
  map.regions.push_back(BoxRegion(Vec3::Zero(), Vec3::Ones()));
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) map.obstacles.emplace_back(0.1 + 0.1 * i, 0.1 + 0.1 * j, 1.05);
  }
  map.obstacles.emplace_back(0.5, 0.5, 3.0);
  const RegulatedCloud c = RegulatePoints(map);
  EXPECT_NEAR(c.max_shift, 0.1, 1e-9);
  EXPECT_EQ(c.projected, 82);
  EXPECT_EQ(c.unsupported, 1);
  ASSERT_EQ(c.points.size(), 81u);
  for (size_t k = 0; k < c.points.size(); ++k) {
    EXPECT_NE(c.source[k], 81);
    EXPECT_NEAR(c.points[k].z(), 1.0, 1e-12);
  }
  RegulationOptions o;
  o.max_shift = 0.01;  // closer than any point: every projection dropped
  EXPECT_EQ(RegulatePoints(map, o).points.size(), 0u);
  o.max_shift = 5.0;
  EXPECT_EQ(RegulatePoints(map, o).points.size(), 82u);
  // A point of the grid's surface on the top face: the face rests on it, a surface of the map,
  // and takes the far point's projection too.
  map.obstacles.emplace_back(0.5, 0.55, 1.0);
  const RegulatedCloud on = RegulatePoints(map);
  EXPECT_EQ(on.unsupported, 0);
  EXPECT_EQ(on.points.size(), 83u);
  // An isolated point on it instead (its 4th neighbour beyond 2 x max_shift) makes no surface.
  map.obstacles.back() = Vec3(0.97, 0.97, 1.0);
  const RegulatedCloud isolated = RegulatePoints(map);
  EXPECT_EQ(isolated.unsupported, 1);
  EXPECT_EQ(isolated.points.size(), 82u);
}

// Copies of one regulated point (a kept point on the faces of several regions) do not shrink the
// auto leaf: it follows the distinct points' spacing.
TEST(Refinement, CopiesDoNotShrinkTheAutoLeaf) {
  RegulatedCloud once;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      once.points.emplace_back(0.1 * i, 0.1 * j, 0.0);
      once.normals.emplace_back(0.0, 0.0, 1.0);
    }
  }
  RegulatedCloud thrice = once;
  for (int copy = 0; copy < 2; ++copy) {
    thrice.points.insert(thrice.points.end(), once.points.begin(), once.points.end());
    thrice.normals.insert(thrice.normals.end(), once.normals.begin(), once.normals.end());
  }
  RefinementOptions o;
  o.triangulate = o.interpolate = o.smooth = false;
  const double leaf = RefinePoints(once, o).leaf_size;
  EXPECT_NEAR(leaf, 0.1, 1e-9);
  EXPECT_NEAR(RefinePoints(thrice, o).leaf_size, leaf, 1e-12);
}

// A region nested inside another: every projection onto the inner one lies inside the outer one
// and is culled.
TEST(Regulation, NestedRegionLosesAllItsProjections) {
  FreeSpaceMap map;
  map.regions.push_back(BoxRegion(Vec3::Constant(-2), Vec3::Constant(2)));
  map.regions.push_back(BoxRegion(Vec3::Constant(-0.5), Vec3::Constant(0.5)));
  map.obstacles = {Vec3(3, 0, 0), Vec3(0, -3, 0.2), Vec3(0.1, 0.2, 3.0)};
  RegulationOptions o;
  o.k_nearest = 3;
  const RegulatedCloud c = RegulatePoints(map, o);
  EXPECT_EQ(c.projected, 6);
  EXPECT_EQ(c.culled, 3);
  for (int r : c.region) EXPECT_EQ(r, 0);
}

// Points on one plane (a single hull face) triangulate and stay on the plane.
TEST(Refinement, CoplanarPointsStayOnTheirPlane) {
  RegulatedCloud c;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int i = 0; i < 2000; ++i) {
    const double y = u(rng);
    c.points.emplace_back(u(rng), y, 1.0);
    c.normals.emplace_back(0, 0, 1);
    c.region.push_back(0);
    c.source.push_back(i);
  }
  const RefinedCloud r = RefinePoints(c);
  EXPECT_GT(r.triangles.size(), 100u);
  EXPECT_GT(r.points.size(), 0u);
  for (const Vec3& p : r.points) ASSERT_NEAR(p.z(), 1.0, 1e-5);
}

TEST(Refinement, EveryStepCanBeSwitchedOff) {
  const RegulatedCloud& reg = BuiltInRegulated();
  RefinementOptions none;
  none.voxel_grid = none.triangulate = none.interpolate = none.smooth = false;
  const RefinedCloud r = RefinePoints(reg, none);
  EXPECT_EQ(r.points.size(), reg.points.size());
  EXPECT_TRUE(r.triangles.empty());
  EXPECT_TRUE(RefinePoints(RegulatedCloud()).points.empty());
}

TEST(Regulation, EmptyInputAndBadOptions) {
  EXPECT_TRUE(RegulatePoints(FreeSpaceMap()).points.empty());
  RegulationOptions o;
  o.k_nearest = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(RegulatePoints(FreeSpaceMap(), o), OptionError, "k_nearest");
  o = {};
  o.surface_tolerance = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(RegulatePoints(FreeSpaceMap(), o), OptionError,
                                "surface_tolerance");
  o = {};
  o.max_shift = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(RegulatePoints(FreeSpaceMap(), o), OptionError, "max_shift");
  o.max_shift = std::nan("");
  NAVSPACE_EXPECT_THROW_MESSAGE(RegulatePoints(FreeSpaceMap(), o), OptionError, "max_shift");
  RefinementOptions r;
  r.leaf_size = std::nan("");
  NAVSPACE_EXPECT_THROW_MESSAGE(RefinePoints(RegulatedCloud(), r), OptionError, "leaf_size");
  r = {};
  r.triangulate = false;
  NAVSPACE_EXPECT_THROW_MESSAGE(RefinePoints(RegulatedCloud(), r), OptionError, "interpolate");
  r = {};
  r.polynomial_order = 9;
  NAVSPACE_EXPECT_THROW_MESSAGE(RefinePoints(RegulatedCloud(), r), OptionError, "polynomial_order");
}

}  // namespace
}  // namespace navspace
