#include "navspace/geometry/chebyshev.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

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

Polytope Stack(const Polytope& P, const Polytope& Q) {
  Polytope::MatrixX3 A(P.num_faces() + Q.num_faces(), 3);
  Eigen::VectorXd b(A.rows());
  A << P.A(), Q.A();
  b << P.b(), Q.b();
  return Polytope(A, b);
}

}  // namespace

ChebyshevBall ComputeChebyshevBall(const Polytope& P, const Vec3& guess, double tolerance) {
  return Solve(P, guess, tolerance, nullptr);
}

ChebyshevBall ComputeIntersectionBall(const Polytope& P, const Polytope& Q, const Vec3& guess,
                                      double tolerance) {
  return Solve(Stack(P, Q), guess, tolerance, nullptr);
}

bool IntersectionDeeperThan(const Polytope& P, const Polytope& Q, const Vec3& guess,
                            double min_radius) {
  const ChebyshevBall ball =
      Solve(Stack(P, Q), guess, std::max(1e-12, 1e-3 * std::abs(min_radius)), &min_radius);
  return ball.ok && ball.radius > min_radius;
}

}  // namespace navspace
