// The corridor trajectory optimizer: Bezier algebra, the convex problem's derivatives against
// finite differences, the duration gradient against re-solving, and whole trajectories on the
// built-in worlds: inside the regions at every sample, within the limits, continuous, free of the
// kept points by FCL; and clear statuses for requests that cannot be met.
#include "navspace/trajectory/corridor.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "corridor_internal.h"
#include "navspace/core/error.h"
#include "navspace/fcl/point_cloud_checker.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/pipeline/build.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"
#include "navspace/world/synthetic_world.h"
#include "qcqp_internal.h"
#include "test_util.h"

namespace navspace::trajectory {
namespace {

BezierPiece RandomPiece(int degree, std::uint64_t seed, double duration) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BezierPiece p;
  p.duration = duration;
  for (int i = 0; i <= degree; ++i) p.control.emplace_back(u(rng), u(rng), u(rng));
  return p;
}

TEST(Bezier, DerivativesMatchFiniteDifferences) {
  const BezierPiece p = RandomPiece(7, 3, 1.7);
  const double h = 1e-5;
  for (double t : {0.1, 0.6, 1.3}) {
    for (int r = 0; r < 4; ++r) {
      const Vec3 fd = (p.Evaluate(t + h, r) - p.Evaluate(t - h, r)) / (2.0 * h);
      EXPECT_LT((p.Evaluate(t, r + 1) - fd).norm(), 1e-5 * (1.0 + fd.norm())) << t << " " << r;
    }
  }
  // The ends interpolate the end control points.
  EXPECT_LT((p.Evaluate(0.0) - p.control.front()).norm(), 1e-15);
  EXPECT_LT((p.Evaluate(p.duration) - p.control.back()).norm(), 1e-15);
  EXPECT_TRUE(p.DerivativeControl(8).empty());
  PiecewiseBezier curve;
  curve.pieces = {p, RandomPiece(7, 4, 0.5)};
  double local = 0.0;
  EXPECT_EQ(curve.PieceAt(1.9, &local), 1);
  EXPECT_NEAR(local, 0.2, 1e-12);
  EXPECT_NEAR(curve.Duration(), 2.2, 1e-15);
}

// integral_0^1 |p'''(u)|^2 du by Simpson against the quadratic form.
TEST(Bezier, SmoothnessFormIsTheIntegral) {
  for (int n : {5, 7, 9}) {
    for (int r : {3, 4}) {
      const BezierPiece p = RandomPiece(n, n + r, 1.0);
      double integral = 0.0;
      const int steps = 2000;
      for (int s = 0; s <= steps; ++s) {
        const double w = s == 0 || s == steps ? 1.0 : (s % 2 ? 4.0 : 2.0);
        integral += w * p.Evaluate(static_cast<double>(s) / steps, r).squaredNorm();
      }
      integral /= 3.0 * steps;
      const Eigen::MatrixXd Q = internal::SmoothnessForm(n, r);
      double form = 0.0;
      for (int a = 0; a < 3; ++a) {
        Eigen::VectorXd x(n + 1);
        for (int i = 0; i <= n; ++i) x(i) = p.control[i](a);
        form += x.dot(Q * x);
      }
      EXPECT_NEAR(form, integral, 1e-8 * integral) << n << " " << r;
    }
  }
}

// A box corridor: an L of three overlapping boxes (x then y), hand-made so every figure is known.
FreeSpaceMap LCorridor() {
  FreeSpaceMap map;
  const std::pair<Vec3, Vec3> boxes[] = {{Vec3(-0.5, -0.5, -0.5), Vec3(4.5, 0.5, 0.5)},
                                         {Vec3(3.5, -0.5, -0.5), Vec3(4.5, 4.5, 0.5)},
                                         {Vec3(3.5, 3.5, -0.5), Vec3(8.5, 4.5, 0.5)}};
  for (const auto& [lo, hi] : boxes) {
    Region r;
    r.id = static_cast<int>(map.regions.size());
    r.polytope = Polytope::Box(lo, hi);
    r.seed = 0.5 * (lo + hi);
    for (int i = 0; i < 8; ++i) {
      r.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                              i & 4 ? hi.z() : lo.z());
    }
    map.regions.push_back(r);
  }
  map.adjacency = {{0, 1}, {1, 2}};
  return map;
}

State At(const Vec3& p) {
  State s;
  s.position = p;
  return s;
}

// Cost gradient, row Jacobian and Lagrangian Hessian of the convex problem, as Ipopt gets them.
TEST(CorridorProblem, DerivativesMatchFiniteDifferences) {
  const FreeSpaceMap map = LCorridor();
  std::vector<Polytope> regions;
  for (const Region& r : map.regions) regions.push_back(r.polytope);
  CorridorOptions o;
  o.continuity = 3;
  State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  start.velocity = Vec3(0.3, 0.1, 0);
  const internal::CorridorProblem problem(regions, start, goal, o, 1e-6);
  std::vector<int> le, ne;
  const Eigen::VectorXd T = Eigen::Vector3d(2.0, 3.0, 2.5);
  const internal::Qcqp p = problem.Build(T, &le, &ne);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd x(p.num_vars);
  for (int i = 0; i < p.num_vars; ++i) x(i) = g(rng);
  const double h = 1e-6;
  Eigen::VectorXd grad;
  internal::QcqpCost(p, x, &grad);
  Eigen::MatrixXd J;
  const Eigen::VectorXd rows = internal::QcqpRows(p, x, &J);
  const int m = static_cast<int>(rows.size());
  Eigen::VectorXd lambda(m);
  for (int i = 0; i < m; ++i) lambda(i) = g(rng);
  const double sigma = 0.7;
  const Eigen::MatrixXd H = internal::QcqpLagrangianHessian(p, x, sigma, lambda);
  for (int j = 0; j < p.num_vars; j += 3) {
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    Eigen::VectorXd gp, gm;
    const double fd = (internal::QcqpCost(p, xp, &gp) - internal::QcqpCost(p, xm, &gm)) / (2 * h);
    EXPECT_NEAR(grad(j), fd, 1e-5 * (1.0 + std::abs(fd))) << j;
    Eigen::MatrixXd Jp, Jm;
    const Eigen::VectorXd col =
        (internal::QcqpRows(p, xp, &Jp) - internal::QcqpRows(p, xm, &Jm)) / (2 * h);
    EXPECT_LT((J.col(j) - col).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + col.cwiseAbs().maxCoeff()))
        << j;
    // Hessian column: the derivative of sigma grad f + J^T lambda.
    const Eigen::VectorXd hcol = (sigma * (gp - gm) + (Jp - Jm).transpose() * lambda) / (2 * h);
    EXPECT_LT((H.col(j) - hcol).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + hcol.cwiseAbs().maxCoeff()))
        << j;
  }
}

// The whole problem (durations as variables): at tau = log T it is the convex problem plus the
// time, and its gradient, Jacobian (log-durations included) and Lagrangian Hessian match finite
// differences.
TEST(CorridorProblem, WholeProblemDerivativesMatchFiniteDifferences) {
  const FreeSpaceMap map = LCorridor();
  std::vector<Polytope> regions;
  for (const Region& r : map.regions) regions.push_back(r.polytope);
  CorridorOptions o;
  o.continuity = 3;
  o.time_weight = 0.6;
  State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  start.velocity = Vec3(0.3, 0.1, 0);
  goal.acceleration = Vec3(0.0, -0.2, 0.1);
  const internal::CorridorProblem problem(regions, start, goal, o, 1e-6);
  const Eigen::VectorXd T = Eigen::Vector3d(2.0, 3.0, 2.5);
  std::vector<int> le, ne;
  const internal::Qcqp q = problem.Build(T, &le, &ne);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd x(q.num_vars);
  for (int i = 0; i < q.num_vars; ++i) x(i) = g(rng);
  const internal::FullProblem p = problem.BuildFull(T, x);
  const Eigen::VectorXd z = p.start;
  ASSERT_EQ(z.size(), q.num_vars + 3);
  // The same problem at these durations.
  EXPECT_NEAR(internal::FullCost(p, z, nullptr),
              internal::QcqpCost(q, x, nullptr) + o.time_weight * T.sum(), 1e-9);
  Eigen::VectorXd convex_rows = internal::QcqpRows(q, x, nullptr);
  ASSERT_EQ(static_cast<size_t>(convex_rows.size()), p.rows.size());
  EXPECT_LT((internal::FullRows(p, z, nullptr) - convex_rows).cwiseAbs().maxCoeff(), 1e-9);
  Eigen::VectorXd grad;
  internal::FullCost(p, z, &grad);
  Eigen::MatrixXd J;
  const Eigen::VectorXd rows = internal::FullRows(p, z, &J);
  const int m = static_cast<int>(rows.size());
  Eigen::VectorXd lambda(m);
  for (int i = 0; i < m; ++i) lambda(i) = g(rng);
  const double sigma = 0.7, h = 1e-6;
  const Eigen::MatrixXd H = internal::FullLagrangianHessian(p, z, sigma, lambda);
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  std::vector<int> columns;
  for (int j = 0; j < q.num_vars; j += 5) columns.push_back(j);
  for (int j = q.num_vars; j < p.num_vars(); ++j) columns.push_back(j);  // every log-duration
  for (const int j : columns) {
    Eigen::VectorXd zp = z, zm = z;
    zp(j) += h;
    zm(j) -= h;
    Eigen::VectorXd gp, gm;
    const double fd = (internal::FullCost(p, zp, &gp) - internal::FullCost(p, zm, &gm)) / (2 * h);
    EXPECT_NEAR(grad(j), fd, 1e-5 * (1.0 + std::abs(fd))) << j;
    Eigen::MatrixXd Jp, Jm;
    const Eigen::VectorXd col =
        (internal::FullRows(p, zp, &Jp) - internal::FullRows(p, zm, &Jm)) / (2 * h);
    EXPECT_LT((J.col(j) - col).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + col.cwiseAbs().maxCoeff()))
        << j;
    const Eigen::VectorXd hcol = (sigma * (gp - gm) + (Jp - Jm).transpose() * lambda) / (2 * h);
    EXPECT_LT((H.col(j) - hcol).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + hcol.cwiseAbs().maxCoeff()))
        << j;
  }
}

// dJ/dT from the multipliers equals the slope of the re-solved optimum.
TEST(CorridorProblem, DurationGradientMatchesResolving) {
  const FreeSpaceMap map = LCorridor();
  std::vector<Polytope> regions;
  for (const Region& r : map.regions) regions.push_back(r.polytope);
  CorridorOptions o;
  o.max_velocity = 1.5;
  o.max_acceleration = 1.0;
  const State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  const internal::CorridorProblem problem(regions, start, goal, o, 1e-7);
  auto optimum = [&](const Eigen::VectorXd& T, Eigen::VectorXd* grad) {
    std::vector<int> le, ne;
    internal::Qcqp p = problem.Build(T, &le, &ne);
    p.start = Eigen::VectorXd::Zero(p.num_vars);
    const internal::QcqpSolution s = internal::SolveQcqp(p, 1e-10);
    EXPECT_TRUE(s.converged) << s.message;
    Eigen::VectorXd g;
    const double smooth = problem.CostGradient(p, s, T, le, ne, grad != nullptr ? grad : &g);
    return smooth + o.time_weight * T.sum();
  };
  // Durations where some limits bind, so the multipliers matter.
  const Eigen::VectorXd T = Eigen::Vector3d(6.0, 5.0, 6.5);
  Eigen::VectorXd grad;
  optimum(T, &grad);
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-4 * T(k);
    Eigen::VectorXd Tp = T, Tm = T;
    Tp(k) += h;
    Tm(k) -= h;
    const double fd = (optimum(Tp, nullptr) - optimum(Tm, nullptr)) / (2 * h);
    EXPECT_NEAR(grad(k), fd, 2e-3 * (1.0 + std::abs(fd))) << "piece " << k;
  }
}

// A region-graph sequence between two poses a third of the drive apart, on a built-in world.
struct WorldCorridor {
  SyntheticWorld world;
  FreeSpaceMap map;
  RegionPath path;
};
WorldCorridor MakeWorldCorridor(const char* name, double robot_radius) {
  WorldCorridor c;
  c.world = MakeBuiltInWorld(name);
  c.map = BuildFreeSpace(c.world.map, c.world.trajectory);
  RegionIndexOptions io;
  io.robot_radius = robot_radius;
  auto index = std::make_shared<const RegionIndex>(c.map.regions, io);
  const RegionGraph graph(c.map, index);
  RegionPlanOptions po;
  po.shortcut = false;  // consecutive regions overlap
  c.path = graph.Plan(c.world.trajectory.front().position,
                      c.world.trajectory[c.world.trajectory.size() / 3].position, po);
  return c;
}

// Our interior point method and Ipopt on the same convex problems: the same optimum (cost to
// 1e-6 relative), both feasible, and the same duration gradient from their multipliers.
TEST(CorridorProblem, BandedSolverEqualsIpopt) {
  struct Case {
    std::string name;
    std::vector<Polytope> regions;
    State start, goal;
    CorridorOptions o;
    Eigen::VectorXd T;
  };
  std::vector<Case> cases;
  const FreeSpaceMap L = LCorridor();
  std::vector<Polytope> l_regions;
  for (const Region& r : L.regions) l_regions.push_back(r.polytope);
  for (int c : {2, 3, 4}) {
    for (double scale : {5.0, 8.0, 15.0}) {
      Case k{"L continuity " + std::to_string(c) + " T x" + std::to_string(scale),
             l_regions,
             At(Vec3(0, 0, 0)),
             At(Vec3(8, 4, 0)),
             {},
             Eigen::Vector3d(2.0, 1.6, 2.0) * scale};
      k.o.continuity = c;
      k.o.cost_order = c >= 3 ? 4 : 3;
      k.o.max_velocity = 1.0;
      k.o.max_acceleration = 0.8;
      k.start.velocity = Vec3(0.2, 0.0, 0.0);
      cases.push_back(k);
    }
  }
  const WorldCorridor w = MakeWorldCorridor("square_loop", 0.05);
  ASSERT_TRUE(w.path.solved()) << w.path.message;
  Case k{"square_loop",
         {},
         At(w.world.trajectory.front().position),
         At(w.world.trajectory[w.world.trajectory.size() / 3].position),
         {},
         {}};
  for (int id : w.path.regions) k.regions.push_back(w.map.regions[id].polytope);
  k.o.robot_radius = 0.05;
  // 5 s per region: at 1 m/s a piece may cross up to 5 m of a region (3 s left no room where
  // the path crosses a region lengthwise: both solvers then find the problem infeasible).
  k.T = Eigen::VectorXd::Constant(static_cast<int>(k.regions.size()), 5.0);
  cases.push_back(k);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const internal::CorridorProblem problem(c.regions, c.start, c.goal, c.o, 1e-6);
    std::vector<int> le, ne;
    internal::Qcqp p = problem.Build(c.T, &le, &ne);
    // The rest-to-rest start of OptimizeCorridor is not needed: both start from the origin.
    p.start = Eigen::VectorXd::Zero(p.num_vars);
    const internal::QcqpSolution ip = internal::SolveQcqp(p, 1e-8);
    const internal::QcqpSolution ours = internal::SolveQcqpBanded(p, 1e-8);
    ASSERT_TRUE(ip.converged) << ip.message << "; ours: " << ours.converged << " " << ours.message
                              << " cost " << internal::QcqpCost(p, ours.x, nullptr);
    ASSERT_TRUE(ours.converged) << ours.message << " after " << ours.iterations;
    const double f_ip = internal::QcqpCost(p, ip.x, nullptr);
    const double f_ours = internal::QcqpCost(p, ours.x, nullptr);
    EXPECT_NEAR(f_ours, f_ip, 1e-6 * f_ip);
    const Eigen::VectorXd rows = internal::QcqpRows(p, ours.x, nullptr);
    for (size_t r = 0; r < p.linear.size(); ++r) {
      EXPECT_LE(rows(r), p.linear[r].hi + 1e-8) << "row " << r;
      EXPECT_GE(rows(r), p.linear[r].lo - 1e-8) << "row " << r;
    }
    for (size_t r = 0; r < p.norms.size(); ++r) EXPECT_LE(rows(p.linear.size() + r), 1.0 + 1e-9);
    Eigen::VectorXd g_ip, g_ours;
    problem.CostGradient(p, ip, c.T, le, ne, &g_ip);
    problem.CostGradient(p, ours, c.T, le, ne, &g_ours);
    EXPECT_LT((g_ip - g_ours).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + g_ip.cwiseAbs().maxCoeff()));
    std::printf("%s: %zu variables, %zu rows; Ipopt %d iterations, ours %d; cost %.9g / %.9g\n",
                c.name.c_str(), static_cast<size_t>(p.num_vars), p.linear.size() + p.norms.size(),
                ip.iterations, ours.iterations, f_ip, f_ours);
  }
}

// A problem with no feasible point (a start velocity whose control points leave the box) fails
// in both, quickly in ours, and never with a point called feasible.
TEST(CorridorProblem, BandedSolverSaysInfeasible) {
  const FreeSpaceMap L = LCorridor();
  std::vector<Polytope> regions;
  for (const Region& r : L.regions) regions.push_back(r.polytope);
  State start = At(Vec3(0, 0, 0));
  start.velocity = Vec3(0.2, 0.1, 0.0);  // P2.y = 0.64 > 0.5 with 16 s pieces
  CorridorOptions o;
  o.max_velocity = 1.0;
  o.max_acceleration = 0.8;
  for (const double T : {16.0, 40.0}) {
    const internal::CorridorProblem problem(regions, start, At(Vec3(8, 4, 0)), o, 1e-6);
    std::vector<int> le, ne;
    internal::Qcqp p = problem.Build(Eigen::Vector3d(T, 0.8 * T, T), &le, &ne);
    p.start = Eigen::VectorXd::Zero(p.num_vars);
    EXPECT_FALSE(internal::SolveQcqp(p, 1e-8).converged);
    const internal::QcqpSolution ours = internal::SolveQcqpBanded(p, 1e-8);
    EXPECT_FALSE(ours.converged);
    EXPECT_FALSE(ours.message.empty());
    EXPECT_LT(ours.iterations, 100) << ours.message;
    std::printf("T %.0f: %s after %d iterations\n", T, ours.message.c_str(), ours.iterations);
  }
}

// Every promise of a solved trajectory, checked on dense samples: inside its piece's region eroded
// by the robot radius, within the limits, the start and goal states, continuity at junctions.
void ExpectKeepsItsPromises(const CorridorTrajectory& r, const FreeSpaceMap& map,
                            const State& start, const State& goal, const CorridorOptions& o) {
  ASSERT_EQ(r.status, CorridorStatus::kSolved) << r.message;
  double t0 = 0.0;
  for (const BezierPiece& piece : r.curve.pieces) {
    const Polytope& P = map.regions[piece.region].polytope;
    for (int s = 0; s <= 200; ++s) {
      const double t = piece.duration * s / 200.0;
      const Vec3 x = piece.Evaluate(t);
      ASSERT_LE((P.A() * x - P.b()).maxCoeff(), -o.robot_radius + 1e-12)
          << "outside region " << piece.region << " at t = " << t0 + t;
      ASSERT_LE(piece.Evaluate(t, 1).norm(), o.max_velocity * (1 + 1e-12));
      ASSERT_LE(piece.Evaluate(t, 2).norm(), o.max_acceleration * (1 + 1e-12));
    }
    t0 += piece.duration;
  }
  const auto& pieces = r.curve.pieces;
  for (size_t k = 0; k + 1 < pieces.size(); ++k) {
    for (int d = 0; d <= o.continuity; ++d) {
      const Vec3 a = pieces[k].Evaluate(pieces[k].duration, d), b = pieces[k + 1].Evaluate(0, d);
      EXPECT_LT((a - b).norm(), 1e-5 * (1.0 + a.norm())) << "junction " << k << " order " << d;
    }
  }
  EXPECT_LT((r.curve.Evaluate(0.0) - start.position).norm(), 1e-6);
  EXPECT_LT((r.curve.Evaluate(0.0, 1) - start.velocity).norm(), 1e-6);
  EXPECT_LT((r.curve.Evaluate(r.duration) - goal.position).norm(), 1e-6);
  EXPECT_LT((r.curve.Evaluate(r.duration, 1) - goal.velocity).norm(), 1e-6);
  EXPECT_GT(r.peak_speed, 0.0);
  EXPECT_LE(r.peak_speed, o.max_velocity);
}

TEST(Corridor, LCorridorWithEveryContinuityAndFreeDurations) {
  const FreeSpaceMap map = LCorridor();
  const State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  for (int c : {2, 3, 4}) {
    SCOPED_TRACE("continuity " + std::to_string(c));
    CorridorOptions o;
    o.continuity = c;
    o.max_velocity = 1.0;
    o.max_acceleration = 0.8;
    o.robot_radius = 0.1;
    const CorridorTrajectory r = OptimizeCorridor(map, {0, 1, 2}, start, goal, o);
    ExpectKeepsItsPromises(r, map, start, goal, o);
    EXPECT_EQ(r.curve.pieces.size(), 3u);
    EXPECT_EQ(r.curve.pieces[0].degree(), 2 * c + 1);
    // The path is 8 + 4 long at most 1 unit/s: at least 12 s would be the straight line at full
    // speed, and the corner and the starts at rest cost more.
    EXPECT_GT(r.duration, 9.0);
    EXPECT_GT(r.convex_solves, 1);
    // The descent lowered the cost below that of its rest-to-rest start.
    CorridorOptions fixed = o;
    fixed.max_time_iterations = 0;
    const CorridorTrajectory first = OptimizeCorridor(map, {0, 1, 2}, start, goal, fixed);
    ASSERT_EQ(first.status, CorridorStatus::kSolved) << first.message;
    EXPECT_LT(r.cost, first.cost);
  }
}

TEST(Corridor, FixedDurationsAreKeptAndMovingEndsAreMet) {
  const FreeSpaceMap map = LCorridor();
  State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  start.velocity = Vec3(0.4, 0.0, 0.0);
  goal.velocity = Vec3(0.3, 0.0, 0.0);
  CorridorOptions o;
  o.durations = {8.0, 8.0, 8.0};
  const CorridorTrajectory r = OptimizeCorridor(map, {0, 1, 2}, start, goal, o);
  ExpectKeepsItsPromises(r, map, start, goal, o);
  EXPECT_EQ(r.convex_solves, 1);
  EXPECT_DOUBLE_EQ(r.duration, 24.0);
}

TEST(Corridor, RequestsThatCannotBeMetSayWhy) {
  const FreeSpaceMap map = LCorridor();
  const State start = At(Vec3(0, 0, 0)), goal = At(Vec3(8, 4, 0));
  EXPECT_EQ(OptimizeCorridor(map, {}, start, goal).status, CorridorStatus::kEmptySequence);
  EXPECT_EQ(OptimizeCorridor(map, {0, 7}, start, goal).status, CorridorStatus::kBadRegion);
  EXPECT_EQ(OptimizeCorridor(map, {0, 1, 2}, At(Vec3(0, 3, 0)), goal).status,
            CorridorStatus::kStartOutside);
  EXPECT_EQ(OptimizeCorridor(map, {0, 1, 2}, start, At(Vec3(0, 0, 0))).status,
            CorridorStatus::kGoalOutside);
  const CorridorTrajectory gap = OptimizeCorridor(map, {0, 2}, start, goal);
  EXPECT_EQ(gap.status, CorridorStatus::kMissingOverlap);
  EXPECT_NE(gap.message.find("do not overlap"), std::string::npos) << gap.message;
  EXPECT_TRUE(gap.curve.pieces.empty());
  // A robot wider than the corridor.
  CorridorOptions wide;
  wide.robot_radius = 0.6;
  EXPECT_EQ(OptimizeCorridor(map, {0, 1, 2}, start, goal, wide).status, CorridorStatus::kBadRegion);
  // A start faster than the limit; a stop too short for the braking distance.
  State fast = start;
  fast.velocity = Vec3(2.0, 0, 0);
  EXPECT_EQ(OptimizeCorridor(map, {0, 1, 2}, fast, goal).status, CorridorStatus::kInfeasible);
  State rushing = start;
  rushing.velocity = Vec3(-0.9, 0, 0);  // straight at the wall 0.5 behind it
  CorridorOptions weak;
  weak.max_acceleration = 0.2;
  const CorridorTrajectory crash = OptimizeCorridor(map, {0, 1, 2}, rushing, goal, weak);
  EXPECT_EQ(crash.status, CorridorStatus::kInfeasible) << crash.message;
  EXPECT_TRUE(crash.curve.pieces.empty());
  // Bad options throw.
  CorridorOptions bad;
  bad.continuity = 5;
  EXPECT_THROW(OptimizeCorridor(map, {0}, start, start, bad), OptionError);
  bad = {};
  bad.max_velocity = std::nan("");
  EXPECT_THROW(OptimizeCorridor(map, {0}, start, start, bad), OptionError);
  bad = {};
  bad.durations = {1.0};
  EXPECT_THROW(OptimizeCorridor(map, {0, 1}, start, goal, bad), OptionError);
}

// The built-in worlds: the region graph's sequence between two poses far apart along the drive,
// a sphere robot, and FCL's independent check of the sampled trajectory against the kept points.
TEST(Corridor, BuiltInWorldsFollowTheRegionGraphAndStayFreeByFcl) {
  for (const char* name : {"square_loop", "two_loops"}) {
    SCOPED_TRACE(name);
    const SyntheticWorld w = MakeBuiltInWorld(name);
    const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory);
    CorridorOptions o;
    o.robot_radius = 0.05;
    o.max_velocity = 1.0;
    o.max_acceleration = 1.0;
    RegionIndexOptions io;
    io.robot_radius = o.robot_radius;
    auto index = std::make_shared<const RegionIndex>(map.regions, io);
    const RegionGraph graph(map, index);
    const Vec3 a = w.trajectory.front().position;
    const Vec3 b = w.trajectory[w.trajectory.size() / 3].position;
    RegionPlanOptions po;
    po.shortcut = false;  // consecutive regions overlap
    const RegionPath path = graph.Plan(a, b, po);
    ASSERT_TRUE(path.solved()) << path.message;
    ASSERT_GE(path.regions.size(), 5u);
    const CorridorTrajectory r = OptimizeCorridor(map, path.regions, At(a), At(b), o);
    ExpectKeepsItsPromises(r, map, At(a), At(b), o);
    std::printf("%s: %zu regions, %.2f s long, %d convex solves, %d iterations, %.3f s\n", name,
                path.regions.size(), r.duration, r.convex_solves, r.solver_iterations, r.solve_s);
    const fcl::PointCloudChecker checker(map.obstacles);
    for (const TrajectorySample& s : SampleTrajectory(r.curve, 0.02)) {
      ASSERT_TRUE(checker.SphereFree(s.position, o.robot_radius)) << "t = " << s.t;
    }
    // Faster than following the region-graph path at rest between its corners would be.
    EXPECT_LT(r.duration, 3.0 * path.length / o.max_velocity) << path.length;
  }
}

// The time allocation (descent on log T over convex solves) against Ipopt on the whole problem,
// control points and durations together, from the same start: within 5% of its cost, on the L
// corridor at every continuity, moving ends, and a built-in world's region-graph corridor.
TEST(Corridor, DescentReachesTheWholeProblemsCost) {
  struct Case {
    std::string name;
    FreeSpaceMap map;
    std::vector<int> sequence;
    State start, goal;
    CorridorOptions options;
  };
  std::vector<Case> cases;
  for (int c : {2, 3, 4}) {
    Case k{"L corridor C" + std::to_string(c),
           LCorridor(),
           {0, 1, 2},
           At(Vec3(0, 0, 0)),
           At(Vec3(8, 4, 0)),
           {}};
    k.options.continuity = c;
    k.options.max_velocity = 1.0;
    k.options.max_acceleration = 0.8;
    k.options.robot_radius = 0.1;
    cases.push_back(k);
  }
  {
    Case k = cases[0];
    k.name = "L corridor, moving ends, time weight 5";
    k.start.velocity = Vec3(0.5, 0.05, 0.0);
    k.goal.velocity = Vec3(0.6, 0.0, 0.02);
    k.options.time_weight = 5.0;
    cases.push_back(k);
  }
  {
    const WorldCorridor w = MakeWorldCorridor("square_loop", 0.05);
    ASSERT_TRUE(w.path.solved()) << w.path.message;
    Case k{"square_loop",
           w.map,
           w.path.regions,
           At(w.world.trajectory.front().position),
           At(w.world.trajectory[w.world.trajectory.size() / 3].position),
           {}};
    k.options.robot_radius = 0.05;
    cases.push_back(k);
  }
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    CorridorOptions o = k.options;
    const CorridorTrajectory ours = OptimizeCorridor(k.map, k.sequence, k.start, k.goal, o);
    ExpectKeepsItsPromises(ours, k.map, k.start, k.goal, o);
    o.solver = CorridorSolver::kIpoptFull;
    const CorridorTrajectory whole = OptimizeCorridor(k.map, k.sequence, k.start, k.goal, o);
    ExpectKeepsItsPromises(whole, k.map, k.start, k.goal, o);
    std::printf(
        "%s: %zu pieces, descent %.6g (%d solves, %.3f s), whole problem %.6g (%d its, "
        "%.3f s): %+.2f%%\n",
        k.name.c_str(), k.sequence.size(), ours.cost, ours.convex_solves, ours.solve_s, whole.cost,
        whole.solver_iterations, whole.solve_s, 100.0 * (ours.cost / whole.cost - 1.0));
    EXPECT_LE(ours.cost, 1.05 * whole.cost);
  }
}

// The real maps in ../shared/data: ORB-SLAM2 (monocular, arbitrary scale, y down) and the BAL
// Ladybug street (7,776 points, 49 cameras). A region-graph corridor from the first pose to the
// middle one: the same promises by our descent and by Ipopt on the whole problem, ours within 5%
// of its cost, and every sample free of the kept points by FCL. Limits as the CLI's auto ones
// (twice the median smallest semi-axis of the inscribed ellipsoids, per second).
TEST(Corridor, RealMapsByBothSolvers) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  struct RealMap {
    std::string name, points, trajectory;
    TrajectoryFormat format;
  };
  const std::string orb = data + "/orbslam2_mono_keyframes_mappoints/";
  const std::string bal = data + "/bal/problem-49-7776-pre.txt";
  const RealMap maps[] = {
      {"ORB-SLAM2", orb + "MapPointsInKeyFrames.txt", orb + "KeyFrameTrajectory.txt",
       TrajectoryFormat::kAuto},
      {"BAL Ladybug", bal, bal, TrajectoryFormat::kBal},
  };
  for (const RealMap& m : maps) {
    SCOPED_TRACE(m.name);
    const MapPoints points = ReadMapPoints(m.points);
    const Trajectory trajectory = ReadTrajectory(m.trajectory, m.format);
    const FreeSpaceMap map = BuildFreeSpace(points, trajectory);
    auto index = std::make_shared<const RegionIndex>(map.regions, RegionIndexOptions{});
    const RegionGraph graph(map, index);
    RegionPlanOptions po;
    po.shortcut = false;
    const Vec3 a = trajectory.front().position, b = trajectory[trajectory.size() / 2].position;
    const RegionPath path = graph.Plan(a, b, po);
    ASSERT_TRUE(path.solved()) << path.message;
    std::vector<double> axes;
    for (const Region& r : map.regions) {
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(r.ellipsoid.C * r.ellipsoid.C.transpose());
      axes.push_back(std::sqrt(std::max(eig.eigenvalues()(0), 0.0)));
    }
    std::nth_element(axes.begin(), axes.begin() + axes.size() / 2, axes.end());
    CorridorOptions o;
    o.max_velocity = o.max_acceleration = 2.0 * axes[axes.size() / 2];
    double cost[2] = {0.0, 0.0};
    for (const CorridorSolver solver : {CorridorSolver::kBanded, CorridorSolver::kIpoptFull}) {
      o.solver = solver;
      const CorridorTrajectory r = OptimizeCorridor(map, path.regions, At(a), At(b), o);
      ExpectKeepsItsPromises(r, map, At(a), At(b), o);
      if (r.status != CorridorStatus::kSolved) continue;
      cost[solver == CorridorSolver::kIpoptFull] = r.cost;
      std::printf(
          "%s, %s: %zu regions, limits %.3g, %.2f s long, cost %.6g, %d solves, %.3f s\n",
          m.name.c_str(), solver == CorridorSolver::kIpoptFull ? "Ipopt, whole problem" : "descent",
          path.regions.size(), o.max_velocity, r.duration, r.cost, r.convex_solves, r.solve_s);
      const fcl::PointCloudChecker checker(map.obstacles);
      for (const TrajectorySample& s : SampleTrajectory(r.curve, r.duration / 2000.0)) {
        ASSERT_TRUE(checker.SphereFree(s.position, 1e-9)) << "t = " << s.t;
      }
    }
    EXPECT_LE(cost[0], 1.05 * cost[1]);
  }
}

}  // namespace
}  // namespace navspace::trajectory
