#include "navspace/geometry/mvie.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <vector>
#include <utility>
#include <initializer_list>
#include <algorithm>
#include <random>

#include "geometry/random_polytopes.h"
#include "navspace/core/error.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

// Log det of the optimum is reached to the barrier's gap bound; allow for round-off on top.
constexpr double kLogDetTol = 1e-7;

TEST(Mvie, UnitCubeGivesUnitBall) {
  const Polytope cube = Polytope::Box(-Vec3::Ones(), Vec3::Ones());
  const MvieResult r = SolveMvie(cube, Vec3(0.3, -0.2, 0.5));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.ellipsoid.LogDet(), 0.0, kLogDetTol);
  EXPECT_LT(r.ellipsoid.d.norm(), 1e-6);
  EXPECT_LT((r.ellipsoid.C - Mat3::Identity()).norm(), 1e-5);
}

TEST(Mvie, BoxGivesAxisAlignedSemiAxes) {
  const Polytope box =
      Polytope::Box(Vec3(-1, -2, -3) + Vec3(5, 5, 5), Vec3(1, 2, 3) + Vec3(5, 5, 5));
  const MvieResult r = SolveMvie(box, Vec3(5, 5, 5));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.ellipsoid.LogDet(), std::log(6.0), kLogDetTol);
  EXPECT_LT((r.ellipsoid.C - Vec3(1, 2, 3).asDiagonal().toDenseMatrix()).norm(), 1e-5);
  EXPECT_LT((r.ellipsoid.d - Vec3(5, 5, 5)).norm(), 1e-6);
}

//        /\        A regular tetrahedron: its inscribed ellipsoid is the insphere,
//       /  \       radius = edge / sqrt(24).
//      /____\      .
TEST(Mvie, RegularTetrahedronGivesInsphere) {
  const Vec3 v[4] = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  Polytope P;
  for (int i = 0; i < 4; ++i) {
    const Vec3 n = -v[i].normalized();  // the face opposite vertex i
    const Vec3& on_face = v[(i + 1) % 4];
    P.AddFace(n, n.dot(on_face));
  }
  const double edge = (v[0] - v[1]).norm();
  const MvieResult r = SolveMvie(P, Vec3(0.1, 0.0, -0.1));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.ellipsoid.LogDet(), 3.0 * std::log(edge / std::sqrt(24.0)), kLogDetTol);
}

// MVIE is affine-equivariant: for T x = M x + c, log det grows by log |det M| and the centre
// maps through T.
TEST(Mvie, AffineEquivariance) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 30; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 15);
    Mat3 M;
    for (int i = 0; i < 9; ++i) M(i) = n(rng);
    M += 2.0 * Mat3::Identity();
    if (std::abs(M.determinant()) < 0.2) continue;
    const Vec3 c = test::Draw3(n, rng);
    // T(P) = {y | A M^-1 (y - c) <= b}.
    const Mat3 Minv = M.inverse();
    const Polytope::MatrixX3 A2 = P.A() * Minv;
    const Eigen::VectorXd b2 = P.b() + A2 * c;
    const Polytope TP(A2, b2);
    const MvieResult r1 = SolveMvie(P, Vec3::Zero());
    const MvieResult r2 = SolveMvie(TP, c);
    ASSERT_TRUE(r1.converged && r2.converged) << r1.message << " / " << r2.message;
    EXPECT_NEAR(r2.ellipsoid.LogDet(), r1.ellipsoid.LogDet() + std::log(std::abs(M.determinant())),
                1e-6)
        << "trial " << trial;
    EXPECT_LT((r2.ellipsoid.d - (M * r1.ellipsoid.d + c)).norm(), 1e-5) << "trial " << trial;
  }
}

// The ellipsoid lies inside the polytope: sampled surface points satisfy A x <= b.
TEST(Mvie, EllipsoidInsidePolytope) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 5 + trial);
    const MvieResult r = SolveMvie(P, Vec3::Zero());
    ASSERT_TRUE(r.converged) << r.message;
    // Support function check is exact: max over the ellipsoid of a.x is |C a| + a.d.
    for (int i = 0; i < P.num_faces(); ++i) {
      const Vec3 a = P.A().row(i).transpose();
      EXPECT_LE((r.ellipsoid.C * a).norm() + a.dot(r.ellipsoid.d), P.b()(i) + 1e-9);
    }
    for (int s = 0; s < 200; ++s) {
      Vec3 u = test::Draw3(n, rng);
      u.normalize();
      EXPECT_TRUE(P.Contains(r.ellipsoid.C * u + r.ellipsoid.d, 1e-9));
    }
    // C is symmetric positive definite.
    EXPECT_LT((r.ellipsoid.C - r.ellipsoid.C.transpose()).norm(), 1e-12);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat3>(r.ellipsoid.C).eigenvalues().minCoeff(), 0.0);
  }
}

// A warm start from a poor ellipsoid converges to the same optimum as a cold start.
TEST(Mvie, WarmStartReachesSameOptimum) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 20);
    const MvieResult cold = SolveMvie(P, Vec3::Zero());
    Ellipsoid bad;
    bad.C = 5.0 * Mat3::Identity();  // far too large: must be shrunk into P first
    bad.d = Vec3::Zero();
    const MvieResult warm = SolveMvie(P, Vec3::Zero(), {}, &bad);
    ASSERT_TRUE(cold.converged && warm.converged);
    EXPECT_NEAR(cold.ellipsoid.LogDet(), warm.ellipsoid.LogDet(), kLogDetTol);
  }
}

// A loose solve's gap bound holds against the tight optimum, and a tight solve warm-started from
// the loose one (the IRIS rounds' polish) reaches that optimum in fewer Newton steps than a cold
// start: a start strictly inside is kept, not shrunk off the central path.
TEST(Mvie, LooseSolveBoundsItsGapAndWarmsAPolish) {
  std::mt19937_64 rng(31);
  MvieOptions loose;
  loose.gap_tolerance = 0.2;
  int cold_steps = 0, polish_steps = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 20);
    const MvieResult l = SolveMvie(P, Vec3::Zero(), loose);
    const MvieResult cold = SolveMvie(P, Vec3::Zero());
    ASSERT_TRUE(l.converged && cold.converged) << l.message << " / " << cold.message;
    const double shortfall = cold.ellipsoid.LogDet() - l.ellipsoid.LogDet();
    EXPECT_GE(shortfall, -kLogDetTol);
    EXPECT_LE(shortfall, l.gap_bound + kLogDetTol);
    EXPECT_LE(l.gap_bound, loose.gap_tolerance);
    const MvieResult polish = SolveMvie(P, Vec3::Zero(), {}, &l.ellipsoid);
    ASSERT_TRUE(polish.converged) << polish.message;
    EXPECT_NEAR(polish.ellipsoid.LogDet(), cold.ellipsoid.LogDet(), kLogDetTol);
    cold_steps += cold.newton_iterations;
    polish_steps += polish.newton_iterations;
  }
  EXPECT_LT(polish_steps, cold_steps * 3 / 4) << polish_steps << " against " << cold_steps;
}

// Stretched polytopes (axes up to 1000:1) of 4 to 63 faces at scales 1e-6 to 1e6, far from the
// origin: cold and warm (a small ball) starts converge to 1e-2 and to 1e-9 (the finest allowed),
// the ellipsoid inside, and every answer within its tolerance of the best of them (the gap bound
// holds). At 1e-9 with many faces the last stage can meet a Newton step without descent at machine
// precision; its gap bound then decides (such a stop was a failure before: about 1 in 150).
TEST(Mvie, BoxesFromTinyToHuge) {
  // The ball of a cube of half side s has log det 3 log s, from 1e-100 to 1e100 (the range the
  // solver has reached since its Eigen factorisation; beyond it s^2 - |C a|^2 leaves doubles).
  for (const double s : {1e-100, 1e-50, 1.0, 1e50, 1e100}) {
    const Vec3 centre = Vec3(3.0, -2.0, 1.0) * s;
    const Polytope P = Polytope::Box(centre - Vec3::Constant(s), centre + Vec3::Constant(s));
    const MvieResult r = SolveMvie(P, centre);
    ASSERT_TRUE(r.converged) << "half side " << s << ": " << r.message;
    EXPECT_NEAR(r.ellipsoid.LogDet(), 3.0 * std::log(s), 1e-6 * (1.0 + std::abs(std::log(s))))
        << "half side " << s;
    EXPECT_LE((r.ellipsoid.d - centre).norm(), 1e-6 * s) << "half side " << s;
  }
}

TEST(Mvie, ConvergesOnStretchedPolytopesAtEveryScale) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 400; ++trial) {
    const int faces = 4 + static_cast<int>(u(rng) * 60);
    const double scale = std::pow(10.0, -6 + 12 * u(rng));
    const Vec3 stretch(std::pow(10.0, 3 * u(rng)), std::pow(10.0, 2 * u(rng)), 1.0);
    const Vec3 centre = 100 * scale * test::Draw3(n, rng);
    Polytope P = Polytope::Box(centre - scale * stretch, centre + scale * stretch);
    for (int i = 0; i < faces; ++i) {
      const Vec3 a = test::Draw3(n, rng).cwiseQuotient(stretch).normalized();
      P.AddFace(a, a.dot(centre) + scale * (0.05 + 2 * u(rng)) * a.cwiseProduct(stretch).norm());
    }
    Ellipsoid ball;
    ball.C = scale * 1e-3 * Mat3::Identity();
    ball.d = centre;
    std::vector<std::pair<double, double>> answers;  // (tolerance, log det)
    for (const double tolerance : {1e-2, 1e-9}) {
      MvieOptions options;
      options.gap_tolerance = tolerance;
      for (const Ellipsoid* start : std::initializer_list<const Ellipsoid*>{nullptr, &ball}) {
        const MvieResult r = SolveMvie(P, centre, options, start);
        ASSERT_TRUE(r.converged) << "trial " << trial << ", " << faces << " faces, scale " << scale
                                 << ", tolerance " << tolerance << ": " << r.message;
        for (int i = 0; i < P.num_faces(); ++i) {
          const Vec3 a = P.A().row(i).transpose();
          EXPECT_LE((r.ellipsoid.C * a).norm() + a.dot(r.ellipsoid.d),
                    P.b()(i) + 1e-9 * (std::abs(P.b()(i)) + scale));
        }
        answers.emplace_back(tolerance, r.ellipsoid.LogDet());
      }
    }
    double best = -std::numeric_limits<double>::infinity();
    for (const auto& [tolerance, log_det] : answers) best = std::max(best, log_det);
    for (const auto& [tolerance, log_det] : answers) {
      EXPECT_GE(log_det, best - tolerance - 1e-10 * (1.0 + std::abs(best)))
          << "trial " << trial << ", tolerance " << tolerance;
    }
  }
}

TEST(Mvie, BadInputIsAStatusNotACrash) {
  const Polytope cube = Polytope::Box(-Vec3::Ones(), Vec3::Ones());
  const MvieResult outside = SolveMvie(cube, Vec3(2, 0, 0));
  EXPECT_FALSE(outside.converged);
  EXPECT_NE(outside.message.find("not strictly inside"), std::string::npos) << outside.message;

  Polytope half;  // a single half-space: unbounded
  half.AddFace(Vec3(1, 0, 0), 1.0);
  EXPECT_FALSE(SolveMvie(half, Vec3::Zero()).converged);

  Polytope slab = Polytope::Box(-Vec3::Ones(), Vec3::Ones());
  slab.AddFace(Vec3(1, 0, 0), -0.5);   // empties the box together with x >= -1? no: x <= -0.5
  slab.AddFace(Vec3(-1, 0, 0), -0.5);  // x >= 0.5: now empty
  EXPECT_FALSE(SolveMvie(slab, Vec3::Zero()).converged);
}

TEST(Mvie, UnboundedDirectionIsReported) {
  // Four faces bounding x, y and z from one side only along z: an infinite prism.
  Polytope prism;
  prism.AddFace(Vec3(1, 0, 0), 1.0);
  prism.AddFace(Vec3(-1, 0, 0), 1.0);
  prism.AddFace(Vec3(0, 1, 0), 1.0);
  prism.AddFace(Vec3(0, -1, 0), 1.0);
  const MvieResult r = SolveMvie(prism, Vec3::Zero());
  EXPECT_FALSE(r.converged);
}

TEST(Mvie, OptionsAreValidated) {
  MvieOptions o;
  o.gap_tolerance = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "mvie.gap_tolerance = 0");
  o.gap_tolerance = 1e-10;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "beyond double precision");
  o.gap_tolerance = 1e-9;
  o.Validate();
  o = MvieOptions();
  o.max_newton_iterations = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "max_newton_iterations >= 1");
}

}  // namespace
}  // namespace navspace
