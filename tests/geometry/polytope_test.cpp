#include "navspace/geometry/polytope.h"

#include <gtest/gtest.h>

#include <random>
#include "random_draws.h"

namespace navspace {
namespace {

TEST(Polytope, NormalizesRows) {
  Polytope::MatrixX3 A(1, 3);
  A << 0, 0, 2;
  Eigen::VectorXd b(1);
  b << 4;
  const Polytope p(A, b);
  EXPECT_DOUBLE_EQ(p.A().row(0).norm(), 1.0);
  EXPECT_DOUBLE_EQ(p.b()(0), 2.0);
  EXPECT_NEAR(p.SignedViolation(Vec3(0, 0, 1)), -1.0, 1e-15);
}

TEST(Polytope, RejectsZeroRow) {
  Polytope::MatrixX3 A = Polytope::MatrixX3::Zero(1, 3);
  Eigen::VectorXd b(1);
  b << 1;
  EXPECT_THROW(Polytope(A, b), std::invalid_argument);
}

// Faces added together are those added one by one, to the bit; a bad normal among them adds
// none, and a count mismatch is refused.
TEST(Polytope, AddFacesIsAddFaceOneByOne) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> a;
  std::vector<double> b;
  for (int i = 0; i < 40; ++i) {
    a.emplace_back(g(rng), g(rng), g(rng));
    b.push_back(1.0 + std::abs(g(rng)));
  }
  Polytope one = Polytope::Box(Vec3(-5, -5, -5), Vec3(5, 5, 5)), together = one;
  for (size_t i = 0; i < a.size(); ++i) one.AddFace(a[i], b[i]);
  together.AddFaces(a, b);
  ASSERT_EQ(together.num_faces(), one.num_faces());
  EXPECT_TRUE((together.A().array() == one.A().array()).all());
  EXPECT_TRUE((together.b().array() == one.b().array()).all());
  a[17] = Vec3::Zero();
  EXPECT_THROW(together.AddFaces(a, b), std::invalid_argument);
  EXPECT_EQ(together.num_faces(), one.num_faces()) << "a refused call adds nothing";
  b.pop_back();
  EXPECT_THROW(together.AddFaces(a, b), std::invalid_argument);
  together.AddFaces({}, {});
  EXPECT_EQ(together.num_faces(), one.num_faces());
}

TEST(Polytope, BoxContainment) {
  const Polytope box = Polytope::Box(Vec3(-1, -2, -3), Vec3(1, 2, 3));
  EXPECT_TRUE(box.Contains(Vec3(0.9, 1.9, 2.9)));
  EXPECT_FALSE(box.Contains(Vec3(1.1, 0, 0)));
  EXPECT_NEAR(box.SignedViolation(Vec3(0, 0, 0)), -1.0, 1e-15);
}

// The early-exit scan, from the first face or from a hint: below the level it is the full
// evaluation to the bit; at or above it, a value at or above the level, and the hint names a face
// that gives that value (to rounding: the dot product here sums in its own order).
TEST(Polytope, SignedViolationBelowWithAHint) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), uz(-3.0, 3.0);
  Polytope P = Polytope::Box(Vec3::Constant(-2), Vec3::Constant(2));
  for (int f = 0; f < 20; ++f) P.AddFace(test::Draw3(u, rng), 1.0);
  int hint = 7;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 x = test::Draw3(uz, rng);
    const double level = u(rng);
    const double full = P.SignedViolation(x);
    const int before = hint;
    const double v = P.SignedViolationBelow(x, level, &hint);
    EXPECT_EQ(v < level, full < level);
    if (full < level) {
      EXPECT_EQ(v, full);
      EXPECT_EQ(hint, before);
    } else {
      EXPECT_GE(v, level);
      ASSERT_GE(hint, 0);
      ASSERT_LT(hint, P.num_faces());
      EXPECT_NEAR(v, P.A().row(hint).dot(x) - P.b()(hint), 1e-12);
    }
    EXPECT_EQ(P.SignedViolationBelow(x, level) < level, full < level);
  }
}

// Exact clipping agrees with dense sampling along random segments.
TEST(Polytope, ClipSegmentMatchesSampling) {
  const Polytope box = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p = test::Draw3(u, rng);
    const Vec3 q = test::Draw3(u, rng);
    double t0 = 0, t1 = 0;
    const bool hit = box.ClipSegment(p, q, &t0, &t1);
    constexpr int kSamples = 2000;
    for (int s = 0; s <= kSamples; ++s) {
      const double t = static_cast<double>(s) / kSamples;
      const bool inside = box.Contains(p + t * (q - p), 0.0);
      const bool in_interval = hit && t >= t0 - 1e-12 && t <= t1 + 1e-12;
      // Points within one sample step of the interval ends may round either way.
      if (hit && (std::abs(t - t0) < 1e-9 || std::abs(t - t1) < 1e-9)) continue;
      EXPECT_EQ(inside, in_interval) << "trial " << trial << " t " << t;
    }
  }
}

}  // namespace
}  // namespace navspace
