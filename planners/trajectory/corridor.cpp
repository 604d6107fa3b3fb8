#include "navspace/trajectory/corridor.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>

#include "corridor_internal.h"
#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "navspace/geometry/chebyshev.h"
#include "qcqp_internal.h"

namespace navspace::trajectory {
namespace {

using internal::Qcqp;
using Clock = std::chrono::steady_clock;

// Relative optimality (dual residual, complementarity) the descent's trials are solved to: the
// line search and the duration gradient need no more, and the cost is then within about this of
// the trial's optimum. Feasibility is never relaxed.
constexpr double kTrialOptimality = 1e-6;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

Polytope Eroded(const Polytope& P, double by) {
  return Polytope(P.A(), P.b() - Eigen::VectorXd::Constant(P.b().size(), by));
}

// The largest violation of A x <= b (<= 0 inside).
double Violation(const Polytope& P, const Vec3& x) { return (P.A() * x - P.b()).maxCoeff(); }

}  // namespace

namespace internal {

double Binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

double Falling(int n, int r) {
  double f = 1.0;
  for (int i = 0; i < r; ++i) f *= n - i;
  return f;
}

Eigen::MatrixXd SmoothnessForm(int n, int r) {
  const int m = n - r;
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(m + 1, n + 1);
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j <= r; ++j) D(i, i + j) = ((r - j) % 2 == 0 ? 1.0 : -1.0) * Binomial(r, j);
  }
  Eigen::MatrixXd G(m + 1, m + 1);
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j <= m; ++j) {
      G(i, j) = Binomial(m, i) * Binomial(m, j) / ((2.0 * m + 1.0) * Binomial(2 * m, i + j));
    }
  }
  const double c = Falling(n, r);
  return c * c * D.transpose() * G * D;
}

CorridorProblem::CorridorProblem(const std::vector<Polytope>& regions, const State& start,
                                 const State& goal, const CorridorOptions& o, double safety)
    : regions_(regions), start_(start), goal_(goal), o_(o), safety_(safety) {
  degree_ = 2 * o.continuity + 1;
  smoothness_ = SmoothnessForm(degree_, o.cost_order);
  for (const Polytope& P : regions_) {
    std::vector<int> all(P.num_faces());
    for (int f = 0; f < P.num_faces(); ++f) all[f] = f;
    faces_.push_back(std::move(all));
  }
}

Qcqp CorridorProblem::Build(const Eigen::VectorXd& T, std::vector<int>* linear_exponents,
                            std::vector<int>* norm_exponents) const {
  const int N = static_cast<int>(regions_.size());
  const int n = degree_, block = n + 1, c = o_.continuity;
  Qcqp p;
  p.block = block;
  p.num_vars = N * 3 * block;
  auto var = [&](int k, int a, int i) { return (3 * k + a) * block + i; };
  for (int k = 0; k < N; ++k) {
    const double scale = 2.0 * std::pow(T(k), 1.0 - 2.0 * o_.cost_order);
    for (int a = 0; a < 3; ++a) p.hessian.push_back(scale * smoothness_);
  }
  linear_exponents->clear();
  norm_exponents->clear();
  // Containment: every control point of piece k in region k, eroded by radius and safety.
  for (int k = 0; k < N; ++k) {
    const Polytope& P = regions_[k];
    for (const int f : faces_[k]) {
      for (int i = 0; i <= n; ++i) {
        Qcqp::LinearRow row;
        for (int a = 0; a < 3; ++a) row.terms.emplace_back(var(k, a, i), P.A()(f, a));
        row.lo = -2e19;
        row.hi = P.b()(f) - o_.robot_radius - safety_;
        p.linear.push_back(std::move(row));
        linear_exponents->push_back(0);
      }
    }
  }
  // The s-th derivative at the start (end) of piece k, scaled by T_k^s / n!/(n-s)! so the
  // coefficients are the finite-difference ones: sum_j (-1)^(s-j) C(s, j) P_{first + j}.
  auto derivative_row = [&](int k, int a, int s, bool at_end, double sign, Qcqp::LinearRow* row,
                            double scale) {
    const int first = at_end ? n - s : 0;
    for (int j = 0; j <= s; ++j) {
      const double coef = ((s - j) % 2 == 0 ? 1.0 : -1.0) * Binomial(s, j) * Falling(n, s) /
                          std::pow(T(k), s) * scale * sign;
      row->terms.emplace_back(var(k, a, first + j), coef);
    }
  };
  const int boundary_orders = std::min(c, 2);
  for (const bool at_goal : {false, true}) {
    const State& st = at_goal ? goal_ : start_;
    const int k = at_goal ? N - 1 : 0;
    for (int s = 0; s <= boundary_orders; ++s) {
      const Vec3 value = s == 0 ? st.position : s == 1 ? st.velocity : st.acceleration;
      const double scale = std::pow(T(k), s) / Falling(n, s);  // rows of O(1) coefficients
      for (int a = 0; a < 3; ++a) {
        Qcqp::LinearRow row;
        derivative_row(k, a, s, at_goal, 1.0, &row, scale);
        row.lo = row.hi = value(a) * scale;
        p.linear.push_back(std::move(row));
        linear_exponents->push_back(s);
      }
    }
  }
  for (int k = 0; k + 1 < N; ++k) {
    for (int s = 0; s <= c; ++s) {
      const double scale = std::pow(std::min(T(k), T(k + 1)), s) / Falling(n, s);
      for (int a = 0; a < 3; ++a) {
        Qcqp::LinearRow row;
        derivative_row(k, a, s, true, 1.0, &row, scale);
        derivative_row(k + 1, a, s, false, -1.0, &row, scale);
        row.lo = row.hi = 0.0;
        p.linear.push_back(std::move(row));
        linear_exponents->push_back(s);
      }
    }
  }
  // Limits on the derivative control points (slightly inside, so Ipopt's tolerance stays below
  // the limit).
  const double vmax = o_.max_velocity * (1.0 - 1e-6), amax = o_.max_acceleration * (1.0 - 1e-6);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < n; ++i) {
      p.norms.push_back({k, {{i, -1.0}, {i + 1, 1.0}}, std::pow(n / (vmax * T(k)), 2)});
      norm_exponents->push_back(2);
    }
    for (int i = 0; i + 1 < n; ++i) {
      p.norms.push_back({k,
                         {{i, 1.0}, {i + 1, -2.0}, {i + 2, 1.0}},
                         std::pow(n * (n - 1.0) / (amax * T(k) * T(k)), 2)});
      norm_exponents->push_back(4);
    }
  }
  return p;
}

FullProblem CorridorProblem::BuildFull(const Eigen::VectorXd& T0, const Eigen::VectorXd& x0) const {
  const int N = static_cast<int>(regions_.size());
  const int n = degree_, block = n + 1, c = o_.continuity;
  FullProblem p;
  p.pieces = N;
  p.block = block;
  p.smoothness = smoothness_;
  p.cost_exponent = 2 * o_.cost_order - 1;
  p.time_weight = o_.time_weight;
  p.start.resize(p.num_vars());
  p.start << x0, T0.array().log().matrix();
  using Term = FullProblem::Term;
  for (int k = 0; k < N; ++k) {
    const Polytope& P = regions_[k];
    for (const int f : faces_[k]) {
      for (int i = 0; i <= n; ++i) {
        Term t;
        t.piece = k;
        for (int a = 0; a < 3; ++a) t.terms.emplace_back(a * block + i, P.A()(f, a));
        p.rows.push_back({{t}, -2e19, P.b()(f) - o_.robot_radius - safety_});
      }
    }
  }
  // The s-th derivative at the start (end) of piece k times `scale`: finite-difference
  // coefficients times n!/(n-s)! / T_k^s.
  auto derivative = [&](int k, int a, int s, bool at_end, double scale) {
    Term t;
    t.piece = k;
    t.exponent = s;
    const int first = at_end ? n - s : 0;
    for (int j = 0; j <= s; ++j) {
      const double coef = ((s - j) % 2 == 0 ? 1.0 : -1.0) * Binomial(s, j) * Falling(n, s);
      t.terms.emplace_back(a * block + first + j, coef * scale);
    }
    return t;
  };
  for (const bool at_goal : {false, true}) {
    const State& st = at_goal ? goal_ : start_;
    const int k = at_goal ? N - 1 : 0;
    for (int s = 0; s <= std::min(c, 2); ++s) {
      const Vec3 value = s == 0 ? st.position : s == 1 ? st.velocity : st.acceleration;
      const double scale = std::pow(T0(k), s) / Falling(n, s);
      for (int a = 0; a < 3; ++a) {
        p.rows.push_back(
            {{derivative(k, a, s, at_goal, scale)}, value(a) * scale, value(a) * scale});
      }
    }
  }
  for (int k = 0; k + 1 < N; ++k) {
    for (int s = 0; s <= c; ++s) {
      const double scale = std::pow(std::min(T0(k), T0(k + 1)), s) / Falling(n, s);
      for (int a = 0; a < 3; ++a) {
        p.rows.push_back(
            {{derivative(k, a, s, true, scale), derivative(k + 1, a, s, false, -scale)}, 0, 0});
      }
    }
  }
  const double vmax = o_.max_velocity * (1.0 - 1e-6), amax = o_.max_acceleration * (1.0 - 1e-6);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < n; ++i) {
      p.rows.push_back(
          {{Term{k, 2, true, std::pow(n / vmax, 2), {{i, -1.0}, {i + 1, 1.0}}}}, -2e19, 1.0});
    }
    for (int i = 0; i + 1 < n; ++i) {
      p.rows.push_back({{Term{k,
                              4,
                              true,
                              std::pow(n * (n - 1.0) / amax, 2),
                              {{i, 1.0}, {i + 1, -2.0}, {i + 2, 1.0}}}},
                        -2e19,
                        1.0});
    }
  }
  return p;
}

double CorridorProblem::CostGradient(const Qcqp& p, const internal::QcqpSolution& s,
                                     const Eigen::VectorXd& T,
                                     const std::vector<int>& linear_exponents,
                                     const std::vector<int>& norm_exponents,
                                     Eigen::VectorXd* grad) const {
  const int N = static_cast<int>(T.size());
  const int per_piece = 3 * p.block;
  grad->setConstant(N, o_.time_weight);
  double smoothness = 0.0;
  for (int k = 0; k < N; ++k) {
    double fk = 0.0;
    for (int a = 0; a < 3; ++a) {
      const int b = 3 * k + a;
      const Eigen::VectorXd xb = s.x.segment(b * p.block, p.block);
      fk += 0.5 * xb.dot(p.hessian[b] * xb);
    }
    smoothness += fk;
    (*grad)(k) += (1.0 - 2.0 * o_.cost_order) * fk / T(k);
  }
  for (size_t r = 0; r < p.linear.size(); ++r) {
    const int e = linear_exponents[r];
    if (e == 0 || s.lambda_linear(r) == 0.0) continue;
    for (const auto& [j, coef] : p.linear[r].terms) {
      const int k = j / per_piece;
      (*grad)(k) += s.lambda_linear(r) * (-e / T(k)) * coef * s.x(j);
    }
  }
  for (size_t r = 0; r < p.norms.size(); ++r) {
    const Qcqp::NormRow& row = p.norms[r];
    double g = 0.0;
    for (int a = 0; a < 3; ++a) {
      double c = 0.0;
      for (const auto& [i, coef] : row.terms) c += coef * s.x((3 * row.piece + a) * p.block + i);
      g += c * c;
    }
    g *= row.weight;
    (*grad)(row.piece) += s.lambda_norm(r) * (-norm_exponents[r] / T(row.piece)) * g;
  }
  return smoothness;
}

}  // namespace internal

double AutoLimit(const FreeSpaceMap& map) {
  std::vector<double> axes;
  for (const Region& r : map.regions) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(r.ellipsoid.C * r.ellipsoid.C.transpose());
    axes.push_back(std::sqrt(std::max(eig.eigenvalues()(0), 0.0)));
  }
  return 2.0 * std::max(Median(axes, 1.0), 1e-12);
}

const char* ToString(CorridorStatus status) {
  switch (status) {
    case CorridorStatus::kSolved:
      return "solved";
    case CorridorStatus::kEmptySequence:
      return "empty_sequence";
    case CorridorStatus::kBadRegion:
      return "bad_region";
    case CorridorStatus::kStartOutside:
      return "start_outside";
    case CorridorStatus::kGoalOutside:
      return "goal_outside";
    case CorridorStatus::kMissingOverlap:
      return "missing_overlap";
    case CorridorStatus::kInfeasible:
      return "infeasible";
    case CorridorStatus::kSolverFailed:
      return "solver_failed";
  }
  return "unknown";
}

void CorridorOptions::Validate() const {
  if (continuity < 2 || continuity > 4) {
    throw OptionError("corridor.continuity", std::to_string(continuity), "2, 3 or 4");
  }
  if (cost_order != 3 && cost_order != 4) {
    throw OptionError("corridor.cost_order", std::to_string(cost_order), "3 (jerk) or 4 (snap)");
  }
  if (cost_order > continuity + 1) {
    throw OptionError("corridor.cost_order", std::to_string(cost_order),
                      "at most continuity + 1 (snap needs continuity >= 3)");
  }
  auto positive = [](const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) throw OptionError(field, Num(v), "> 0 and finite");
  };
  positive("corridor.max_velocity", max_velocity);
  positive("corridor.max_acceleration", max_acceleration);
  if (!(time_weight >= 0.0) || !std::isfinite(time_weight)) {
    throw OptionError("corridor.time_weight", Num(time_weight), ">= 0 and finite");
  }
  if (!(robot_radius >= 0.0) || !std::isfinite(robot_radius)) {
    throw OptionError("corridor.robot_radius", Num(robot_radius), ">= 0 and finite");
  }
  for (double d : durations) positive("corridor.durations", d);
  if (max_time_iterations < 0 || max_time_iterations > 10000) {
    throw OptionError("corridor.max_time_iterations", std::to_string(max_time_iterations),
                      "0 to 10000");
  }
  if (!(time_tolerance > 0.0 && time_tolerance < 1.0)) {
    throw OptionError("corridor.time_tolerance", Num(time_tolerance), "in (0, 1)");
  }
  if (safety && (!(*safety >= 0.0) || !std::isfinite(*safety))) {
    throw OptionError("corridor.safety", Num(*safety), ">= 0 and finite, or auto");
  }
}

CorridorTrajectory OptimizeCorridor(const FreeSpaceMap& map, const std::vector<int>& sequence,
                                    const State& start, const State& goal,
                                    const CorridorOptions& options) {
  options.Validate();
  const auto t0 = Clock::now();
  const bool trace = std::getenv("NAVSPACE_CORRIDOR_TRACE") != nullptr;  // a line per solve
  CorridorTrajectory out;
  auto fail = [&](CorridorStatus status, const std::string& message) {
    out.status = status;
    out.message = message;
    out.curve.pieces.clear();
    out.solve_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  };
  const int N = static_cast<int>(sequence.size());
  if (N == 0) return fail(CorridorStatus::kEmptySequence, "the region sequence is empty");
  if (!options.durations.empty() && static_cast<int>(options.durations.size()) != N) {
    throw OptionError("corridor.durations", std::to_string(options.durations.size()) + " values",
                      "one per region of the sequence (" + std::to_string(N) + ")");
  }
  for (const State* s : {&start, &goal}) {
    if (!s->position.allFinite() || !s->velocity.allFinite() || !s->acceleration.allFinite()) {
      return fail(CorridorStatus::kInfeasible, "the start or goal state is not finite");
    }
    if (s->velocity.norm() > options.max_velocity ||
        s->acceleration.norm() > options.max_acceleration) {
      return fail(CorridorStatus::kInfeasible, std::string(s == &start ? "start" : "goal") +
                                                   " velocity or acceleration beyond the limits");
    }
  }
  // The regions, eroded; the corridor's size sets the default safety.
  std::vector<Polytope> regions;
  Eigen::AlignedBox3d box;
  for (int k = 0; k < N; ++k) {
    const int id = sequence[k];
    if (id < 0 || id >= static_cast<int>(map.regions.size())) {
      return fail(CorridorStatus::kBadRegion, "region " + std::to_string(id) + " of " +
                                                  std::to_string(map.regions.size()) +
                                                  " (position " + std::to_string(k) + ")");
    }
    regions.push_back(map.regions[id].polytope);
    for (const Vec3& v : map.regions[id].vertices) box.extend(v);
  }
  box.extend(start.position);
  box.extend(goal.position);
  const double size = box.sizes().norm();
  const double safety = options.safety.value_or(1e-6 * std::max(size, 1e-9));
  const double erode = options.robot_radius + safety;
  std::vector<Polytope> solve_regions;
  for (int k = 0; k < N; ++k) {
    const Polytope P = Eroded(regions[k], erode);
    // The seed, inside its region, is the usual proof the eroded region is not empty; the ball
    // only where erosion covers it. A centre strictly inside proves it, converged or not (the
    // barrier can stall short of its tolerance where the largest ball is not unique).
    const Vec3& seed = map.regions[sequence[k]].seed;
    if (seed.allFinite() && Violation(P, seed) < 0.0) {
      solve_regions.push_back(P);
      continue;
    }
    const ChebyshevBall ball = ComputeChebyshevBall(P, seed);
    if (!ball.center.allFinite() || !(ball.radius > 0.0)) {
      return fail(CorridorStatus::kBadRegion, "region " + std::to_string(sequence[k]) +
                                                  " is empty once eroded by " + Num(erode) +
                                                  " (robot radius and safety)");
    }
    solve_regions.push_back(P);
  }
  if (Violation(solve_regions.front(), start.position) > 0.0) {
    return fail(CorridorStatus::kStartOutside,
                "the start lies outside region " + std::to_string(sequence.front()) +
                    " eroded by the robot radius (by " +
                    Num(Violation(solve_regions.front(), start.position)) + ")");
  }
  if (Violation(solve_regions.back(), goal.position) > 0.0) {
    return fail(CorridorStatus::kGoalOutside,
                "the goal lies outside region " + std::to_string(sequence.back()) +
                    " eroded by the robot radius (by " +
                    Num(Violation(solve_regions.back(), goal.position)) + ")");
  }
  // Junction points: the centres of the eroded overlaps, to 1e-4 of the corridor's size (they
  // only start the solver); exactly where that leaves no point strictly inside.
  Points waypoints = {start.position};
  for (int k = 0; k + 1 < N; ++k) {
    const Vec3 guess = 0.5 * (map.regions[sequence[k]].seed + map.regions[sequence[k + 1]].seed);
    ChebyshevBall ball =
        ComputeIntersectionBall(solve_regions[k], solve_regions[k + 1], guess, 1e-4 * size);
    if (!(ball.radius > 0.0)) {
      ball = ComputeIntersectionBall(solve_regions[k], solve_regions[k + 1], guess);
    }
    if (!ball.center.allFinite() || !(ball.radius > 0.0)) {
      return fail(CorridorStatus::kMissingOverlap,
                  "regions " + std::to_string(sequence[k]) + " and " +
                      std::to_string(sequence[k + 1]) + " (positions " + std::to_string(k) + ", " +
                      std::to_string(k + 1) + ") do not overlap once eroded by " + Num(erode));
    }
    waypoints.push_back(ball.center);
  }
  waypoints.push_back(goal.position);

  const int c = options.continuity, n = 2 * c + 1;
  internal::CorridorProblem problem(regions, start, goal, options, safety);
  // Start: rest-to-rest along the segments, with durations that keep its control polygon within
  // the limits (and a margin where the ends move).
  Eigen::VectorXd T(N);
  const bool moving = start.velocity.norm() > 0.0 || start.acceleration.norm() > 0.0 ||
                      goal.velocity.norm() > 0.0 || goal.acceleration.norm() > 0.0;
  const double floor_T = 0.05 * std::sqrt(std::max(size, 1e-9) / options.max_acceleration) + 1e-9;
  for (int k = 0; k < N; ++k) {
    const double L = (waypoints[k + 1] - waypoints[k]).norm();
    const double Tk = std::max({n * L / options.max_velocity,
                                std::sqrt(n * (n - 1.0) * L / options.max_acceleration), floor_T});
    T(k) = options.durations.empty() ? (moving ? 1.5 : 1.0) * Tk : options.durations[k];
  }
  // Moving ends fix the first control points of the end pieces (P1 = P0 + v T / n, P2 = P0 +
  // 2 v T / n + a T^2 / (n (n - 1)), mirrored at the goal): too long a piece carries them out of
  // its region or past the speed limit. Shorten such a piece until they fit.
  auto ends_fit = [&](int k, double Tk) {
    for (const bool at_goal : {false, true}) {
      if (k != (at_goal ? N - 1 : 0)) continue;
      const State& st = at_goal ? goal : start;
      const double sign = at_goal ? -1.0 : 1.0;
      const Vec3 p1 = st.position + sign * st.velocity * Tk / n;
      const Vec3 p2 = st.position + sign * 2.0 * st.velocity * Tk / n +
                      (c >= 2 ? 1.0 : 0.0) * st.acceleration * Tk * Tk / (n * (n - 1.0));
      if (Violation(solve_regions[k], p1) > 0.0 || Violation(solve_regions[k], p2) > 0.0) {
        return false;
      }
      if ((st.velocity + sign * st.acceleration * Tk / (n - 1.0)).norm() > options.max_velocity) {
        return false;
      }
    }
    return true;
  };
  if (moving && options.durations.empty()) {
    for (const int k : {0, N - 1}) {
      for (int shrink = 0; shrink < 60 && !ends_fit(k, T(k)); ++shrink) {
        T(k) = std::max(0.8 * T(k), floor_T);
      }
    }
  }
  Eigen::VectorXd x0(N * 3 * (n + 1));
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i <= n; ++i) {
      const Vec3& w = i <= c ? waypoints[k] : waypoints[k + 1];
      for (int a = 0; a < 3; ++a) x0((3 * k + a) * (n + 1) + i) = w(a);
    }
  }

  // Faces that can bind: those within reach of the piece's warm-start control points (its
  // chord, and the overlaps' depth); the others are checked after each solve and added back
  // where crossed.
  const bool whole = options.solver == CorridorSolver::kIpoptFull && options.durations.empty();
  for (int k = 0; k < N && !whole; ++k) {
    Eigen::AlignedBox3d local;
    for (const Vec3& v : map.regions[sequence[k]].vertices) local.extend(v);
    const double reach = (waypoints[k + 1] - waypoints[k]).norm() + 0.1 * local.sizes().norm();
    std::vector<int> near;
    const Polytope& P = solve_regions[k];
    for (int f = 0; f < P.num_faces(); ++f) {
      const double slack = std::min(P.b()(f) - P.A().row(f).dot(waypoints[k]),
                                    P.b()(f) - P.A().row(f).dot(waypoints[k + 1]));
      if (slack < reach) near.push_back(f);
    }
    problem.SetFaces(k, std::move(near));
  }
  // Faces of each region the solution x crosses that the problem left out.
  auto crossed_faces = [&](const Eigen::VectorXd& x) {
    bool any = false;
    for (int k = 0; k < N; ++k) {
      const Polytope& P = solve_regions[k];
      std::vector<int> kept = problem.faces(k);
      std::vector<char> in(P.num_faces(), 0);
      for (int f : kept) in[f] = 1;
      for (int f = 0; f < P.num_faces(); ++f) {
        if (in[f]) continue;
        for (int i = 0; i <= n; ++i) {
          const Vec3 q(x((3 * k) * (n + 1) + i), x((3 * k + 1) * (n + 1) + i),
                       x((3 * k + 2) * (n + 1) + i));
          if (P.A().row(f).dot(q) > P.b()(f)) {
            kept.push_back(f);
            any = true;
            break;
          }
        }
      }
      if (kept.size() != problem.faces(k).size()) problem.SetFaces(k, std::move(kept));
    }
    return any;
  };

  struct Solved {
    bool ok = false;
    double cost = 0.0, smoothness = 0.0;
    Eigen::VectorXd x, grad;
    std::string message;
    internal::QcqpSolution solution;  // the convex solve's, for warm starts
  };
  // A trial of the descent gets fewer iterations: a trial that needs many is near infeasible
  // (too short), and a shorter step serves as well. A trial of the descent (warm: the accepted
  // solution it starts from) is solved to kTrialOptimality and given up early where it makes no
  // progress toward feasibility.
  auto solve = [&](const Eigen::VectorXd& durations, const Eigen::VectorXd& start_x,
                   int max_iterations = 500, const internal::QcqpSolution* warm = nullptr) {
    Solved s;
    std::vector<int> linear_exp, norm_exp;
    Qcqp p;
    internal::QcqpSolution sol;
    for (int round = 0; round < 8; ++round) {
      p = problem.Build(durations, &linear_exp, &norm_exp);
      p.start = start_x;
      const bool first = out.convex_solves == 0;
      internal::BandedOptions banded;
      banded.max_iterations = max_iterations;
      if (warm != nullptr) {
        banded.optimality_tolerance = kTrialOptimality;
        banded.give_up_early = true;
        banded.warm = round == 0 ? warm : nullptr;  // added faces change the rows
      }
      sol = options.solver == CorridorSolver::kBanded
                ? internal::SolveQcqpBanded(p, 0.1 * safety, banded)
                : internal::SolveQcqp(p, 0.1 * safety, max_iterations);
      ++out.convex_solves;
      out.solver_iterations += sol.iterations;
      if (trace) {
        std::fprintf(stderr, "solve %d: T sum %.4f, %s after %d (%s)\n", out.convex_solves,
                     durations.sum(), sol.converged ? "converged" : "failed", sol.iterations,
                     sol.message.c_str());
      }
      if (!sol.converged && first && options.solver == CorridorSolver::kBanded) {
        // The first solve decides between an answer and none: Ipopt gets a second opinion.
        sol = internal::SolveQcqp(p, 0.1 * safety, max_iterations);
        ++out.convex_solves;
        ++out.ipopt_fallbacks;
        out.solver_iterations += sol.iterations;
      }
      if (!sol.converged) {
        s.message = sol.message;
        return s;
      }
      if (!crossed_faces(sol.x)) break;  // no face left out is crossed
      if (round == 7) {
        s.message = "faces left out were still crossed after 8 rounds";
        return s;
      }
    }
    s.ok = true;
    s.x = sol.x;
    s.smoothness = problem.CostGradient(p, sol, durations, linear_exp, norm_exp, &s.grad);
    s.cost = s.smoothness + options.time_weight * durations.sum();
    s.solution = std::move(sol);
    return s;
  };

  Solved best = solve(T, x0);
  if (!best.ok) {
    // Longer durations make every limit easier; try once more before giving up.
    if (options.durations.empty()) {
      T *= 3.0;
      best = solve(T, x0);
    }
    if (!best.ok) {
      return fail(CorridorStatus::kInfeasible,
                  "no trajectory meets the limits and boundary states (" + best.message + ")");
    }
  }
  if (whole) {
    // The reference: Ipopt on the whole problem from the first convex solution.
    const internal::QcqpSolution full =
        internal::SolveFull(problem.BuildFull(T, best.x), 0.1 * safety);
    ++out.convex_solves;
    out.solver_iterations += full.iterations;
    if (!full.converged) return fail(CorridorStatus::kSolverFailed, full.message);
    const int controls = N * 3 * (n + 1);
    best.x = full.x.head(controls);
    T = full.x.tail(N).array().exp();
    std::vector<int> linear_exp, norm_exp;
    const Qcqp p = problem.Build(T, &linear_exp, &norm_exp);
    best.smoothness = internal::QcqpCost(p, best.x, nullptr);
    best.cost = best.smoothness + options.time_weight * T.sum();
  } else if (options.durations.empty()) {
    // Time allocation: quasi-Newton (BFGS) descent on tau = log T, with the gradient from the
    // convex problem's multipliers and a backtracking line search. A trial too short for the
    // limits has no feasible convex problem (the cost is infinite there), so the search backs
    // off from that wall; the optimum often lies close to it, where the smooth part and the
    // time trade off along the limits, and plain gradient descent zigzags there.
    Eigen::VectorXd tau = T.array().log();
    Eigen::VectorXd G = (T.array() * best.grad.array()).matrix();
    const double first_scale = 0.05 / std::max(G.cwiseAbs().maxCoeff(), 1e-300);  // ~5% at first
    Eigen::MatrixXd H = first_scale * Eigen::MatrixXd::Identity(N, N);            // inverse Hessian
    bool fresh = true;
    int small = 0;
    double last_alpha = 1.0;
    // Steps that lower the cost count as iterations; a line search that fails resets the
    // quasi-Newton matrix, and fails the descent if it fails again.
    for (int it = 0; it < options.max_time_iterations;) {
      Eigen::VectorXd d = -H * G;
      if (!(G.dot(d) < 0.0)) {
        H = first_scale * Eigen::MatrixXd::Identity(N, N);
        d = -H * G;
        fresh = true;
      }
      const double longest = d.cwiseAbs().maxCoeff();
      if (longest > 0.5) d *= 0.5 / longest;  // at most a factor e^0.5 per step
      // The line search starts where the last one ended, grown threefold: near the wall of
      // infeasible durations the quasi-Newton step keeps pointing into it.
      bool accepted = false;
      double alpha = std::min(1.0, 3.0 * last_alpha);
      for (int back = 0; back < 8 && !accepted; ++back, alpha *= 0.3) {
        const Eigen::VectorXd trial_tau = tau + alpha * d;
        Solved trial = solve(trial_tau.array().exp(), best.x, 60, &best.solution);
        if (!trial.ok || trial.cost > best.cost + 1e-4 * alpha * G.dot(d)) continue;
        const double decrease = (best.cost - trial.cost) / std::max(std::abs(best.cost), 1e-300);
        const Eigen::VectorXd step = trial_tau - tau;
        tau = trial_tau;
        T = tau.array().exp();
        best = std::move(trial);
        const Eigen::VectorXd G_new = (T.array() * best.grad.array()).matrix();
        const Eigen::VectorXd y = G_new - G;
        G = G_new;
        const double sy = step.dot(y);
        if (sy > 1e-12 * step.norm() * y.norm()) {
          if (fresh) H = (sy / y.squaredNorm()) * Eigen::MatrixXd::Identity(N, N);
          const double rho = 1.0 / sy;
          const Eigen::VectorXd Hy = H * y;
          H += (rho * rho * y.dot(Hy) + rho) * step * step.transpose() -
               rho * (Hy * step.transpose() + step * Hy.transpose());
          fresh = false;
        }
        accepted = true;
        ++it;
        last_alpha = alpha;
        small = decrease < options.time_tolerance ? small + 1 : 0;
        if (trace) std::fprintf(stderr, "  accepted: cost %.9g (-%.2e)\n", best.cost, decrease);
      }
      if (!accepted) {
        if (fresh) break;  // not even a short gradient step lowers the cost
        H = first_scale * Eigen::MatrixXd::Identity(N, N);
        fresh = true;
        continue;
      }
      if (small >= 2) break;  // two steps in a row that gain less than the tolerance
    }
  }

  // The pieces, and the exact check of everything the result promises.
  for (int k = 0; k < N; ++k) {
    BezierPiece piece;
    piece.duration = T(k);
    piece.region = sequence[k];
    for (int i = 0; i <= n; ++i) {
      piece.control.emplace_back(best.x((3 * k) * (n + 1) + i), best.x((3 * k + 1) * (n + 1) + i),
                                 best.x((3 * k + 2) * (n + 1) + i));
    }
    out.curve.pieces.push_back(std::move(piece));
  }
  const std::string why =
      internal::CheckCorridorTrajectory(out.curve, map, start, goal, options, std::max(size, 1e-9));
  if (!why.empty()) return fail(CorridorStatus::kSolverFailed, why);
  out.status = CorridorStatus::kSolved;
  out.cost = best.cost;
  out.smoothness = best.smoothness;
  out.duration = out.curve.Duration();
  for (const BezierPiece& piece : out.curve.pieces) {
    const int samples = 8 * piece.degree();
    for (int s = 0; s <= samples; ++s) {
      const double t = piece.duration * s / samples;
      out.peak_speed = std::max(out.peak_speed, piece.Evaluate(t, 1).norm());
      out.peak_acceleration = std::max(out.peak_acceleration, piece.Evaluate(t, 2).norm());
    }
  }
  out.solve_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

namespace internal {

std::string CheckCorridorTrajectory(const PiecewiseBezier& curve, const FreeSpaceMap& map,
                                    const State& start, const State& goal, const CorridorOptions& o,
                                    double size) {
  const std::vector<BezierPiece>& pieces = curve.pieces;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const BezierPiece& p = pieces[k];
    const Polytope P = Eroded(map.regions[p.region].polytope, o.robot_radius);
    for (size_t i = 0; i < p.control.size(); ++i) {
      if (!p.control[i].allFinite() || Violation(P, p.control[i]) > 0.0) {
        return "control point " + std::to_string(i) + " of piece " + std::to_string(k) +
               " lies outside region " + std::to_string(p.region) + " eroded by the robot radius";
      }
    }
    for (const Vec3& v : p.DerivativeControl(1)) {
      if (!(v.norm() <= o.max_velocity)) {
        return "piece " + std::to_string(k) + " exceeds the velocity limit (" + Num(v.norm()) + ")";
      }
    }
    for (const Vec3& a : p.DerivativeControl(2)) {
      if (!(a.norm() <= o.max_acceleration)) {
        return "piece " + std::to_string(k) + " exceeds the acceleration limit (" + Num(a.norm()) +
               ")";
      }
    }
  }
  auto close = [&](const Vec3& a, const Vec3& b, double scale) {
    return (a - b).norm() <= 1e-5 * std::max(scale, 1.0);
  };
  const int orders = std::min(o.continuity, 2);
  const BezierPiece &first = pieces.front(), &last = pieces.back();
  const Vec3 start_d[3] = {start.position, start.velocity, start.acceleration};
  const Vec3 goal_d[3] = {goal.position, goal.velocity, goal.acceleration};
  const double scales[3] = {size, o.max_velocity, o.max_acceleration};
  for (int r = 0; r <= orders; ++r) {
    if (!close(first.Evaluate(0.0, r), start_d[r], scales[r]) ||
        !close(last.Evaluate(last.duration, r), goal_d[r], scales[r])) {
      return "derivative " + std::to_string(r) + " misses the start or goal state";
    }
  }
  for (size_t k = 0; k + 1 < pieces.size(); ++k) {
    for (int r = 0; r <= o.continuity; ++r) {
      const Vec3 left = pieces[k].Evaluate(pieces[k].duration, r);
      const Vec3 right = pieces[k + 1].Evaluate(0.0, r);
      if (!close(left, right, std::max(left.norm(), r == 0 ? size : 1.0))) {
        return "derivative " + std::to_string(r) + " jumps at junction " + std::to_string(k) +
               " (" + Num((left - right).norm()) + ")";
      }
    }
  }
  return "";
}

}  // namespace internal

std::vector<TrajectorySample> SampleTrajectory(const PiecewiseBezier& curve, double dt) {
  std::vector<TrajectorySample> out;
  if (!(dt > 0.0) || curve.pieces.empty()) return out;
  const double end = curve.Duration();
  const long steps = static_cast<long>(std::floor(end / dt));
  for (long s = 0; s <= steps + 1; ++s) {
    const double t = std::min(s * dt, end);
    out.push_back({t, curve.Evaluate(t, 0), curve.Evaluate(t, 1), curve.Evaluate(t, 2),
                   curve.Evaluate(t, 3)});
    if (t >= end) break;
  }
  return out;
}

}  // namespace navspace::trajectory
