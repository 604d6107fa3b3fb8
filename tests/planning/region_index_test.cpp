#include "navspace/planning/region_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "navspace/core/error.h"
#include "planning_fixture.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

Region BoxRegion(const Vec3& lo, const Vec3& hi) {
  Region r;
  r.polytope = Polytope::Box(lo, hi);
  r.ellipsoid.d = 0.5 * (lo + hi);
  r.ellipsoid.C = 0.1 * Mat3::Identity();
  for (int k = 0; k < 8; ++k) {
    r.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                            k & 4 ? hi.z() : lo.z());
  }
  return r;
}

bool BruteContains(const RegionIndex& index, const Vec3& x) {
  for (int i = 0; i < index.size(); ++i) {
    if (index.num_usable() > 0 && index.eroded(i).SignedViolation(x) <= 0.0) return true;
  }
  return false;
}

Vec3 Uniform(std::mt19937_64* rng, const Eigen::AlignedBox3d& box) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return box.min() + box.sizes().cwiseProduct(test::Draw3(u, *rng));
}

// Property on the built-in world: the grid answers exactly as testing every region would, for
// point robots and eroded spheres, on states inside, outside and beyond the grid.
TEST(RegionIndex, FindAgreesWithEveryRegionTested) {
  const auto& b = test::SquareLoop();
  for (double radius : {0.0, 0.05, 0.2}) {
    RegionIndexOptions o;
    o.robot_radius = radius;
    const RegionIndex index(b.map.regions, o);
    ASSERT_GT(index.num_usable(), 0);
    Eigen::AlignedBox3d box = index.bounds();
    box.extend(box.min() - Vec3::Constant(0.5));
    box.extend(box.max() + Vec3::Constant(0.5));
    std::mt19937_64 rng(5);
    int inside = 0;
    for (int k = 0; k < 20000; ++k) {
      const Vec3 x = Uniform(&rng, box);
      const bool expected = BruteContains(index, x);
      ASSERT_EQ(index.Contains(x), expected) << x.transpose() << " radius " << radius;
      inside += expected;
    }
    EXPECT_GT(inside, 1000) << radius;  // the samples reach both answers
    EXPECT_LT(inside, 19000) << radius;
  }
}

// A state inside the index eroded by r keeps every kept point at least margin + r away.
TEST(RegionIndex, ErosionCarriesTheCertificateToTheRobot) {
  const auto& b = test::SquareLoopWithMargin();
  RegionIndexOptions o;
  o.robot_radius = 0.05;
  const RegionIndex index(b.map.regions, o);
  std::mt19937_64 rng(9);
  int checked = 0;
  for (int k = 0; k < 20000 && checked < 2000; ++k) {
    const Vec3 x = Uniform(&rng, index.bounds());
    if (!index.Contains(x)) continue;
    ++checked;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& p : b.map.obstacles) nearest = std::min(nearest, (p - x).norm());
    ASSERT_GE(nearest, 0.1 + 0.05 - 1e-9) << x.transpose();
  }
  EXPECT_EQ(checked, 2000);
}

// Clearance is a certified lower bound: the ball of that radius lies in the union; outside,
// minus a lower bound on the distance to the union.
TEST(RegionIndex, ClearanceIsALowerBound) {
  const auto& b = test::SquareLoop();
  const RegionIndex index(b.map.regions);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  int inside = 0, outside = 0;
  for (int k = 0; k < 3000 && outside < 300; ++k) {
    const Vec3 x = Uniform(&rng, index.bounds());
    const double c = index.Clearance(x);
    if (index.Contains(x)) {
      ++inside;
      ASSERT_GE(c, 0.0);
      for (int s = 0; s < 20; ++s) {
        const Vec3 dir = test::Draw3(g, rng).normalized();
        ASSERT_TRUE(index.Contains(x + c * (1.0 - 1e-9) * dir)) << x.transpose() << " c " << c;
      }
    } else {
      ++outside;
      ASSERT_LE(c, 0.0);
      double distance = std::numeric_limits<double>::infinity();
      for (int i = 0; i < index.size(); ++i)
        distance = std::min(distance, DistanceToPolytope(index.eroded(i), x));
      ASSERT_LE(-c, distance + 1e-9);
      ASSERT_NEAR(index.Nearest(x).distance, distance, 1e-6);
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_EQ(outside, 300);
}

// The segment cover is exact: everything before t is inside (dense samples), and just past t
// the segment leaves the union.
TEST(RegionIndex, SegmentCoverIsExact) {
  const auto& b = test::SquareLoop();
  const RegionIndex index(b.map.regions);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  int whole = 0, cut = 0, leaves = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 p = Uniform(&rng, index.bounds());
    if (!index.Contains(p)) {
      EXPECT_FALSE(index.Cover(p, p + Vec3(0.1, 0, 0)).start_inside);
      continue;
    }
    const Vec3 dir = Vec3(1.0, 1.0, 0.3).cwiseProduct(test::Draw3(g, rng)).normalized();
    const Vec3 q = p + (0.2 + 3.0 * std::abs(g(rng))) * dir;
    const SegmentCover c = index.Cover(p, q);
    ASSERT_TRUE(c.start_inside);
    for (int s = 0; s <= 400; ++s) {
      const double t = s == 400 ? c.t : c.t * s / 400.0;
      ASSERT_TRUE(index.Contains(p + t * (q - p))) << "t " << t << " of " << c.t;
    }
    if (c.whole()) {
      ++whole;
    } else {
      ++cut;
      leaves += !index.Contains(p + std::min(1.0, c.t + 1e-7) * (q - p));
    }
  }
  EXPECT_GT(whole, 100);
  EXPECT_GT(cut, 100);
  EXPECT_GE(leaves, cut * 99 / 100);
}

TEST(RegionIndex, DistanceToABoxIsAnalytic) {
  const Polytope box = Polytope::Box(Vec3::Zero(), Vec3::Ones());
  EXPECT_EQ(DistanceToPolytope(box, Vec3(0.5, 0.5, 0.5)), 0.0);
  EXPECT_NEAR(DistanceToPolytope(box, Vec3(3.0, 0.5, 0.5)), 2.0, 1e-9);
  EXPECT_NEAR(DistanceToPolytope(box, Vec3(2.0, 2.0, 0.5)), std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(DistanceToPolytope(box, Vec3(-1.0, -1.0, -1.0)), std::sqrt(3.0), 1e-9);
}

// Two boxes touching along a face: a segment across the shared face is covered, one into the
// gap beside them is cut where it leaves.
TEST(RegionIndex, CoverAcrossTouchingRegionsAndIntoAGap) {
  const std::vector<Region> regions{BoxRegion(Vec3(0, 0, 0), Vec3(1, 1, 1)),
                                    BoxRegion(Vec3(1, 0, 0), Vec3(2, 1, 1))};
  const RegionIndex index(regions);
  EXPECT_TRUE(index.SegmentInside(Vec3(0.1, 0.5, 0.5), Vec3(1.9, 0.5, 0.5)));
  const SegmentCover c = index.Cover(Vec3(0.5, 0.5, 0.5), Vec3(0.5, 2.5, 0.5));
  EXPECT_TRUE(c.start_inside);
  EXPECT_NEAR(c.t, 0.25, 1e-12);
  const NearestRegion n = index.Nearest(Vec3(3.0, 0.5, 0.5));
  EXPECT_EQ(n.region, 1);
  EXPECT_NEAR(n.distance, 1.0, 1e-9);
}

TEST(RegionIndex, EmptyAndDegenerateInput) {
  const RegionIndex none(std::vector<Region>{});
  EXPECT_EQ(none.num_usable(), 0);
  EXPECT_FALSE(none.Contains(Vec3::Zero()));
  EXPECT_FALSE(none.Cover(Vec3::Zero(), Vec3::Ones()).start_inside);
  EXPECT_EQ(none.Nearest(Vec3::Zero()).region, -1);
  // A robot wider than a region leaves it unusable, not an error.
  RegionIndexOptions wide;
  wide.robot_radius = 0.6;
  const RegionIndex thin({BoxRegion(Vec3::Zero(), Vec3::Ones())}, wide);
  EXPECT_EQ(thin.num_usable(), 0);
  EXPECT_FALSE(thin.Contains(Vec3::Constant(0.5)));
  // NaN queries are outside.
  const RegionIndex one({BoxRegion(Vec3::Zero(), Vec3::Ones())});
  EXPECT_FALSE(one.Contains(Vec3(std::nan(""), 0.5, 0.5)));
}

TEST(RegionIndex, OptionsValidated) {
  RegionIndexOptions o;
  o.robot_radius = -0.1;
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionIndex(std::vector<Region>{}, o), OptionError, "robot_radius");
  o = {};
  o.cell_size = std::nan("");
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionIndex(std::vector<Region>{}, o), OptionError, "cell_size");
  o = {};
  o.max_cells = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionIndex(std::vector<Region>{}, o), OptionError, "max_cells");
}

// The cell size does not change any answer.
TEST(RegionIndex, AnswersDoNotDependOnTheCellSize) {
  const auto& b = test::SquareLoop();
  RegionIndexOptions fine, coarse;
  fine.cell_size = 0.05;
  coarse.cell_size = 2.0;
  const RegionIndex a(b.map.regions, fine), c(b.map.regions, coarse);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 5000; ++k) {
    const Vec3 x = Uniform(&rng, a.bounds());
    const Vec3 y = Uniform(&rng, a.bounds());
    ASSERT_EQ(a.Contains(x), c.Contains(x));
    ASSERT_EQ(a.SegmentInside(x, y), c.SegmentInside(x, y));
  }
}

// However few cells max_cells allows, the grid stays finite and the answers exact (an anchored
// grid keeps up to 2 cells an axis, so at most 8 in all).
TEST(RegionIndex, FewestCellsStillAnswerExactly) {
  const auto& b = test::SquareLoop();
  for (long max_cells : {1L, 4L, 8L}) {
    RegionIndexOptions o;
    o.max_cells = max_cells;
    const RegionIndex index(b.map.regions, o);
    ASSERT_TRUE(std::isfinite(index.cell_size()));
    EXPECT_LE(index.num_cells(), std::max(max_cells, 8L));
    std::mt19937_64 rng(11);
    for (int k = 0; k < 3000; ++k) {
      const Vec3 x = Uniform(&rng, index.bounds());
      ASSERT_EQ(index.Contains(x), BruteContains(index, x)) << max_cells;
    }
  }
}

// An index given the previous step's takes over the cells of regions that moved up or down the
// list (a seed before them blocked or unblocked) and equals the index built afresh.
TEST(RegionIndex, PreviousIndexRegionsTakenOverWhereverTheyMoved) {
  const auto& b = test::SquareLoop();
  RegionIndexOptions o;
  o.robot_radius = 0.05;
  const RegionIndex first(b.map.regions, o);
  std::vector<Region> moved = b.map.regions;
  Region extra = moved[5];
  extra.polytope = Polytope(extra.polytope.A(), extra.polytope.b().array() + 0.01);
  extra.vertices.clear();
  moved.insert(moved.begin() + 3, extra);  // every region from 3 on one place later
  moved.erase(moved.begin() + 40);         // and from 40 on back where it was
  const RegionIndex live(moved, o, first), fresh(moved, o);
  EXPECT_GE(live.num_reused(), first.num_usable() - 2);
  ASSERT_EQ(live.cell_size(), fresh.cell_size());
  ASSERT_EQ(live.num_cells(), fresh.num_cells());
  ASSERT_EQ(live.num_entries(), fresh.num_entries());
  std::mt19937_64 rng(13);
  Eigen::AlignedBox3d box = fresh.bounds();
  box.extend(box.min() - Vec3::Constant(0.3));
  box.extend(box.max() + Vec3::Constant(0.3));
  for (int k = 0; k < 5000; ++k) {
    Vec3 x = Uniform(&rng, box);
    if (k % 4 == 0) {  // on a cell boundary
      x.x() = fresh.cell_size() * std::round(x.x() / fresh.cell_size());
    }
    const Vec3 y = Uniform(&rng, box);
    ASSERT_EQ(live.Find(x), fresh.Find(x));
    ASSERT_EQ(live.Candidates(x), fresh.Candidates(x));
    ASSERT_EQ(live.Cover(x, y).t, fresh.Cover(x, y).t);
  }
  EXPECT_EQ(live.Find(fresh.bounds().max()), fresh.Find(fresh.bounds().max()));
}

}  // namespace
}  // namespace navspace
