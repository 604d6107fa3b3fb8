// The fast inscribed-ellipsoid solver (navspace::SolveMvie) matches the Ipopt formulation to
// 1e-6 relative in log det on random polytopes, and its ellipsoid is the same one.
#include <gtest/gtest.h>

#include <random>

#include "geometry/random_polytopes.h"
#include "navspace/geometry/mvie.h"
#include "navspace/reference/mvie_ipopt.h"
#include "random_draws.h"

namespace navspace {
namespace {

TEST(MvieCompare, FastSolverMatchesIpopt) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3 centre = 5.0 * test::Draw3(u, rng);
    const Polytope P = test::RandomPolytope(&rng, 4 + trial, centre, 0.1 + 0.5 * (trial % 3), 3.0);
    const MvieResult ours = SolveMvie(P, centre);
    const MvieResult ref = reference::SolveMvieIpopt(P, centre);
    ASSERT_TRUE(ours.converged) << ours.message;
    ASSERT_TRUE(ref.converged) << ref.message;
    const double a = ours.ellipsoid.LogDet(), b = ref.ellipsoid.LogDet();
    EXPECT_LE(std::abs(a - b), 1e-6 * std::max(1.0, std::abs(b))) << "trial " << trial;
    // The optimum is unique, so the ellipsoids agree too (looser: log det is flat at the top).
    EXPECT_LT((ours.ellipsoid.d - ref.ellipsoid.d).norm(), 1e-3) << "trial " << trial;
    EXPECT_LT((ours.ellipsoid.C - ref.ellipsoid.C).norm(), 1e-3) << "trial " << trial;
  }
}

}  // namespace
}  // namespace navspace
