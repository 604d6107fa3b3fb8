#include "navspace/geometry/chebyshev.h"

#include <gtest/gtest.h>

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
}

}  // namespace
}  // namespace navspace
