#include "navspace/geometry/mvie.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "navspace/core/error.h"

namespace navspace {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// The factors A = L D L^T (L unit lower triangular, D diagonal) of a symmetric positive definite
// N x N matrix, from its lower triangle, and solves with them. Loops of fixed length, and no
// square roots on the chain of dependent steps: at N = 9, Eigen's LLT (its blocked code's
// unblocked kernel and its triangular solves, with run-time lengths) took as long as the
// Hessian's sums over a few dozen faces. The nests are unrolled by pragma: GCC 12 at -O3 kept
// them as loops whose inner bounds it tracked at run time (the built-in world's inflation 125.5
// to 114.5 us a seed, the same arithmetic in the same order).
template <int N>
class FixedLdlt {
 public:
  // False where the matrix is not positive definite (or not finite).
  bool Compute(const Eigen::Matrix<double, N, N>& A) {
#pragma GCC unroll 9
    for (int j = 0; j < N; ++j) {
      double ld[N];  // L(j, k) D(k)
      double d = A(j, j);
#pragma GCC unroll 9
      for (int k = 0; k < j; ++k) {
        ld[k] = L_[j][k] * d_[k];
        d -= L_[j][k] * ld[k];
      }
      if (!(d > 0.0) || !(d < std::numeric_limits<double>::infinity())) return false;
      d_[j] = d;
      inv_[j] = 1.0 / d;
#pragma GCC unroll 9
      for (int i = j + 1; i < N; ++i) {
        double s = A(i, j);
#pragma GCC unroll 9
        for (int k = 0; k < j; ++k) s -= L_[i][k] * ld[k];
        L_[i][j] = s * inv_[j];
      }
    }
    return true;
  }
  // A^-1 b.
  Eigen::Matrix<double, N, 1> Solve(const Eigen::Matrix<double, N, 1>& b) const {
    double y[N];
#pragma GCC unroll 9
    for (int i = 0; i < N; ++i) {
      double s = b(i);
#pragma GCC unroll 9
      for (int k = 0; k < i; ++k) s -= L_[i][k] * y[k];
      y[i] = s;
    }
    Eigen::Matrix<double, N, 1> x;
#pragma GCC unroll 9
    for (int i = N - 1; i >= 0; --i) {
      double s = y[i] * inv_[i];
#pragma GCC unroll 9
      for (int k = i + 1; k < N; ++k) s -= L_[k][i] * x(k);
      x(i) = s;
    }
    return x;
  }
  // log det A. (The pivots' product stays in range as far as the solver reaches: with C's
  // entries near 1e+-100 the cones' s^2 - |C a|^2 are at its ends.)
  double LogDeterminant() const {
    double p = 1.0;
#pragma GCC unroll 9
    for (int i = 0; i < N; ++i) p *= d_[i];
    return std::log(p);
  }

 private:
  double L_[N][N];
  double d_[N];
  double inv_[N];
};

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

// The barrier objective
//   f_t(x) = t (-log det C) - sum_i log(s_i^2 - |C a_i|^2),   s_i = b_i - a_i . d > 0,
// whose terms are the standard self-concordant barrier of the second-order cone |C a_i| <= s_i
// (parameter 2 per face), so damped Newton needs few steps per stage. Evaluated with loops of
// our own over the faces (v = C a_i, C symmetric): at a few dozen faces, matrix products'
// packing costs more than the arithmetic (Eigen's lazyProduct and rankUpdate of the Hessian's
// sum were slower than Derivatives' rows). One Barrier per solve: Derivatives writes its scratch
// rows, so it is not for several threads at once.
class Barrier {
 public:
  explicit Barrier(const Polytope& P)
      : a0_(P.A().col(0).data()),
        a1_(P.A().col(1).data()),
        a2_(P.A().col(2).data()),
        b_(P.b().data()),
        m_(P.num_faces()),
        rows_(9 * static_cast<size_t>(m_)) {}

  // +inf outside the domain.
  double Value(const Vec9& x, double t) const {
    FixedLdlt<3> ldlt;
    if (!ldlt.Compute(UnpackC(x))) return std::numeric_limits<double>::infinity();
    const double log_det = ldlt.LogDeterminant();
    if (!std::isfinite(log_det)) return std::numeric_limits<double>::infinity();
    // sum log q_i as the log of a product kept in range: each q_i split into mantissa in
    // [1, 2) and exponent (from its bits), the mantissas multiplied in groups of 16 (below
    // 2^16), so a few logarithms instead of one per face.
    double sum_log = 0.0, product = 1.0;
    long exponent = 0;
    int grouped = 0;
    for (int i = 0; i < m_; ++i) {
      const FaceTerms f = Face(x, i);
      const double s = f.s, q = f.q;
      if (!(s > 0.0) || !(q > 0.0) || !(q < std::numeric_limits<double>::infinity())) {
        return std::numeric_limits<double>::infinity();
      }
      if (q < std::numeric_limits<double>::min()) {
        sum_log += std::log(q);  // subnormal: no exponent field to split off
        continue;
      }
      std::uint64_t bits;
      std::memcpy(&bits, &q, sizeof bits);
      exponent += static_cast<long>((bits >> 52) & 0x7ff) - 1023;
      bits = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
      double mantissa;
      std::memcpy(&mantissa, &bits, sizeof mantissa);
      product *= mantissa;
      if (++grouped == 16) {
        sum_log += std::log(product);
        product = 1.0;
        grouped = 0;
      }
    }
    sum_log += std::log(product) + static_cast<double>(exponent) * kLn2;
    return -t * log_det - sum_log;
  }

  // Gradient g and Hessian H of f_t at x (in the domain; H's lower triangle only), and g0, the
  // gradient of -log det C alone (for the central-path tangent).
  void Derivatives(const Vec9& x, double t, Vec9* g, Mat9* H, Vec9* g0) const {
    const Mat3 C = UnpackC(x);
    const Mat3 Q = C.inverse();
    // -log q_i: grad q_i = (-2 M_i^T v_i, -2 s_i a_i), hess q_i = blockdiag(-2 M_i^T M_i, 2 a a^T)
    // with M_i c = C a_i; grad(-log q) = -grad q / q, hess(-log q) = grad q grad q^T / q^2 -
    // hess q / q. Summed over the faces: the gradients gi = -grad q_i / q_i, the lower triangle
    // of sum gi gi^T, and S = sum_i (2 / q_i) a_i a_i^T (lower triangle), in which the
    // Gauss-Newton block sum_i w_i M_i^T M_i is linear. In two passes: the faces' gi, component
    // by component into rows of `rows_`, then the 45 sums of products row by row, each with four
    // running sums (a quarter of the dependent additions of a rank-one update per face; 0.49
    // against 0.70 us at 26 faces on the development machine).
    const int m = m_;
    const size_t stride = static_cast<size_t>(m);  // row c of G is G[c * m, (c + 1) * m)
    double* G = rows_.data();
    double s00 = 0, s10 = 0, s20 = 0, s11 = 0, s21 = 0, s22 = 0;
    for (int i = 0; i < m; ++i) {
      const FaceTerms f = Face(x, i);
      const double ax = f.ax, ay = f.ay, az = f.az, vx = f.vx, vy = f.vy, vz = f.vz;
      const double w = 2.0 / f.q;
      const double ws = w * f.s;
      G[0 * stride + i] = w * ax * vx;
      G[1 * stride + i] = w * ay * vy;
      G[2 * stride + i] = w * az * vz;
      G[3 * stride + i] = w * (ay * vx + ax * vy);
      G[4 * stride + i] = w * (az * vx + ax * vz);
      G[5 * stride + i] = w * (az * vy + ay * vz);
      G[6 * stride + i] = ws * ax;
      G[7 * stride + i] = ws * ay;
      G[8 * stride + i] = ws * az;
      const double wx = w * ax, wy = w * ay, wz = w * az;
      s00 += wx * ax;
      s10 += wy * ax;
      s20 += wz * ax;
      s11 += wy * ay;
      s21 += wz * ay;
      s22 += wz * az;
    }
    double gs[9];
    // Straight into H (a 9 x 9 scratch copied over took a fifteenth of the derivatives' time).
    for (int c = 0; c < 9; ++c) {
      const double* u = G + c * stride;
      gs[c] = Sum(u, m);
      for (int r = c; r < 9; ++r) (*H)(r, c) = Dot(u, G + r * stride, m);
    }
    const double S[3][3] = {{s00, s10, s20}, {s10, s11, s21}, {s20, s21, s22}};
    // -log det C: gradient -tr(Q E_k), Hessian tr(Q E_k Q E_l), E_k the symmetric basis of the
    // six entries of C (one 1 on the diagonal, or two off it). With E_k = sum over its entries
    // (p, q) of e_p e_q^T: tr(Q E_k Q E_l) = sum Q_qr Q_sp and tr(E_k E_l S) = sum [q = r] S_sp
    // over (p, q) in k, (r, s) in l.
    for (int k = 0; k < 6; ++k) {
      double trace = 0.0;
      for (int e = 0; e < kEntries[k]; ++e) trace += Q(kEntry[k][e][1], kEntry[k][e][0]);
      (*g0)(k) = -trace;
    }
    g0->tail<3>().setZero();
    for (int k = 0; k < 9; ++k) (*g)(k) = t * (*g0)(k) + gs[k];
    for (int k = 0; k < 6; ++k) {
      for (int l = k; l < 6; ++l) {
        double qq = 0.0, gn = 0.0;
        for (int e = 0; e < kEntries[k]; ++e) {
          const int p = kEntry[k][e][0], q = kEntry[k][e][1];
          for (int f = 0; f < kEntries[l]; ++f) {
            const int r = kEntry[l][f][0], s = kEntry[l][f][1];
            qq += Q(q, r) * Q(s, p);
            if (q == r) gn += S[s][p];
          }
        }
        (*H)(l, k) += t * qq + gn;
      }
    }
    for (int c = 0; c < 3; ++c) {
      for (int r = c; r < 3; ++r) (*H)(6 + r, 6 + c) -= S[r][c];
    }
  }

 private:
  // Face i's normal a, v = C a, s = b - a . d and q = s^2 - |v|^2 at x.
  struct FaceTerms {
    double ax, ay, az, vx, vy, vz, s, q;
  };
  FaceTerms Face(const Vec9& x, int i) const {
    FaceTerms f;
    f.ax = a0_[i];
    f.ay = a1_[i];
    f.az = a2_[i];
    f.vx = x(0) * f.ax + x(3) * f.ay + x(4) * f.az;
    f.vy = x(3) * f.ax + x(1) * f.ay + x(5) * f.az;
    f.vz = x(4) * f.ax + x(5) * f.ay + x(2) * f.az;
    f.s = b_[i] - (f.ax * x(6) + f.ay * x(7) + f.az * x(8));
    f.q = f.s * f.s - (f.vx * f.vx + f.vy * f.vy + f.vz * f.vz);
    return f;
  }

  // Sums of u[0..m) and of u[i] v[i], with four running sums.
  static double Sum(const double* u, int m) {
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
    int i = 0;
    for (; i + 4 <= m; i += 4) {
      a0 += u[i];
      a1 += u[i + 1];
      a2 += u[i + 2];
      a3 += u[i + 3];
    }
    for (; i < m; ++i) a0 += u[i];
    return (a0 + a1) + (a2 + a3);
  }
  static double Dot(const double* u, const double* v, int m) {
    double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
    int i = 0;
    for (; i + 4 <= m; i += 4) {
      a0 += u[i] * v[i];
      a1 += u[i + 1] * v[i + 1];
      a2 += u[i + 2] * v[i + 2];
      a3 += u[i + 3] * v[i + 3];
    }
    for (; i < m; ++i) a0 += u[i] * v[i];
    return (a0 + a1) + (a2 + a3);
  }

  static constexpr double kLn2 = 0.69314718055994530942;
  // The entries (row, column) of the basis matrices E_k: C00, C11, C22, C01, C02, C12.
  static constexpr int kEntries[6] = {1, 1, 1, 2, 2, 2};
  static constexpr int kEntry[6][2][2] = {{{0, 0}, {0, 0}}, {{1, 1}, {1, 1}}, {{2, 2}, {2, 2}},
                                          {{0, 1}, {1, 0}}, {{0, 2}, {2, 0}}, {{1, 2}, {2, 1}}};
  const double* a0_;
  const double* a1_;
  const double* a2_;
  const double* b_;
  int m_;
  // The faces' gradients gi, one row of m per component (Derivatives' scratch).
  mutable std::vector<double> rows_;
};

// Smallest slack of the polytope at x and its face.
double MinSlack(const Polytope& P, const Vec3& x) { return -P.SignedViolation(x); }

}  // namespace

void MvieOptions::Validate() const {
  // The gap is absolute in log det, and the last stage's barrier value t log det C grows as
  // 2m / gap: past 1e-9 a line search no longer resolves it on polytopes of 60 faces (of 2000
  // stretched ones, 2 failed at 1e-10, 334 at 1e-11, 1468 at 1e-12; none at 1e-9).
  if (!(gap_tolerance >= 1e-9 && gap_tolerance <= 1.0)) {
    throw OptionError("mvie.gap_tolerance", std::to_string(gap_tolerance),
                      "1e-9 <= gap_tolerance <= 1 (finer is beyond double precision)");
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
    result.message =
        "start point is not strictly inside the polytope (slack " + std::to_string(slack) + ")";
    return result;
  }

  // Feasible start: the warm start where given, else the Dikin ellipsoid of the faces' log
  // barrier at the interior point, {x : (x - c)^T H (x - c) <= 1} with H = sum a_i a_i^T / s_i^2,
  // which already follows the polytope's shape (a ball would leave the first barrier stage much
  // more to do). The Dikin ellipsoid is shrunk about its centre until it fits with room to spare
  // (reach 0.9). A warm start strictly inside is kept as it is: it is typically a solve of a
  // nearby polytope or a looser solve of this one, near the central path, which shrinking would
  // leave; only one reaching a face is shrunk.
  auto fit = [&](const Mat3& C, const Vec3& d, double keep_below) {
    double reach = 0.0;
    for (int i = 0; i < m; ++i) {
      const Vec3 a = P.A().row(i).transpose();
      reach = std::max(reach, (C * a).norm() / (P.b()(i) - a.dot(d)));
    }
    return Mat3((reach < keep_below ? 1.0 : 0.9 / reach) * C);
  };
  Mat3 C0 = 0.5 * slack * Mat3::Identity();
  Vec3 d0 = interior;
  bool warm = false;
  if (start != nullptr && start->C.allFinite() && start->d.allFinite()) {
    if (MinSlack(P, start->d) > 0.0 && Eigen::LLT<Mat3>(start->C).info() == Eigen::Success) {
      C0 = fit(start->C, start->d, 1.0 - 1e-6);
      d0 = start->d;
      warm = true;
    }
  }
  if (!warm) {
    Mat3 H = Mat3::Zero();
    for (int i = 0; i < m; ++i) {
      const Vec3 a = P.A().row(i).transpose();
      const double s = P.b()(i) - a.dot(interior);
      H += a * a.transpose() / (s * s);
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(H);
    if (eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0.0) {
      const Mat3 dikin = eig.eigenvectors() *
                         eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                         eig.eigenvectors().transpose();
      C0 = fit(dikin, interior, 0.9);
    }
  }

  Barrier barrier(P);
  Vec9 x = Pack(C0, d0);
  double t = 1.0;
  // Barrier parameter growth per stage, and how loosely intermediate stages are centred (Newton
  // decrement lambda with lambda^2 / 2 below kLooseCentring, lambda <= sqrt 2): they only lead
  // to the last, whose point must be near enough to the central one for the gap bound. There
  // lambda^2 / 2 <= kCentering (lambda <= 1/2), and a point with decrement lambda < 1 at
  // parameter t is at most (nu + (lambda + sqrt(nu)) lambda / (1 - lambda)) / t from the optimum,
  // nu = 2m the barrier parameter (the cone barrier has 2 per face; Nesterov & Nemirovski's bound
  // for approximately centred points); t_final is set for that bound at lambda = 1/2, so the
  // last stage stops two quadratic steps sooner than at lambda = 0.1 for a t 15% higher. Short
  // stages loosely centred took the fewest Newton steps: on the built-in world (IRIS rounds to
  // 0.01 in log det, the last solve to 1e-3) 79 per seed, against 87 with the last stage centred
  // to 0.1, 112 at (20, 0.25) with the first round started from a small ball, and 83 at (8, 2)
  // with 0.1, which left some of the tests' polytopes with a Newton step that found no descent.
  constexpr double kMu = 8.0;
  constexpr double kLooseCentring = 1.0;
  constexpr double kCentering = 0.125;
  const double nu = 2.0 * m;
  auto gap_times_t = [nu](double lambda) {
    return nu + (lambda + std::sqrt(nu)) * lambda / (1.0 - lambda);
  };
  // |C| beyond 1e12 times the start's size means the polytope is unbounded. Relative, so the
  // answer does not depend on the units (an absolute 1e12 cut maps at scale 1e12 short).
  const double unbounded = 1e12 * std::max(slack, C0.cwiseAbs().maxCoeff());
  const double t_final = gap_times_t(std::sqrt(2.0 * kCentering)) / (0.5 * options.gap_tolerance);
  int iterations = 0;
  Vec9 g, g0;
  Mat9 H;
  {
    // Start at the t for which x is most nearly central: the t minimising the Newton decrement
    // |t g0 + g_barrier| in the H^-1 norm (H taken at t = 1). A warm start close to the optimum
    // then skips the early stages. Warm starts (shrunk to fit or not) begin kWarmLead times
    // higher: the first centring takes a step or two more, but a stage (its predictor and
    // centring) fewer. On the built-in world (free policy, 1 thread) 79 to 70 Newton steps a
    // seed, the inflation 110 to 104 us (old and new alternating, medians of 5),
    // the regions' union the same within the volume estimate's error (119.36 and 119.43 units^3,
    // +-0.18); 2 and 8 took 72 steps, 6 took 70.
    constexpr double kWarmLead = 4.0;
    barrier.Derivatives(x, 1.0, &g, &H, &g0);
    FixedLdlt<9> ldlt;
    if (ldlt.Compute(H)) {
      const Vec9 gb = g - g0;
      const Vec9 h0 = ldlt.Solve(g0);
      const double t_best = -gb.dot(h0) / g0.dot(h0);
      if (std::isfinite(t_best)) t = std::clamp((warm ? kWarmLead : 1.0) * t_best, 1.0, t_final);
    }
  }
  // The objective at (x, t) where known: the accepted trial's, or the predictor's best.
  double fx = 0.0;
  bool fx_known = false;
  while (true) {
    const bool last_stage = t >= t_final;
    const double centring = last_stage ? kCentering : kLooseCentring;
    // Centre for the current t by damped Newton.
    bool centred = false;
    // Unknown (no bound) until a Newton step of this stage computes it.
    double decrement2 = std::numeric_limits<double>::infinity();
    FixedLdlt<9> ldlt;
    while (iterations < options.max_newton_iterations) {
      barrier.Derivatives(x, t, &g, &H, &g0);
      ++iterations;
      if (!ldlt.Compute(H)) break;  // Hessian lost definiteness: give up honestly
      const Vec9 step = -ldlt.Solve(g);
      decrement2 = -g.dot(step);
      if (!step.allFinite() || !(decrement2 >= 0.0)) break;
      if (decrement2 / 2.0 <= centring) {
        centred = true;
        break;
      }
      const double f0 = fx_known ? fx : barrier.Value(x, t);
      double alpha = 1.0;
      Vec9 trial = x + step;
      double f1 = barrier.Value(trial, t);
      while (!(f1 <= f0 - 0.25 * alpha * decrement2) && alpha > 1e-12) {
        alpha *= 0.5;
        trial = x + alpha * step;
        f1 = barrier.Value(trial, t);
      }
      if (!(f1 < std::numeric_limits<double>::infinity())) break;
      if (f1 >= f0) {
        // No descent at machine precision (the decrement is above this stage's centring): the
        // point is as good as doubles allow. An intermediate stage fails; in the last, any
        // decrement below 1 bounds the gap, and the bound decides (at 1e-9 with 30 to 60 faces,
        // about 1 polytope in 150 stopped here with a gap far below it).
        centred = last_stage && decrement2 < 1.0;
        break;
      }
      x = trial;
      fx = f1;
      fx_known = true;
      if (x.head<6>().cwiseAbs().maxCoeff() > unbounded) {
        result.message = "polytope appears unbounded (ellipsoid grew past 1e12 times its start)";
        result.ellipsoid = {UnpackC(x), x.tail<3>()};
        result.newton_iterations = iterations;
        return result;
      }
    }
    // The bound at the decrement reached (none beyond lambda = 1).
    const double lambda = std::sqrt(decrement2);
    result.gap_bound =
        lambda < 1.0 ? gap_times_t(lambda) / t : std::numeric_limits<double>::infinity();
    if (!centred) {
      result.message =
          (iterations >= options.max_newton_iterations
               ? "Newton iteration limit " + std::to_string(options.max_newton_iterations) +
                     " reached"
               : std::string("Newton step failed (Hessian not positive definite, or no descent)")) +
          " with gap bound " + std::to_string(result.gap_bound);
      break;
    }
    if (last_stage) {
      result.converged = result.gap_bound <= options.gap_tolerance;
      result.message = result.converged ? "converged" : "gap bound above tolerance";
      break;
    }
    // Predictor: the central path behaves like x(t) = x* + c / t, whose tangent
    // dx/dt = -H^-1 grad(-log det C) gives c = -t^2 dx/dt, so the next centre is near
    // x + t (1 - t / t') dx/dt. Of the step lengths 1, 1/2, 1/4, ... that stay in the domain,
    // take the one with the lowest barrier objective at t' (none if staying is better); the
    // corrector then starts close to the next centre.
    const double t_next = std::min(kMu * t, t_final);
    const Vec9 jump = t * (1.0 - t / t_next) * (-ldlt.Solve(g0));
    if (jump.allFinite()) {
      double best = barrier.Value(x, t_next);
      double best_alpha = 0.0;
      for (double alpha = 1.0; alpha > 0.06; alpha *= 0.5) {
        const double f = barrier.Value(x + alpha * jump, t_next);
        if (f < best) {
          best = f;
          best_alpha = alpha;
        } else if (best_alpha > 0.0) {
          break;  // past the best along the ray
        }
      }
      x += best_alpha * jump;
      fx = best;
      fx_known = true;
    } else {
      fx_known = false;
    }
    t = t_next;
  }
  result.ellipsoid = {UnpackC(x), x.tail<3>()};
  result.newton_iterations = iterations;
  return result;
}

}  // namespace navspace
