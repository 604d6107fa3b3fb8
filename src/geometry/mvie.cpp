#include "navspace/geometry/mvie.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "navspace/core/error.h"

namespace navspace {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

// Unknowns x = (C00, C11, C22, C01, C02, C12, d0, d1, d2).
Mat3 UnpackC(const Vec9& x) {
  Mat3 C;
  C << x(0), x(3), x(4), x(3), x(1), x(5), x(4), x(5), x(2);
  return C;
}

Vec9 Pack(const Mat3& C, const Vec3& d) {
  Vec9 x;
  x << C(0, 0), C(1, 1), C(2, 2), C(0, 1), C(0, 2), C(1, 2), d;
  return x;
}

// v = C a as a linear map of the six entries of C.
Mat36 ApplyMap(const Vec3& a) {
  Mat36 M;
  M << a(0), 0, 0, a(1), a(2), 0,  //
      0, a(1), 0, a(0), 0, a(2),   //
      0, 0, a(2), 0, a(0), a(1);
  return M;
}

// The barrier objective t * (-log det C) - sum log(s_i^2 - |C a_i|^2), s_i = b_i - a_i . d > 0:
// the standard self-concordant barrier of the second-order cone |C a_i| <= s_i (parameter 2 per
// face), so damped Newton needs few steps per stage. Returns +inf outside the domain.
double Objective(const Polytope& P, const Vec9& x, double t) {
  const Mat3 C = UnpackC(x);
  Eigen::LLT<Mat3> llt(C);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Mat3& L = llt.matrixL();
  const double log_det = 2.0 * (std::log(L(0, 0)) + std::log(L(1, 1)) + std::log(L(2, 2)));
  if (!std::isfinite(log_det)) return std::numeric_limits<double>::infinity();
  const Vec3 d = x.tail<3>();
  double barrier = 0.0;
  for (int i = 0; i < P.num_faces(); ++i) {
    const Vec3 a = P.A().row(i).transpose();
    const double s = P.b()(i) - a.dot(d);
    const double q = s * s - (C * a).squaredNorm();
    if (!(s > 0.0) || !(q > 0.0)) return std::numeric_limits<double>::infinity();
    barrier -= std::log(q);
  }
  return -t * log_det + barrier;
}

// Per face, the constant parts of its derivatives: M_i (v = C a_i = M_i c) and M_i^T M_i.
struct FaceMaps {
  std::vector<Mat36> M;
  std::vector<Eigen::Matrix<double, 6, 6>> MtM;
  explicit FaceMaps(const Polytope& P) : M(P.num_faces()), MtM(P.num_faces()) {
    for (int i = 0; i < P.num_faces(); ++i) {
      M[i] = ApplyMap(P.A().row(i).transpose());
      MtM[i] = M[i].transpose() * M[i];
    }
  }
};

// Gradient and Hessian of the barrier objective at a point of its domain.
// Also returns g0, the gradient of -log det C alone (for the central-path tangent).
void Derivatives(const Polytope& P, const FaceMaps& maps, const Vec9& x, double t, Vec9* g,
                 Mat9* H, Vec9* g0) {
  const Mat3 C = UnpackC(x);
  const Mat3 Q = C.inverse();
  const Vec3 d = x.tail<3>();
  g->setZero();
  g0->setZero();
  H->setZero();

  // -log det C: gradient -tr(Q E_k), Hessian tr(Q E_k Q E_l), E_k the symmetric basis.
  static const int kRow[6] = {0, 1, 2, 0, 0, 1};
  static const int kCol[6] = {0, 1, 2, 1, 2, 2};
  Mat3 QE[6];
  for (int k = 0; k < 6; ++k) {
    Mat3 E = Mat3::Zero();
    E(kRow[k], kCol[k]) = 1.0;
    E(kCol[k], kRow[k]) = 1.0;
    QE[k] = Q * E;
    (*g0)(k) = -QE[k].trace();
    (*g)(k) = t * (*g0)(k);
  }
  for (int k = 0; k < 6; ++k) {
    for (int l = k; l < 6; ++l) {
      const double h = t * (QE[k].array() * QE[l].transpose().array()).sum();
      (*H)(k, l) = h;
      (*H)(l, k) = h;
    }
  }

  // -log q_i, q_i = s_i^2 - |v_i|^2, s_i = b_i - a_i.d, v_i = C a_i = M_i c:
  //   grad q = (-2 M^T v, -2 s a),  hess q = blockdiag(-2 M^T M, 2 a a^T),
  //   grad(-log q) = -grad q / q,   hess(-log q) = grad q grad q^T / q^2 - hess q / q.
  for (int i = 0; i < P.num_faces(); ++i) {
    const Vec3 a = P.A().row(i).transpose();
    const Vec3 v = C * a;
    const double s = P.b()(i) - a.dot(d);
    const double q = s * s - v.squaredNorm();
    Vec9 gq;
    gq.head<6>() = -2.0 * (maps.M[i].transpose() * v);
    gq.tail<3>() = -2.0 * s * a;
    *g -= gq / q;
    H->noalias() += (gq * gq.transpose()) / (q * q);
    H->topLeftCorner<6, 6>() += (2.0 / q) * maps.MtM[i];
    H->bottomRightCorner<3, 3>() -= (2.0 / q) * (a * a.transpose());
  }
}

// Smallest slack of the polytope at x and its face.
double MinSlack(const Polytope& P, const Vec3& x) { return -P.SignedViolation(x); }

}  // namespace

void MvieOptions::Validate() const {
  if (!(gap_tolerance > 0.0 && gap_tolerance <= 1e-2)) {
    throw OptionError("mvie.gap_tolerance", std::to_string(gap_tolerance),
                      "0 < gap_tolerance <= 1e-2");
  }
  if (max_newton_iterations < 1) {
    throw OptionError("mvie.max_newton_iterations", std::to_string(max_newton_iterations),
                      "max_newton_iterations >= 1");
  }
}

MvieResult SolveMvie(const Polytope& P, const Vec3& interior, const MvieOptions& options,
                     const Ellipsoid* start) {
  options.Validate();
  MvieResult result;
  const int m = P.num_faces();
  if (m < 4) {
    result.message = "polytope has " + std::to_string(m) + " faces; a bounded one needs at least 4";
    return result;
  }
  const double slack = MinSlack(P, interior);
  if (!(slack > 0.0) || !interior.allFinite()) {
    result.message = "start point is not strictly inside the polytope (slack " +
                     std::to_string(slack) + ")";
    return result;
  }

  // Feasible start: the warm start shrunk about its centre until it fits, else a small ball.
  Mat3 C0 = 0.5 * slack * Mat3::Identity();
  Vec3 d0 = interior;
  if (start != nullptr && start->C.allFinite() && start->d.allFinite()) {
    const double s_d = MinSlack(P, start->d);
    if (s_d > 0.0 && Eigen::LLT<Mat3>(start->C).info() == Eigen::Success) {
      double reach = 0.0;
      for (int i = 0; i < m; ++i) {
        const Vec3 a = P.A().row(i).transpose();
        const double room = P.b()(i) - a.dot(start->d);
        reach = std::max(reach, (start->C * a).norm() / room);
      }
      const double scale = std::min(1.0, 0.9 / reach);
      C0 = scale * start->C;
      d0 = start->d;
    }
  }

  const FaceMaps maps(P);
  Vec9 x = Pack(C0, d0);
  double t = 1.0;
  constexpr double kMu = 100.0;          // barrier parameter growth per stage
  // Newton decrement^2 / 2 at which a stage counts as centred; its suboptimality adds at most
  // kCentering / t to the gap bound m / t.
  constexpr double kCentering = 1e-6;
  constexpr double kUnbounded = 1e12;    // |C| beyond this means the polytope is unbounded
  int iterations = 0;
  Vec9 g, g0;
  Mat9 H;
  {
    // Start at the t for which x is most nearly central: the t minimising the Newton decrement
    // |t g0 + g_barrier| in the H^-1 norm (H taken at t = 1). A warm start close to the optimum
    // then skips the early stages.
    Derivatives(P, maps, x, 1.0, &g, &H, &g0);
    const Eigen::LDLT<Mat9> ldlt(H);
    const Vec9 gb = g - g0;
    const Vec9 h0 = ldlt.solve(g0);
    const double t_best = -gb.dot(h0) / g0.dot(h0);
    if (std::isfinite(t_best)) t = std::clamp(t_best, 1.0, 0.1 * m / options.gap_tolerance);
  }
  while (true) {
    // Centre for the current t by damped Newton.
    bool centred = false;
    Eigen::LDLT<Mat9> ldlt;
    while (iterations < options.max_newton_iterations) {
      Derivatives(P, maps, x, t, &g, &H, &g0);
      ldlt.compute(H);
      const Vec9 step = -ldlt.solve(g);
      const double decrement2 = -g.dot(step);
      ++iterations;
      if (!step.allFinite()) break;
      if (decrement2 / 2.0 <= kCentering) {
        centred = true;
        break;
      }
      const double f0 = Objective(P, x, t);
      double alpha = 1.0;
      Vec9 trial = x + step;
      double f1 = Objective(P, trial, t);
      while (!(f1 <= f0 - 0.25 * alpha * decrement2) && alpha > 1e-12) {
        alpha *= 0.5;
        trial = x + alpha * step;
        f1 = Objective(P, trial, t);
      }
      if (!(f1 < std::numeric_limits<double>::infinity())) break;
      if (f1 >= f0) {
        // No descent at machine precision: the centre is as good as doubles allow.
        centred = true;
        break;
      }
      x = trial;
      if (x.head<6>().cwiseAbs().maxCoeff() > kUnbounded) {
        result.message = "polytope appears unbounded (ellipsoid grew past 1e12)";
        result.ellipsoid = {UnpackC(x), x.tail<3>()};
        result.newton_iterations = iterations;
        return result;
      }
    }
    result.gap_bound = (2.0 * m + kCentering) / t;
    if (!centred) {
      result.message = "Newton iteration limit " + std::to_string(options.max_newton_iterations) +
                       " reached with gap bound " + std::to_string(result.gap_bound);
      break;
    }
    if (result.gap_bound <= options.gap_tolerance) {
      result.converged = true;
      result.message = "converged";
      break;
    }
    // Predictor: the central path behaves like x(t) = x* + c / t, whose tangent
    // dx/dt = -H^-1 grad(-log det C) gives c = -t^2 dx/dt, so the next centre is near
    // x + t (1 - t / t') dx/dt. The corrector then starts close to it. Shorten the leap where
    // it would leave the domain.
    const Vec9 dxdt = -ldlt.solve(g0);
    const double t_target = std::min(kMu * t, 4.0 * m / options.gap_tolerance);
    double t_next = t_target;
    auto predict = [&](double tn) { return Vec9(x + t * (1.0 - t / tn) * dxdt); };
    Vec9 predicted = predict(t_next);
    while (!(Objective(P, predicted, t_next) < std::numeric_limits<double>::infinity()) &&
           t_next > t * 1.01) {
      t_next = t + 0.5 * (t_next - t);
      predicted = predict(t_next);
    }
    if (Objective(P, predicted, t_next) < std::numeric_limits<double>::infinity() &&
        dxdt.allFinite()) {
      x = predicted;
      t = t_next;
    } else {
      t = t_target;
    }
  }
  result.ellipsoid = {UnpackC(x), x.tail<3>()};
  result.newton_iterations = iterations;
  return result;
}

}  // namespace navspace
