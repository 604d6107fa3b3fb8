#include "navspace/inflation/iris.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "navspace/core/error.h"
#include "navspace/geometry/vertices.h"
#include "obstacle_check.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

Points RandomCloud(std::mt19937_64* rng, int n, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  Points pts;
  for (int i = 0; i < n; ++i) pts.push_back(test::Draw3(u, *rng));
  return pts;
}

// Property: on random clouds the region holds its seed, holds no point, and the ellipsoid is
// inside the polytope.
TEST(Iris, RandomCloudsCertified) {
  std::mt19937_64 rng(42);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  for (int trial = 0; trial < 50; ++trial) {
    Points cloud = RandomCloud(&rng, 50 + 20 * trial, 2.5);
    // Clear a small ball about the seed so it is not blocked.
    Points kept;
    for (const Vec3& p : cloud)
      if (p.norm() > 0.15) kept.push_back(p);
    const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, kept, kept);
    ASSERT_NE(r.status, RegionStatus::kSeedBlocked) << r.message;
    EXPECT_TRUE(r.polytope.Contains(Vec3::Zero(), 0.0));
    EXPECT_TRUE(r.certificate.certified());
    for (const Vec3& p : kept) EXPECT_GE(r.polytope.SignedViolation(p), -1e-9);
    for (int i = 0; i < r.polytope.num_faces(); ++i) {
      const Vec3 a = r.polytope.A().row(i).transpose();
      EXPECT_LE((r.ellipsoid.C * a).norm() + a.dot(r.ellipsoid.d), r.polytope.b()(i) + 1e-8);
    }
  }
}

// The rounds solve the ellipsoid loosely (round_gap_tolerance); the returned one is polished: it
// is the final polytope's inscribed ellipsoid to mvie.gap_tolerance, against a tight solve. The
// rounds' own looseness would leave it up to round_gap_tolerance short.
TEST(Iris, ReturnedEllipsoidIsPolished) {
  std::mt19937_64 rng(7);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  InflationOptions o;
  o.round_gap_tolerance = 0.2;  // far looser than the polish's 1e-3
  for (int trial = 0; trial < 20; ++trial) {
    Points kept;
    for (const Vec3& p : RandomCloud(&rng, 100 + 20 * trial, 2.5))
      if (p.norm() > 0.15) kept.push_back(p);
    const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, kept, kept, o);
    ASSERT_NE(r.status, RegionStatus::kSeedBlocked) << r.message;
    const MvieResult tight = SolveMvie(r.polytope, Vec3::Zero());
    ASSERT_TRUE(tight.converged) << tight.message;
    EXPECT_LE(tight.ellipsoid.LogDet() - r.ellipsoid.LogDet(), o.mvie.gap_tolerance);
  }
}

// The k nearest are not enough: points beyond them are caught by certify-and-repair.
TEST(Iris, RepairsPointsTheNearestMissed) {
  std::mt19937_64 rng(3);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  Points all;
  for (const Vec3& p : RandomCloud(&rng, 800, 2.2))
    if (p.norm() > 0.2) all.push_back(p);
  std::sort(all.begin(), all.end(),
            [](const Vec3& a, const Vec3& b) { return a.norm() < b.norm(); });
  const Points nearest(all.begin(), all.begin() + 20);
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, nearest, all);
  EXPECT_TRUE(r.certificate.certified());
  EXPECT_EQ(r.certificate.points_checked, static_cast<int>(all.size()));
  for (const Vec3& p : all) EXPECT_GE(r.polytope.SignedViolation(p), -1e-9);
}

// Margin: every point stays at least `margin` outside every region.
TEST(Iris, MarginIsKept) {
  std::mt19937_64 rng(8);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  InflationOptions o;
  o.margin = 0.1;
  for (int trial = 0; trial < 20; ++trial) {
    Points kept;
    for (const Vec3& p : RandomCloud(&rng, 300, 2.5))
      if (p.norm() > 0.3) kept.push_back(p);
    const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, kept, kept, o);
    ASSERT_NE(r.status, RegionStatus::kSeedBlocked);
    for (const Vec3& p : kept) EXPECT_GE(r.polytope.SignedViolation(p), o.margin - 1e-9);
  }
}

//   .  .  .  .  .  .      Two rows of points squeeze the path; the segment from the seed to
//   s ---------> n        the next seed is free, so it must stay inside the region.
//   .  .  .  .  .  .
TEST(Iris, KeepsFreeSegmentToNextSeed) {
  Points pts;
  for (double x = -2; x <= 2; x += 0.1) {
    pts.emplace_back(x, 0.3, 0.0);
    pts.emplace_back(x, -0.3, 0.0);
    pts.emplace_back(x, 0.0, 0.3);
    pts.emplace_back(x, 0.0, -0.3);
  }
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  const Vec3 next(1.5, 0.05, 0.0);
  const InflationResult r = InflateRegion(Vec3::Zero(), &next, box, pts, pts);
  EXPECT_TRUE(r.contains_next_seed);
  EXPECT_TRUE(r.polytope.Contains(next, 0.0));
  EXPECT_TRUE(r.polytope.Contains(Vec3::Zero(), 0.0));
  EXPECT_TRUE(r.certificate.certified());

  // Without segment keeping the seed still stays inside.
  InflationOptions o;
  o.keep_seed_segment = false;
  const InflationResult plain = InflateRegion(Vec3::Zero(), &next, box, pts, pts, o);
  EXPECT_TRUE(plain.polytope.Contains(Vec3::Zero(), 0.0));
  EXPECT_TRUE(plain.certificate.certified());
}

// Each face leaves its point a rounding allowance beyond the margin, so even a certificate
// tolerance of zero holds.
TEST(Iris, ZeroCertificateToleranceHolds) {
  std::mt19937_64 rng(31);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  InflationOptions o;
  o.margin = 0.1;
  o.certificate_tolerance = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    Points kept;
    for (const Vec3& p : RandomCloud(&rng, 400, 2.5))
      if (p.norm() > 0.3) kept.push_back(p);
    const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, kept, kept, o);
    ASSERT_NE(r.status, RegionStatus::kSeedBlocked);
    EXPECT_TRUE(r.certificate.certified()) << "trial " << trial;
    EXPECT_EQ(r.repair_faces, 0) << "trial " << trial;
    for (const Vec3& p : kept) EXPECT_GE(r.polytope.SignedViolation(p), o.margin);
  }
}

//        p                A point beside the segment seed -> next, nearer than the smallest
//   s ------- n           rotation of its face can handle: the face normal from the segment's
//                         nearest point to p still keeps the whole segment inside.
TEST(Iris, KeepsTheSegmentWhereOnlyTheSegmentNormalWorks) {
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  const Vec3 next(1, 0, 0);
  InflationOptions o;
  o.margin = 0.45;
  const Points pts = {Vec3(0.73, 0.50, 0.04)};
  const InflationResult r = InflateRegion(Vec3::Zero(), &next, box, pts, pts, o);
  ASSERT_NE(r.status, RegionStatus::kSeedBlocked) << r.message;
  EXPECT_TRUE(r.contains_next_seed);
  EXPECT_TRUE(r.polytope.Contains(next, 0.0));
  EXPECT_GE(r.polytope.SignedViolation(pts[0]), o.margin);
}

TEST(Iris, SeedInsideClusterIsBlocked) {
  Points pts = {Vec3(0.0, 0.0, 0.0), Vec3(0.1, 0, 0), Vec3(-0.1, 0, 0)};
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, pts, pts);
  EXPECT_EQ(r.status, RegionStatus::kSeedBlocked);
  EXPECT_FALSE(r.message.empty());
}

TEST(Iris, DuplicateAndCoplanarPoints) {
  Points pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(0.5, 0.0, 0.0);  // 50 copies of one point
  for (double y = -1; y <= 1; y += 0.05) {
    for (double z = -1; z <= 1; z += 0.05) pts.emplace_back(-0.7, y, z);  // a plane of points
  }
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, pts, pts);
  ASSERT_NE(r.status, RegionStatus::kSeedBlocked);
  EXPECT_TRUE(r.certificate.certified());
  EXPECT_TRUE(r.polytope.Contains(Vec3::Zero(), 0.0));
}

TEST(Iris, EmptyObstacleSetFillsTheBox) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, {}, {});
  EXPECT_EQ(r.polytope.num_faces(), 6);
  // The unit ball, to the ellipsoid step's gap tolerance on log det.
  EXPECT_NEAR(r.ellipsoid.LogDet(), 0.0, InflationOptions().mvie.gap_tolerance);
}

// Random vertical walls (floor to ceiling) and points, random margins and next seeds: each whole
// wall stays `margin` outside (checked independently of the library's clipping), the seed and
// the free segment to the next seed stay inside.
TEST(Iris, SegmentObstaclesCertifiedWhole) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0), um(0.0, 0.1);
  const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  int kept_next = 0;
  for (int trial = 0; trial < 60; ++trial) {
    InflationOptions o;
    o.margin = um(rng);
    Segments walls;
    for (int i = 0; i < 5 + trial; ++i) {
      const double x = u(rng), y = u(rng);
      if (std::hypot(x, y) < 0.3 + o.margin) continue;
      walls.push_back({Vec3(x, y, -2.0), Vec3(x, y, 2.0)});
    }
    Points pts;
    for (const Vec3& p : RandomCloud(&rng, 40, 2.0))
      if (p.norm() > 0.3 + o.margin) pts.push_back(p);
    const Vec3 next = 0.1 * test::Draw3(u, rng);
    const InflationResult r = InflateRegion(Vec3::Zero(), &next, box, pts, pts, walls, o);
    ASSERT_NE(r.status, RegionStatus::kSeedBlocked) << r.message;
    EXPECT_TRUE(r.certificate.certified());
    EXPECT_EQ(r.certificate.segments_checked, static_cast<int>(walls.size()));
    EXPECT_TRUE(r.polytope.Contains(Vec3::Zero(), 0.0));
    kept_next += r.contains_next_seed;
    if (r.contains_next_seed) EXPECT_TRUE(r.polytope.Contains(next, 0.0));
    for (const Segment& g : walls) {
      EXPECT_GE(test::SegmentClearance(r.polytope, g), o.margin - 1e-9) << "trial " << trial;
    }
    for (const Vec3& p : pts) EXPECT_GE(r.polytope.SignedViolation(p), o.margin - 1e-9);
  }
  EXPECT_GT(kept_next, 50);
}

// A wall whose ends are far outside can still cross a region: the certificate checks the whole
// segment, not its ends.
TEST(Iris, CertificateSeesASegmentCrossingBetweenItsEnds) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const Segments crossing{{Vec3(0.5, 0.0, -3.0), Vec3(0.5, 0.0, 3.0)}};
  const Points ends{crossing[0].a, crossing[0].b};
  EXPECT_EQ(CertifyRegion(box, ends, 0.0, 1e-9).violations, 0);
  EXPECT_EQ(CertifyRegion(box, Points(), crossing, 0.0, 1e-9).violations, 1);
  const Segments outside{{Vec3(1.2, 0.0, -3.0), Vec3(1.2, 0.0, 3.0)}};
  EXPECT_EQ(CertifyRegion(box, Points(), outside, 0.0, 1e-9).violations, 0);
  EXPECT_EQ(CertifyRegion(box, Points(), outside, 0.3, 1e-9).violations, 1);  // within margin
  // Inflated among such walls only, the region stops short of them.
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, Points(), Points(), crossing);
  EXPECT_TRUE(r.certificate.certified());
  EXPECT_GE(test::SegmentClearance(r.polytope, crossing[0]), -1e-12);
  EXPECT_FALSE(r.polytope.Contains(Vec3(0.6, 0.0, 0.0), 0.0));
  EXPECT_TRUE(r.polytope.Contains(Vec3(-0.9, 0.0, 0.0), 0.0));
}

// The certificate's wall test is Polytope::ClipSegment's answer to the bit, whichever walls came
// before (it starts from the face that settled the last one), also for walls through the
// region's vertices, where the answer rests on the last bits of the faces' sums.
TEST(Iris, CertificateWallTestIsClipSegmentsAnswer) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int walls_tested = 0, meeting = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Polytope box = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
    const InflationResult r =
        InflateRegion(Vec3::Zero(), nullptr, box, RandomCloud(&rng, 300, 2.0), Points());
    ASSERT_TRUE(r.certificate.certified());
    const Polytope& P = r.polytope;
    const PolytopeMesh mesh = ComputePolytopeMesh(P, Vec3::Zero());
    Segments walls;
    for (const Vec3& v : mesh.vertices) {  // through a vertex, vertical and slanted
      walls.push_back({v - Vec3(0, 0, 3), v + Vec3(0, 0, 3)});
      const Vec3 d = test::Draw3(u, rng);
      walls.push_back({v - d, v + d});
      walls.push_back({v, v + d});  // ending on it
    }
    for (int i = 0; i < 200; ++i) {
      walls.push_back({2.5 * test::Draw3(u, rng), 2.5 * test::Draw3(u, rng)});
    }
    for (const double grow : {0.0, 0.05, -0.05}) {
      // margin - tolerance is the growth the test applies.
      const double margin = std::max(grow, 0.0), tolerance = margin - grow;
      int expected = 0;
      std::vector<int> each(walls.size());
      for (size_t j = 0; j < walls.size(); ++j) {
        double t0, t1;
        each[j] = P.ClipSegment(walls[j].a, walls[j].b, &t0, &t1, grow) ? 1 : 0;
        expected += each[j];
        EXPECT_EQ(CertifyRegion(P, Points(), Segments{walls[j]}, margin, tolerance).violations,
                  each[j])
            << "wall " << j << " of trial " << trial << ", growth " << grow;
      }
      EXPECT_EQ(CertifyRegion(P, Points(), walls, margin, tolerance).violations, expected);
      Segments shuffled = walls;
      std::shuffle(shuffled.begin(), shuffled.end(), rng);
      EXPECT_EQ(CertifyRegion(P, Points(), shuffled, margin, tolerance).violations, expected);
      walls_tested += static_cast<int>(walls.size());
      meeting += expected;
    }
  }
  EXPECT_GT(meeting, walls_tested / 10);  // both answers well represented
  EXPECT_LT(meeting, walls_tested * 9 / 10);
}

TEST(Iris, WallThroughTheSeedBlocksIt) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  InflationOptions o;
  o.margin = 0.1;
  const Segments wall{{Vec3(0.05, 0.0, -1.0), Vec3(0.05, 0.0, 1.0)}};
  const InflationResult r = InflateRegion(Vec3::Zero(), nullptr, box, Points(), Points(), wall, o);
  EXPECT_EQ(r.status, RegionStatus::kSeedBlocked);
  EXPECT_NE(r.message.find("segment"), std::string::npos) << r.message;
}

// A wall between the seed and the next one: the segment is not free, so it is not kept, and the
// wall still stays outside.
TEST(Iris, WallAcrossTheSeedSegmentIsNotCrossed) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const Vec3 next(0.8, 0.0, 0.0);
  const Segments wall{{Vec3(0.4, 0.0, -1.0), Vec3(0.4, 0.0, 1.0)}};
  const InflationResult r = InflateRegion(Vec3::Zero(), &next, box, Points(), Points(), wall);
  EXPECT_FALSE(r.contains_next_seed);
  EXPECT_GE(test::SegmentClearance(r.polytope, wall[0]), -1e-12);
}

TEST(Iris, OptionsValidated) {
  InflationOptions o;
  o.margin = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "inflation.margin = -1");
  o = InflationOptions();
  o.max_iterations = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "max_iterations");
  o = InflationOptions();
  o.round_gap_tolerance = 2.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "inflation.round_gap_tolerance = 2");
  o.round_gap_tolerance = 0.5 * o.mvie.gap_tolerance;  // tighter than the final polish
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError,
                                "mvie.gap_tolerance <= round_gap_tolerance <= 1");
  o = InflationOptions();
  o.mvie.gap_tolerance = 1.5;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "mvie.gap_tolerance = 1.5");
}

}  // namespace
}  // namespace navspace
