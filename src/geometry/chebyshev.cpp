#include "navspace/geometry/chebyshev.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace navspace {
namespace {

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

// Barrier objective -t r - sum log(b_i - a_i.x - r) over y = (x, r).
double Objective(const Polytope& P, const Vec4& y, double t) {
  double f = -t * y(3);
  for (int i = 0; i < P.num_faces(); ++i) {
    const double s = P.b()(i) - P.A().row(i).dot(y.head<3>()) - y(3);
    if (!(s > 0.0)) return std::numeric_limits<double>::infinity();
    f -= std::log(s);
  }
  return f;
}

}  // namespace

namespace {

// The barrier method behind both entry points. With `decide` set, stops once the answer to
// "radius > *decide" is known: the iterate's radius is a lower bound, and for a centred iterate
// radius + m / t an upper one. Not ok if the iteration limit comes first (undecided).
ChebyshevBall Solve(const Polytope& P, const Vec3& guess, double tolerance, const double* decide) {
  ChebyshevBall ball;
  const int m = P.num_faces();
  if (m == 0 || !guess.allFinite()) return ball;
  // Start strictly feasible: r below the smallest slack at the guess by a scale-aware offset.
  const Eigen::VectorXd slack = P.b() - P.A() * guess;
  const double offset = std::max(
      1e-9, 0.5 * (slack.maxCoeff() - slack.minCoeff()) + 1e-3 * slack.cwiseAbs().maxCoeff());
  Vec4 y;
  y << guess, slack.minCoeff() - offset;
  const double scale = std::max({1.0, slack.cwiseAbs().maxCoeff(), guess.cwiseAbs().maxCoeff()});
  double t = 1.0 / offset;
  constexpr double kMu = 20.0;
  int iterations = 0;
  constexpr int kMaxIterations = 400;
  while (iterations < kMaxIterations) {
    // Centre for this t. The duality bound m / t holds only for a centred iterate.
    bool centred = false, stalled = false;
    while (iterations < kMaxIterations) {
      Vec4 g = Vec4::Zero();
      g(3) = -t;
      Mat4 H = Mat4::Zero();
      for (int i = 0; i < m; ++i) {
        Vec4 w;
        w << P.A().row(i).transpose(), 1.0;
        const double s = P.b()(i) - w.head<3>().dot(y.head<3>()) - y(3);
        g += w / s;
        H.noalias() += w * w.transpose() / (s * s);
      }
      const Eigen::LDLT<Mat4> ldlt(H);
      const Vec4 step = -ldlt.solve(g);
      ++iterations;
      const double decrement2 = -g.dot(step);
      if (!step.allFinite() || !(decrement2 >= 0.0)) {
        stalled = true;
        break;
      }
      if (decrement2 / 2.0 <= 1e-12) {
        centred = true;
        break;
      }
      const double f0 = Objective(P, y, t);
      double alpha = 1.0;
      double f1 = Objective(P, y + step, t);
      while (!(f1 <= f0 - 0.25 * alpha * decrement2) && alpha > 1e-14) {
        alpha *= 0.5;
        f1 = Objective(P, y + alpha * step, t);
      }
      if (!(f1 < f0)) {
        // Stalled at round-off: centred as closely as the barrier's value can tell (its
        // rounding grows with t, so the test is relative to it).
        centred = decrement2 / 2.0 <= std::max(1e-6, 1e-12 * std::abs(f0));
        stalled = !centred;
        break;
      }
      y += alpha * step;
      if (std::abs(y(3)) > 1e12 * scale || y.head<3>().cwiseAbs().maxCoeff() > 1e12 * scale) {
        return ball;  // unbounded
      }
    }
    if (decide != nullptr) {
      // A feasible radius above decides yes at any time; the upper bound only when centred.
      const double r_now = -P.SignedViolation(y.head<3>());
      if (r_now > *decide || (centred && y(3) + m / t < *decide)) {
        ball.ok = true;
        break;
      }
    }
    if (centred && m / t <= tolerance) {
      ball.ok = true;
      break;
    }
    if (stalled) break;  // a larger t cannot centre better: not ok
    t *= kMu;
  }
  ball.center = y.head<3>();
  // Report the radius the centre actually achieves (exact for the returned centre).
  ball.radius = -P.SignedViolation(ball.center);
  return ball;
}

// The exact ball by the simplex method on the LP's dual (4 equality rows, one column per face):
//
//   min  sum_i lambda_i (b_i - a_i . o)   s.t.  sum_i lambda_i (a_i, 1) = (0, 0, 0, 1),  lambda >=
//   0,
//
// whose optimum is the largest radius and whose simplex multipliers are (centre - o, radius):
// the ball touches the four faces of the final basis. Coordinates about `origin` keep precision
// far from the map's origin. Revised simplex with the 4 x 4 basis inverse, two phases (phase 1
// on four artificial columns), Bland's rule (no cycling on the degenerate corners boxes and
// IRIS faces give). A few microseconds for 50 faces, against some 40 for the barrier method.
// False where it cannot answer (an iteration limit, a singular pivot): the caller falls back to
// the barrier method. *unbounded where the dual is infeasible: balls of any size fit.
bool SimplexBall(const Polytope& P, const Vec3& origin, Vec3* center, double* radius,
                 bool* unbounded) {
  const int m = P.num_faces();
  *unbounded = false;
  const Polytope::MatrixX3& A = P.A();
  Eigen::VectorXd cost(m);
  for (int j = 0; j < m; ++j) cost(j) = P.b()(j) - A.row(j).dot(origin);
  if (!cost.allFinite() || !A.allFinite()) return false;
  const double cost_scale = 1.0 + cost.cwiseAbs().maxCoeff();
  // The faces' columns (a_j, 1), packed once: the pricing reads them column after column, and
  // made from A's strided rows each time they went through the stack (a store the next load
  // could not forward from), most of the method's time. The same numbers, the same sums.
  thread_local Eigen::Matrix<double, 4, Eigen::Dynamic> faces;
  faces.resize(4, m);
  faces.topRows<3>() = A.transpose();
  faces.row(3).setOnes();
  // Column j of the constraint matrix: (a_j, 1) for a face, e_(j - m) for an artificial.
  auto column = [&](int j) -> Vec4 {
    if (j < m) return faces.col(j);
    return Vec4::Unit(j - m);
  };
  std::array<int, 4> basis = {m, m + 1, m + 2, m + 3};
  Mat4 inverse = Mat4::Identity();  // of the basis matrix
  Vec4 value(0.0, 0.0, 0.0, 1.0);   // the basic variables
  std::vector<char> in_basis(m + 4, 0);
  for (const int j : basis) in_basis[j] = 1;
  constexpr double kPivot = 1e-11;
  const int max_pivots = 50 * (m + 4);
  int pivots = 0;
  auto pivot = [&](int row, int entering, const Vec4& u) {
    const double p = u(row);
    Vec4 pivot_row = inverse.row(row).transpose() / p;
    for (int k = 0; k < 4; ++k) {
      if (k == row) continue;
      inverse.row(k) -= u(k) * pivot_row.transpose();
    }
    inverse.row(row) = pivot_row.transpose();
    const double step = value(row) / p;
    value -= step * u;
    value(row) = step;
    in_basis[basis[row]] = 0;
    basis[row] = entering;
    in_basis[entering] = 1;
  };
  // Minimises c over the feasible basic solutions from the current basis; faces only enter in
  // phase 2 (artificials never re-enter). False on the iteration limit or an unbounded ray.
  auto run = [&](const auto& c, double tolerance) {
    while (pivots < max_pivots) {
      Vec4 cb;
      for (int k = 0; k < 4; ++k) cb(k) = c(basis[k]);
      const Vec4 y = inverse.transpose() * cb;
      int entering = -1;
      for (int j = 0; j < m; ++j) {  // Bland: the lowest index with a negative reduced cost
        if (in_basis[j]) continue;
        if (c(j) - y.dot(column(j)) < -tolerance) {
          entering = j;
          break;
        }
      }
      if (entering < 0) return true;
      const Vec4 u = inverse * column(entering);
      int row = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 4; ++k) {
        if (!(u(k) > kPivot)) continue;
        const double ratio = std::max(0.0, value(k)) / u(k);
        if (ratio < best || (row >= 0 && ratio == best && basis[k] < basis[row])) {
          best = ratio;
          row = k;
        }
      }
      if (row < 0) return false;  // unbounded ray of the dual: cannot happen (primal feasible)
      pivot(row, entering, u);
      ++pivots;
    }
    return false;
  };
  // Phase 1: minimise the artificials.
  const auto phase1 = [&](int j) { return j < m ? 0.0 : 1.0; };
  if (!run(phase1, 1e-12)) return false;
  double artificial = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (basis[k] >= m) artificial += value(k);
  }
  if (artificial > 1e-9) {
    *unbounded = true;  // no convex combination of the (a_i, 1) gives (0, 0, 0, 1)
    return false;
  }
  // Artificials left in the basis at zero: pivot them out on any face whose entry is nonzero
  // (a row with none is redundant: the normals span less than 3-D, and its multiplier is free).
  for (int k = 0; k < 4; ++k) {
    if (basis[k] < m) continue;
    for (int j = 0; j < m; ++j) {
      if (in_basis[j]) continue;
      const Vec4 u = inverse * column(j);
      if (std::abs(u(k)) > 1e-9) {
        pivot(k, j, u);
        break;
      }
    }
  }
  // Phase 2: the faces' costs; an artificial still basic (a redundant row) costs nothing.
  const auto phase2 = [&](int j) { return j < m ? cost(j) : 0.0; };
  if (!run(phase2, 1e-12 * cost_scale)) return false;
  Vec4 cb;
  for (int k = 0; k < 4; ++k) cb(k) = phase2(basis[k]);
  const Vec4 y = inverse.transpose() * cb;
  if (!y.allFinite()) return false;
  *center = origin + y.head<3>();
  *radius = y(3);
  return true;
}

Polytope Stack(const Polytope& P, const Polytope& Q) {
  Polytope::MatrixX3 A(P.num_faces() + Q.num_faces(), 3);
  Eigen::VectorXd b(A.rows());
  A << P.A(), Q.A();
  b << P.b(), Q.b();
  return Polytope(A, b);
}

// The exact ball where the simplex method answers, else the barrier method's.
ChebyshevBall Ball(const Polytope& P, const Vec3& guess, double tolerance) {
  ChebyshevBall ball;
  if (P.num_faces() == 0 || !guess.allFinite()) return ball;
  bool unbounded = false;
  if (SimplexBall(P, guess, &ball.center, &ball.radius, &unbounded)) {
    ball.ok = true;
    // The radius the centre achieves (exact for the returned centre).
    ball.radius = -P.SignedViolation(ball.center);
    return ball;
  }
  if (unbounded) return ChebyshevBall();
  return Solve(P, guess, tolerance, nullptr);
}

}  // namespace

ChebyshevBall ComputeChebyshevBall(const Polytope& P, const Vec3& guess, double tolerance) {
  return Ball(P, guess, tolerance);
}

ChebyshevBall ComputeIntersectionBall(const Polytope& P, const Polytope& Q, const Vec3& guess,
                                      double tolerance) {
  return Ball(Stack(P, Q), guess, tolerance);
}

bool IntersectionDeeperThan(const Polytope& P, const Polytope& Q, const Vec3& guess,
                            double min_radius) {
  const ChebyshevBall ball = Ball(Stack(P, Q), guess, std::max(1e-12, 1e-3 * std::abs(min_radius)));
  return ball.ok && ball.radius > min_radius;
}

}  // namespace navspace
