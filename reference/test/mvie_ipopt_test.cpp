#include "navspace/reference/mvie_ipopt.h"

#include <IpIpoptApplication.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "mvie_ipopt_internal.h"
#include "navspace/core/error.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace::reference {
namespace {

// Ipopt stops at tol = 1e-10 on the scaled KKT error; the solution of this strongly convex,
// regular problem moves linearly with that residual, so 1e-7 leaves three orders of margin.
constexpr double kSolutionTol = 1e-7;
// Faces may be overshot by constr_viol_tol = 1e-10 before the clean-up; sampled surface points
// add rounding of C u + d only.
constexpr double kFeasibilityTol = 1e-7;
// The affine test compounds two solves and a map with condition number up to 16.
constexpr double kAffineTol = 1e-6;

Mat3 RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double z = n(rng), y = n(rng), x = n(rng), w = n(rng);  // in GCC's order, as tuned
  Eigen::Quaterniond q(w, x, y, z);
  return q.normalized().toRotationMatrix();
}

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return test::Draw3(n, rng).normalized();
}

// `num_planes` random tangent planes of the sphere (centre, radius), intersected with the cube of
// half-width 3 radius about the centre, so the set is bounded and the centre inside.
Polytope RandomTangentPolytope(std::mt19937& rng, const Vec3& centre, double radius,
                               int num_planes) {
  Polytope P =
      Polytope::Box(centre - Vec3::Constant(3 * radius), centre + Vec3::Constant(3 * radius));
  for (int k = 0; k < num_planes; ++k) {
    const Vec3 a = RandomUnit(rng);
    P.AddFace(a, a.dot(centre) + radius);
  }
  return P;
}

// The box R [-h, h] + c: faces +-(R e_k) . (x - c) <= h_k.
Polytope RotatedBox(const Mat3& R, const Vec3& h, const Vec3& c) {
  Polytope P;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = R.col(k);
    P.AddFace(a, h(k) + a.dot(c));
    P.AddFace(-a, h(k) - a.dot(c));
  }
  return P;
}

void ExpectEllipsoidNear(const Ellipsoid& E, const Mat3& C, const Vec3& d, double tol) {
  EXPECT_LT((E.C - C).cwiseAbs().maxCoeff(), tol) << "C =\n" << E.C << "\nexpected\n" << C;
  EXPECT_LT((E.d - d).cwiseAbs().maxCoeff(), tol) << "d = " << E.d.transpose();
}

TEST(MvieIpopt, UnitCubeGivesUnitBall) {
  const Polytope cube = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const MvieResult r = SolveMvieIpopt(cube, Vec3(0.3, -0.2, 0.5));
  ASSERT_TRUE(r.converged) << r.message;
  ExpectEllipsoidNear(r.ellipsoid, Mat3::Identity(), Vec3::Zero(), kSolutionTol);
  EXPECT_NEAR(r.ellipsoid.LogDet(), 0.0, kSolutionTol);
  EXPECT_GT(r.newton_iterations, 0);
  EXPECT_GE(r.gap_bound, 0.0);
  EXPECT_LT(r.gap_bound, 1e-6);
  EXPECT_NE(r.message.find("Solve_Succeeded"), std::string::npos) << r.message;
}

// The inscribed ellipsoid of a box has the box's half-extents as semi-axes along its axes.
TEST(MvieIpopt, BoxGivesAxisAlignedEllipsoid) {
  const Polytope box = Polytope::Box(Vec3(-1, -2, -3), Vec3(1, 2, 3));
  const MvieResult r = SolveMvieIpopt(box, Vec3(0.9, 1.5, -2.0));
  ASSERT_TRUE(r.converged) << r.message;
  ExpectEllipsoidNear(r.ellipsoid, Vec3(1, 2, 3).asDiagonal(), Vec3::Zero(), kSolutionTol);
  EXPECT_NEAR(r.ellipsoid.LogDet(), std::log(6.0), kSolutionTol);
}

TEST(MvieIpopt, RotatedBoxGivesRotatedEllipsoid) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Mat3 R = RandomRotation(rng);
    const Vec3 h(0.5 + trial, 2.0, 1.0 + 0.3 * trial);
    const Vec3 c(1.0, -2.0, 0.5 * trial);
    const Polytope P = RotatedBox(R, h, c);
    const MvieResult r = SolveMvieIpopt(P, c + R * (0.5 * h));
    ASSERT_TRUE(r.converged) << r.message;
    ExpectEllipsoidNear(r.ellipsoid, R * h.asDiagonal() * R.transpose(), c, kSolutionTol);
  }
}

// Regular tetrahedron: alternate corners v_k of the cube [-1, 1]^3, scaled by s, shifted by c.
// The face opposite v_k has outward normal -v_k / |v_k| and lies at distance s / sqrt(3) from c.
// Edge L = 2 sqrt(2) s, inradius L / sqrt(24) = s / sqrt(3); the MVIE of a regular simplex is
// its inscribed ball (the symmetry group fixes only balls about c).
TEST(MvieIpopt, RegularTetrahedronGivesInscribedBall) {
  const double s = 1.7;
  const Vec3 c(0.4, -1.0, 2.0);
  const Vec3 v[4] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  Polytope P;
  for (const Vec3& vk : v) {
    const Vec3 a = -vk.normalized();
    P.AddFace(a, a.dot(c) + s / std::sqrt(3.0));
  }
  const double edge = (s * (v[0] - v[1])).norm();
  const double inradius = edge / std::sqrt(24.0);
  const MvieResult r = SolveMvieIpopt(P, c + Vec3(0.1, 0.2, -0.1));
  ASSERT_TRUE(r.converged) << r.message;
  ExpectEllipsoidNear(r.ellipsoid, inradius * Mat3::Identity(), c, kSolutionTol);
  EXPECT_NEAR(r.ellipsoid.LogDet(), 3.0 * std::log(inradius), kSolutionTol);
}

// MVIE commutes with affine maps T x = M x + c: MVIE(T P) = T MVIE(P). With C' the new shape
// matrix, C'^2 = M C^2 M^T (same image of the unit ball), log det C' = log det C + log|det M|,
// and d' = M d + c.
TEST(MvieIpopt, AffineInvariance) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 centre = test::Draw3(u, rng);
    const Polytope P = RandomTangentPolytope(rng, centre, scale(rng), 20);
    // Drawn in GCC's order (right to left), as tuned.
    const Mat3 right = RandomRotation(rng);
    const Vec3 scales = test::Draw3(scale, rng);
    Mat3 M = RandomRotation(rng) * scales.asDiagonal() * right;
    if (trial % 2 == 1) M.col(0) *= -1.0;  // orientation-reversing maps too
    const Vec3 c = test::Draw3(u, rng);

    // T P = {y | A M^-1 y <= b + A M^-1 c}; the Polytope constructor renormalizes rows.
    const Polytope::MatrixX3 A2 = P.A() * M.inverse();
    const Eigen::VectorXd b2 = P.b() + A2 * c;
    const Polytope TP(A2, b2);

    const MvieResult r = SolveMvieIpopt(P, centre);
    const MvieResult r2 = SolveMvieIpopt(TP, M * centre + c);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_TRUE(r2.converged) << r2.message;
    EXPECT_NEAR(r2.ellipsoid.LogDet(), r.ellipsoid.LogDet() + std::log(std::abs(M.determinant())),
                kAffineTol);
    EXPECT_LT((r2.ellipsoid.d - (M * r.ellipsoid.d + c)).cwiseAbs().maxCoeff(), kAffineTol);
    const Mat3 C = r.ellipsoid.C;
    const Mat3 C2 = r2.ellipsoid.C;
    EXPECT_LT((C2 * C2 - M * C * C * M.transpose()).cwiseAbs().maxCoeff(), kAffineTol);
  }
}

// Every point of the returned ellipsoid's surface satisfies A x <= b.
TEST(MvieIpopt, EllipsoidIsInsidePolytope) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::uniform_real_distribution<double> radius(0.2, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 centre = test::Draw3(u, rng);
    const Polytope P = RandomTangentPolytope(rng, centre, radius(rng), 20);
    const MvieResult r = SolveMvieIpopt(P, centre);
    ASSERT_TRUE(r.converged) << r.message;
    double worst = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 1000; ++k) {
      worst = std::max(worst, P.SignedViolation(r.ellipsoid.C * RandomUnit(rng) + r.ellipsoid.d));
    }
    EXPECT_LE(worst, kFeasibilityTol) << "trial " << trial;
    // Maximal: the ellipsoid touches the boundary (some support value equals b_i).
    double touch = std::numeric_limits<double>::infinity();
    for (int i = 0; i < P.num_faces(); ++i) {
      const Vec3 a = P.A().row(i).transpose();
      touch = std::min(touch, P.b()(i) - a.dot(r.ellipsoid.d) - (r.ellipsoid.C * a).norm());
    }
    EXPECT_NEAR(touch, 0.0, kSolutionTol);
  }
}

TEST(MvieIpopt, EmptyPolytopeIsAResult) {
  const MvieResult r = SolveMvieIpopt(Polytope(), Vec3::Zero());
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("0 faces"), std::string::npos) << r.message;
}

TEST(MvieIpopt, StartOutsideOrOnBoundaryIsAResult) {
  const Polytope cube = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  for (const Vec3& p :
       {Vec3(2, 0, 0), Vec3(1, 0, 0), Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0)}) {
    const MvieResult r = SolveMvieIpopt(cube, p);
    EXPECT_FALSE(r.converged) << p.transpose();
    EXPECT_NE(r.message.find("not strictly inside"), std::string::npos) << r.message;
  }
  // Infeasible faces (x <= -1 and x >= 1): no start point can be inside.
  Polytope empty = cube;
  empty.AddFace(Vec3(1, 0, 0), -1.0);
  empty.AddFace(Vec3(-1, 0, 0), -1.0);
  EXPECT_FALSE(SolveMvieIpopt(empty, Vec3::Zero()).converged);
}

// Unbounded sets have no MVIE, and Ipopt would report success once C is stretched far enough
// that the gradient of log det is below tol; they are caught before Ipopt runs.
//   slab |x|, |y| <= 1 (open along z), and the cone x, y, z <= 1, x + y + z <= 2 (open along -1).
TEST(MvieIpopt, UnboundedPolytopeIsAResult) {
  Polytope slab;
  slab.AddFace(Vec3(1, 0, 0), 1.0);
  slab.AddFace(Vec3(-1, 0, 0), 1.0);
  slab.AddFace(Vec3(0, 1, 0), 1.0);
  slab.AddFace(Vec3(0, -1, 0), 1.0);
  Polytope cone;
  cone.AddFace(Vec3(1, 0, 0), 1.0);
  cone.AddFace(Vec3(0, 1, 0), 1.0);
  cone.AddFace(Vec3(0, 0, 1), 1.0);
  cone.AddFace(Vec3(1, 1, 1), 2.0);
  for (const Polytope& P : {slab, cone}) {
    const MvieResult r = SolveMvieIpopt(P, Vec3::Zero());
    EXPECT_FALSE(r.converged) << r.message;
    EXPECT_NE(r.message.find("unbounded"), std::string::npos) << r.message;
  }
  // Closing the cone with x + y + z >= -3 makes it a simplex, which solves.
  cone.AddFace(Vec3(-1, -1, -1), 3.0);
  EXPECT_TRUE(SolveMvieIpopt(cone, Vec3::Zero()).converged);
}

TEST(MvieIpopt, IterationLimitIsReported) {
  std::mt19937 rng(9);
  const Polytope P = RandomTangentPolytope(rng, Vec3::Zero(), 1.0, 20);
  MvieIpoptOptions options;
  options.max_iterations = 2;
  const MvieResult r = SolveMvieIpopt(P, Vec3::Zero(), options);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << r.message;
  // Even an unfinished iterate is returned inside P.
  EXPECT_LE(P.SignedViolation(r.ellipsoid.d), 0.0);
}

TEST(MvieIpopt, OptionsOutOfRangeThrow) {
  const Polytope cube = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  MvieIpoptOptions o;
  o.tolerance = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(SolveMvieIpopt(cube, Vec3::Zero(), o), OptionError,
                                "mvie_ipopt.tolerance = 0. Violated constraint: 0 < tolerance");
  o.tolerance = std::numeric_limits<double>::quiet_NaN();
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "mvie_ipopt.tolerance = nan");
  o = {};
  o.max_iterations = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError,
                                "mvie_ipopt.max_iterations = 0. Violated constraint");
  o = {};
  o.print_level = 13;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError,
                                "mvie_ipopt.print_level = 13. Violated constraint: 0 <= ");
  EXPECT_NO_THROW(MvieIpoptOptions{}.Validate());
}

// Concurrent callers are serialized (MUMPS state is global) and get the serial answers.
TEST(MvieIpopt, ConcurrentCallsMatchSerial) {
  std::mt19937 rng(13);
  std::vector<Polytope> polytopes;
  for (int k = 0; k < 8; ++k) {
    polytopes.push_back(RandomTangentPolytope(rng, Vec3::Zero(), 1.0, 20));
  }
  std::vector<MvieResult> serial, parallel(polytopes.size());
  for (const Polytope& P : polytopes) serial.push_back(SolveMvieIpopt(P, Vec3::Zero()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t k = t; k < polytopes.size(); k += 4) {
        parallel[k] = SolveMvieIpopt(polytopes[k], Vec3::Zero());
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (size_t k = 0; k < polytopes.size(); ++k) {
    ASSERT_TRUE(parallel[k].converged) << parallel[k].message;
    EXPECT_EQ(parallel[k].ellipsoid.C, serial[k].ellipsoid.C);
    EXPECT_EQ(parallel[k].ellipsoid.d, serial[k].ellipsoid.d);
  }
}

// Ipopt's own derivative checker (gradient, Jacobian, and the Hessians of the objective and of
// every constraint) at a generic point, C full and d off-centre, reports no error.
TEST(MvieIpopt, DerivativeCheckerFindsNoErrors) {
  std::mt19937 rng(2);
  const Polytope P = RandomTangentPolytope(rng, Vec3(0.5, -0.3, 0.2), 1.0, 12);
  const Mat3 R = RandomRotation(rng);
  const Mat3 C0 = R * Vec3(0.3, 0.5, 0.7).asDiagonal() * R.transpose();
  Ipopt::SmartPtr<internal::MvieTnlp> tnlp = new internal::MvieTnlp(P, C0, Vec3(0.6, -0.2, 0.1));
  const std::string log = test::ScratchDir("derivatives") + "/ipopt.out";
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("derivative_test", "second-order");
  app->Options()->SetNumericValue("derivative_test_tol", 1e-6);
  app->Options()->SetNumericValue("point_perturbation_radius", 0.0);
  app->Options()->SetIntegerValue("max_iter", 0);
  app->Options()->SetStringValue("output_file", log);
  app->Options()->SetIntegerValue("file_print_level", 5);
  ASSERT_EQ(app->Initialize(""), Ipopt::Solve_Succeeded);
  app->OptimizeTNLP(tnlp);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("No errors detected by derivative checker"), std::string::npos)
      << text.str().substr(0, 20000);
}

}  // namespace
}  // namespace navspace::reference
