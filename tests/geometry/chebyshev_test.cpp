#include "navspace/geometry/chebyshev.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>

#include "geometry/random_polytopes.h"
#include "navspace/pipeline/build.h"
#include "navspace/world/synthetic_world.h"
#include "random_draws.h"

namespace navspace {
namespace {

TEST(Chebyshev, BoxRadiusIsSmallestHalfExtent) {
  const Polytope box = Polytope::Box(Vec3(0, 0, 0), Vec3(4, 2, 6));
  const ChebyshevBall ball = ComputeChebyshevBall(box, Vec3(10, 10, 10));
  ASSERT_TRUE(ball.ok);
  EXPECT_NEAR(ball.radius, 1.0, 1e-7);
  EXPECT_NEAR(ball.center.y(), 1.0, 1e-6);
}

//   +-----+             Two unit boxes shifted by 1.5 along x overlap in a slab of width 0.5:
//   |  +--+--+          Chebyshev radius of the intersection 0.25. Shifted by 2.5 they are
//   +--+--+  |          0.5 apart: radius -0.25 (empty).
//      +-----+
TEST(Chebyshev, IntersectionDepthAndEmptiness) {
  const Polytope a = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const Polytope b = Polytope::Box(Vec3(0.5, -1, -1), Vec3(2.5, 1, 1));
  const ChebyshevBall overlap = ComputeIntersectionBall(a, b, Vec3::Zero());
  ASSERT_TRUE(overlap.ok);
  EXPECT_NEAR(overlap.radius, 0.25, 1e-7);
  EXPECT_TRUE(a.Contains(overlap.center) && b.Contains(overlap.center));

  const Polytope c = Polytope::Box(Vec3(1.5, -1, -1), Vec3(3.5, 1, 1));
  const ChebyshevBall apart = ComputeIntersectionBall(a, c, Vec3::Zero());
  ASSERT_TRUE(apart.ok);
  EXPECT_NEAR(apart.radius, -0.25, 1e-7);
}

// The radius is optimal: no random point inside does better, and the centre achieves it.
TEST(Chebyshev, OptimalAgainstSampling) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 12);
    const ChebyshevBall ball = ComputeChebyshevBall(P, test::Draw3(u, rng));
    ASSERT_TRUE(ball.ok);
    EXPECT_NEAR(-P.SignedViolation(ball.center), ball.radius, 1e-12);
    for (int s = 0; s < 2000; ++s) {
      EXPECT_LE(-P.SignedViolation(test::Draw3(u, rng)), ball.radius + 1e-8);
    }
  }
}

// The early-exit decision agrees with the full solve on both sides of the threshold.
TEST(Chebyshev, IntersectionDeeperThanDecidesBothWays) {
  const Polytope a = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const Polytope b = Polytope::Box(Vec3(0.5, -1, -1), Vec3(2.5, 1, 1));  // overlap radius 0.25
  const Polytope c = Polytope::Box(Vec3(1.5, -1, -1), Vec3(3.5, 1, 1));  // 0.5 apart
  EXPECT_TRUE(IntersectionDeeperThan(a, b, Vec3::Zero(), 0.2));
  EXPECT_TRUE(IntersectionDeeperThan(a, b, Vec3(5, 5, 5), 0.2499));
  EXPECT_FALSE(IntersectionDeeperThan(a, b, Vec3::Zero(), 0.2501));
  EXPECT_FALSE(IntersectionDeeperThan(a, c, Vec3::Zero(), 0.0));
  EXPECT_FALSE(IntersectionDeeperThan(a, c, Vec3::Zero(), 1e-9));
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 30; ++trial) {
    const Polytope p = test::RandomPolytope(&rng, 10);
    const Polytope q = test::RandomPolytope(&rng, 10, Vec3(2.0, 0.5, 0.0));
    const double r = ComputeIntersectionBall(p, q, Vec3::Zero()).radius;
    if (std::abs(r) < 1e-6) continue;
    EXPECT_EQ(IntersectionDeeperThan(p, q, Vec3::Zero(), 0.0), r > 0.0) << "trial " << trial;
  }
}

// Every overlap of a built map, eroded as a planner erodes it, from guesses between the seeds:
// the barrier's value rounds at large t, which once stalled it uncentred and sent it to its
// iteration limit ("not ok") on pairs that overlap by half a metre.
TEST(Chebyshev, OverlapsOfABuiltMapAreFoundFromAnyGuess) {
  const SyntheticWorld w = MakeBuiltInWorld("two_loops");
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory);
  auto eroded = [&](int i, double by) {
    const Polytope& P = map.regions[i].polytope;
    return Polytope(P.A(), P.b() - Eigen::VectorXd::Constant(P.b().size(), by));
  };
  int deep = 0;
  for (const auto& [i, j] : map.adjacency) {
    const Polytope P = eroded(i, 0.05002), Q = eroded(j, 0.05002);
    const Vec3 mid = 0.5 * (map.regions[i].seed + map.regions[j].seed);
    for (const Vec3& guess : {mid, map.regions[i].seed, map.regions[j].seed}) {
      const ChebyshevBall ball = ComputeIntersectionBall(P, Q, guess);
      ASSERT_TRUE(ball.ok) << i << " " << j;
      deep += ball.radius > 0.1;
    }
  }
  EXPECT_GT(deep, 100);
}

TEST(Chebyshev, UnboundedIsNotOk) {
  Polytope half;
  half.AddFace(Vec3(0, 0, 1), 0.0);
  EXPECT_FALSE(ComputeChebyshevBall(half, Vec3::Zero()).ok);
  // A slab has a largest ball (of its half width) but unboundedly many centres; a prism open
  // along z likewise (its normals span only the plane): both are answered.
  Polytope slab;
  slab.AddFace(Vec3(0, 0, 1), 1.0);
  slab.AddFace(Vec3(0, 0, -1), 1.0);
  const ChebyshevBall s = ComputeChebyshevBall(slab, Vec3(5, 5, 0.5));
  if (s.ok) EXPECT_NEAR(s.radius, 1.0, 1e-9);
  Polytope prism;
  for (int k = 0; k < 3; ++k) {
    const double angle = 2.0 * M_PI * k / 3.0;
    prism.AddFace(Vec3(std::cos(angle), std::sin(angle), 0.0), 1.0);
  }
  const ChebyshevBall p = ComputeChebyshevBall(prism, Vec3(0.1, 0.0, 7.0));
  ASSERT_TRUE(p.ok);
  EXPECT_NEAR(p.radius, 1.0, 1e-9);
  EXPECT_NEAR(p.center.head<2>().norm(), 0.0, 1e-9);
}

// The exact optimum, against brute force: the LP's optimum is a vertex of (x, r) space where four
// faces are tight (a_i . x + r = b_i); the largest feasible r over every 4-subset is the answer.
// On random polytopes with up to 12 faces, about a far-away origin too, and on degenerate ones
// (a cube with repeated and touching faces, where many 4-subsets tie).
TEST(Chebyshev, RadiusIsTheBruteForceOptimum) {
  auto brute = [](const Polytope& P) {
    const int m = P.num_faces();
    double best = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j)
        for (int k = j + 1; k < m; ++k)
          for (int l = k + 1; l < m; ++l) {
            Eigen::Matrix4d M;
            Eigen::Vector4d rhs;
            int row = 0;
            for (const int f : {i, j, k, l}) {
              M.row(row) << P.A().row(f), 1.0;
              rhs(row++) = P.b()(f);
            }
            const Eigen::FullPivLU<Eigen::Matrix4d> lu(M);
            if (lu.rank() < 4) continue;
            const Eigen::Vector4d y = lu.solve(rhs);
            const double slack = (P.b() - P.A() * y.head<3>()).minCoeff() - y(3);
            if (slack > -1e-9 * (1.0 + y.cwiseAbs().maxCoeff())) best = std::max(best, y(3));
          }
    return best;
  };
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 120; ++trial) {
    const int faces = 2 + trial % 7;
    const Vec3 centre = trial % 3 == 0 ? Vec3(4e5, -3e5, 120.0) : Vec3::Zero();
    const Polytope P = test::RandomPolytope(&rng, faces, centre);
    const ChebyshevBall ball = ComputeChebyshevBall(P, centre + Vec3(0.1, -0.2, 0.05));
    ASSERT_TRUE(ball.ok) << trial;
    const double tol = 1e-9 * (1.0 + 1e-4 * centre.norm());
    EXPECT_NEAR(ball.radius, brute(Polytope(P.A(), P.b() - P.A() * centre)), tol) << trial;
    EXPECT_GE(-P.SignedViolation(ball.center), ball.radius - tol) << trial;
  }
  // Degenerate: the unit cube with each face twice and a face through an edge, so that every
  // optimal basis is degenerate.
  Polytope cube = Polytope::Box(Vec3::Constant(-1.0), Vec3::Constant(1.0));
  const Polytope twice = cube;
  for (int f = 0; f < twice.num_faces(); ++f) cube.AddFace(twice.A().row(f), twice.b()(f));
  cube.AddFace(Vec3(1, 1, 0).normalized(), std::sqrt(2.0));
  const ChebyshevBall c = ComputeChebyshevBall(cube, Vec3(0.9, -0.9, 0.3));
  ASSERT_TRUE(c.ok);
  EXPECT_NEAR(c.radius, 1.0, 1e-12);
  EXPECT_NEAR(c.center.norm(), 0.0, 1e-12);
  // An empty intersection: the negative radius is how far the most violated face is.
  const ChebyshevBall empty =
      ComputeIntersectionBall(Polytope::Box(Vec3(0, 0, 0), Vec3(1, 1, 1)),
                              Polytope::Box(Vec3(3, 0, 0), Vec3(4, 1, 1)), Vec3(2, 0.5, 0.5));
  ASSERT_TRUE(empty.ok);
  EXPECT_NEAR(empty.radius, -1.0, 1e-12);
}

}  // namespace
}  // namespace navspace
