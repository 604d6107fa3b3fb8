#include "navspace/reference/mvie_ipopt.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "mvie_ipopt_internal.h"
#include "navspace/core/error.h"

namespace navspace::reference {
namespace internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// C = sum_k x_k E_k. E_k is a sum of unit matrices e_i e_j^T over the ordered pairs listed here:
// one pair for a diagonal entry, both (i, j) and (j, i) for an off-diagonal one.
struct Basis {
  int num_pairs;
  int i[2];
  int j[2];
};
constexpr Basis kBasis[6] = {
    {1, {0, 0}, {0, 0}}, {1, {1, 1}, {1, 1}}, {1, {2, 2}, {2, 2}},
    {2, {0, 1}, {1, 0}}, {2, {0, 2}, {2, 0}}, {2, {1, 2}, {2, 1}},
};

// dv/dx_C for v = C a: column k is E_k a, e.g. E_4 a = (e0 e2^T + e2 e0^T) a = (a2, 0, a0).
Eigen::Matrix<double, 3, 6> CaJacobian(const Vec3& a) {
  Eigen::Matrix<double, 3, 6> J;
  //   C00   C11   C22   C01   C02   C12
  J << a(0), 0, 0, a(1), a(2), 0, 0, a(1), 0, a(0), 0, a(2), 0, 0, a(2), 0, a(0), a(1);
  return J;
}

// C^{-1} and log det C, or false where C is not positive definite.
bool InverseAndLogDet(const Mat3& C, Mat3* W, double* log_det) {
  const Eigen::LLT<Mat3> llt(C);
  if (llt.info() != Eigen::Success) return false;
  const Mat3 L = llt.matrixL();
  if (!(L.diagonal().minCoeff() > 0.0)) return false;
  if (log_det != nullptr) *log_det = 2.0 * L.diagonal().array().log().sum();
  if (W != nullptr) *W = llt.solve(Mat3::Identity());
  return W == nullptr || W->allFinite();
}

}  // namespace

Mat3 UnpackC(const double* x) {
  Mat3 C;
  C << x[0], x[3], x[4], x[3], x[1], x[5], x[4], x[5], x[2];
  return C;
}

Vec3 UnpackD(const double* x) { return Vec3(x[6], x[7], x[8]); }

MvieTnlp::MvieTnlp(const Polytope& P, const Mat3& start_C, const Vec3& start_d)
    : P_(P), start_C_(start_C), start_d_(start_d) {}

bool MvieTnlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                            IndexStyleEnum& index_style) {
  n = kNumVars;
  m = P_.num_faces();
  nnz_jac_g = m * kNumVars;  // dense: every g_i depends on all of C and d
  nnz_h_lag = kNumHessianEntries;
  index_style = C_STYLE;
  return true;
}

bool MvieTnlp::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                               Number* g_u) {
  NAVSPACE_DEMAND(n == kNumVars && m == P_.num_faces(), "Ipopt asked for other dimensions");
  // No variable bounds: positive definiteness is kept by the log det domain (eval_f).
  for (Index k = 0; k < n; ++k) {
    x_l[k] = -2e19;
    x_u[k] = 2e19;
  }
  for (Index i = 0; i < m; ++i) {
    g_l[i] = -2e19;
    g_u[i] = P_.b()(i);
  }
  return true;
}

bool MvieTnlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*,
                                  Index, bool init_lambda, Number*) {
  NAVSPACE_DEMAND(n == kNumVars && init_x && !init_z && !init_lambda,
                  "only a primal start is provided");
  x[0] = start_C_(0, 0);
  x[1] = start_C_(1, 1);
  x[2] = start_C_(2, 2);
  x[3] = start_C_(0, 1);
  x[4] = start_C_(0, 2);
  x[5] = start_C_(1, 2);
  x[6] = start_d_(0);
  x[7] = start_d_(1);
  x[8] = start_d_(2);
  return true;
}

bool MvieTnlp::eval_f(Index, const Number* x, bool, Number& obj_value) {
  double log_det = 0.0;
  if (!InverseAndLogDet(UnpackC(x), nullptr, &log_det)) return false;
  obj_value = -log_det;
  return true;
}

// d(-log det C)/dx_k = -tr(W E_k), W = C^{-1}: -W_ii on the diagonal, -2 W_ij off it.
bool MvieTnlp::eval_grad_f(Index, const Number* x, bool, Number* grad_f) {
  Mat3 W;
  if (!InverseAndLogDet(UnpackC(x), &W, nullptr)) return false;
  grad_f[0] = -W(0, 0);
  grad_f[1] = -W(1, 1);
  grad_f[2] = -W(2, 2);
  grad_f[3] = -2.0 * W(0, 1);
  grad_f[4] = -2.0 * W(0, 2);
  grad_f[5] = -2.0 * W(1, 2);
  grad_f[6] = grad_f[7] = grad_f[8] = 0.0;
  return true;
}

bool MvieTnlp::eval_g(Index, const Number* x, bool, Index m, Number* g) {
  const Mat3 C = UnpackC(x);
  const Vec3 d = UnpackD(x);
  for (Index i = 0; i < m; ++i) {
    const Vec3 a = P_.A().row(i).transpose();
    g[i] = (C * a).norm() + a.dot(d);
  }
  return true;
}

// dg_i/dx_C = (E_k a)^T v / |v| with v = C a; dg_i/dd = a.
bool MvieTnlp::eval_jac_g(Index, const Number* x, bool, Index m, Index nele_jac, Index* iRow,
                          Index* jCol, Number* values) {
  NAVSPACE_DEMAND(nele_jac == m * kNumVars, "dense Jacobian expected");
  if (values == nullptr) {
    for (Index i = 0; i < m; ++i) {
      for (Index k = 0; k < kNumVars; ++k) {
        iRow[i * kNumVars + k] = i;
        jCol[i * kNumVars + k] = k;
      }
    }
    return true;
  }
  const Mat3 C = UnpackC(x);
  for (Index i = 0; i < m; ++i) {
    const Vec3 a = P_.A().row(i).transpose();
    const Vec3 v = C * a;
    const double r = v.norm();
    if (!(r > 0.0)) return false;  // |C a| is not differentiable at C a = 0
    const Eigen::Matrix<double, 6, 1> dC = CaJacobian(a).transpose() * (v / r);
    for (int k = 0; k < 6; ++k) values[i * kNumVars + k] = dC(k);
    for (int k = 0; k < 3; ++k) values[i * kNumVars + 6 + k] = a(k);
  }
  return true;
}

// Hessian of sigma f + sum_i lambda_i g_i; only the C block is nonzero.
//   f:   d2/dx_k dx_l (-log det C) = tr(W E_k W E_l)
//                                  = sum over pairs (i,j) of E_k, (p,q) of E_l of W_jp W_qi.
//   g_i: |v| with v = J x_C linear (J = CaJacobian(a)) has Hessian J^T (I - u u^T) J / |v|,
//        u = v / |v|; a . d is linear.
bool MvieTnlp::eval_h(Index, const Number* x, bool, Number obj_factor, Index m,
                      const Number* lambda, bool, Index nele_hess, Index* iRow, Index* jCol,
                      Number* values) {
  NAVSPACE_DEMAND(nele_hess == kNumHessianEntries, "Hessian structure mismatch");
  if (values == nullptr) {
    int e = 0;
    for (int k = 0; k < 6; ++k) {
      for (int l = 0; l <= k; ++l, ++e) {
        iRow[e] = k;
        jCol[e] = l;
      }
    }
    return true;
  }
  const Mat3 C = UnpackC(x);
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  if (obj_factor != 0.0) {
    Mat3 W;
    if (!InverseAndLogDet(C, &W, nullptr)) return false;
    for (int k = 0; k < 6; ++k) {
      for (int l = 0; l <= k; ++l) {
        double h = 0.0;
        for (int s = 0; s < kBasis[k].num_pairs; ++s) {
          for (int t = 0; t < kBasis[l].num_pairs; ++t) {
            h += W(kBasis[k].j[s], kBasis[l].i[t]) * W(kBasis[l].j[t], kBasis[k].i[s]);
          }
        }
        H(k, l) = obj_factor * h;
      }
    }
  }
  for (Index i = 0; i < m; ++i) {
    if (lambda[i] == 0.0) continue;
    const Vec3 a = P_.A().row(i).transpose();
    const Vec3 v = C * a;
    const double r = v.norm();
    if (!(r > 0.0)) return false;
    const Vec3 u = v / r;
    const Eigen::Matrix<double, 3, 6> J = CaJacobian(a);
    const Mat3 proj = (Mat3::Identity() - u * u.transpose()) * (lambda[i] / r);
    H.triangularView<Eigen::Lower>() += J.transpose() * proj * J;
  }
  int e = 0;
  for (int k = 0; k < 6; ++k) {
    for (int l = 0; l <= k; ++l) values[e++] = H(k, l);
  }
  return true;
}

void MvieTnlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                                 const Number*, Index m, const Number* g, const Number* lambda,
                                 Number, const Ipopt::IpoptData*,
                                 Ipopt::IpoptCalculatedQuantities*) {
  NAVSPACE_DEMAND(n == kNumVars, "Ipopt returned another dimension");
  std::copy(x, x + kNumVars, x_final_.begin());
  gap_ = 0.0;
  for (Index i = 0; i < m; ++i) gap_ += lambda[i] * (P_.b()(i) - g[i]);
  finalized_ = true;
}

}  // namespace internal

namespace {

std::string Format(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const char* StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown Ipopt status";
}

// A recession direction y != 0 of P (A y <= 0), or false if P is bounded. The cone
// {y | A y <= 0} is {0} iff A has rank 3 and no extreme ray; an extreme ray of a pointed cone in
// 3-D lies on two independent face planes through 0, so it is +-(a_i x a_j). O(m^3), fine for
// the tens of faces here.
bool FindRecessionDirection(const Polytope& P, Vec3* y) {
  constexpr double kParallel = 1e-12;  // |a_i x a_j| below this: the planes are parallel
  constexpr double kCone = 1e-12;      // max_k a_k . y at most this: y recedes
  const Polytope::MatrixX3& A = P.A();
  Eigen::JacobiSVD<Polytope::MatrixX3> svd(A);
  if (svd.singularValues()(2) <= kParallel * svd.singularValues()(0)) {
    *y = svd.matrixV().col(2);  // A y = 0 up to rounding: both +-y recede
    return true;
  }
  for (int i = 0; i < A.rows(); ++i) {
    for (int j = i + 1; j < A.rows(); ++j) {
      const Vec3 n = A.row(i).transpose().cross(A.row(j).transpose());
      if (n.norm() < kParallel) continue;
      for (const Vec3& c : {Vec3(n.normalized()), Vec3(-n.normalized())}) {
        if ((A * c).maxCoeff() <= kCone) {
          *y = c;
          return true;
        }
      }
    }
  }
  return false;
}

// Ipopt 3.11 with MUMPS (libmumps_seq) keeps global solver state: one solve at a time.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

void MvieIpoptOptions::Validate() const {
  if (!(tolerance > 0.0 && tolerance <= 1e-2)) {
    throw OptionError("mvie_ipopt.tolerance", Format(tolerance), "0 < tolerance <= 1e-2");
  }
  if (max_iterations < 1) {
    throw OptionError("mvie_ipopt.max_iterations", std::to_string(max_iterations),
                      "max_iterations >= 1");
  }
  if (print_level < 0 || print_level > 12) {
    throw OptionError("mvie_ipopt.print_level", std::to_string(print_level),
                      "0 <= print_level <= 12");
  }
}

MvieResult SolveMvieIpopt(const Polytope& P, const Vec3& interior,
                          const MvieIpoptOptions& options) {
  options.Validate();
  MvieResult result;
  const int m = P.num_faces();
  if (m < 4) {
    result.message = "polytope has " + std::to_string(m) + " faces; a bounded one needs at least 4";
    return result;
  }
  if (!P.b().allFinite()) {
    result.message = "polytope has a non-finite offset b_i";
    return result;
  }
  // Unbounded P has no MVIE; Ipopt would stretch C until the gradient of log det falls below
  // tol and report success.
  if (Vec3 y; FindRecessionDirection(P, &y)) {
    std::ostringstream s;
    s << "polytope is unbounded along (" << y.transpose() << ")";
    result.message = s.str();
    return result;
  }
  const double slack = -P.SignedViolation(interior);
  if (!interior.allFinite() || !(slack > 0.0)) {
    result.message =
        "start point is not strictly inside the polytope (slack " + Format(slack) + ")";
    return result;
  }

  // C = eps I with eps = slack / 2 satisfies every face with margin slack / 2 (|a_i| = 1).
  const Ipopt::SmartPtr<internal::MvieTnlp> tnlp =
      new internal::MvieTnlp(P, 0.5 * slack * Mat3::Identity(), interior);

  Ipopt::ApplicationReturnStatus status;
  int iterations = 0;
  {
    const std::lock_guard<std::mutex> lock(IpoptMutex());
    const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    Ipopt::OptionsList& o = *app->Options();
    o.SetNumericValue("tol", options.tolerance);
    // Map units: a face may be overshot by at most this before the clean-up below.
    o.SetNumericValue("constr_viol_tol", options.tolerance);
    // Ipopt relaxes b_i by 1e-8 max(1, |b_i|) by default; the reference wants the exact faces.
    o.SetNumericValue("bound_relax_factor", 0.0);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetIntegerValue("print_level", options.print_level);
    o.SetStringValue("sb", "yes");
    o.SetStringValue("mu_strategy", "adaptive");
    o.SetStringValue("hessian_approximation", "exact");
    // "" skips reading ./ipopt.opt, so a stray file cannot change the reference.
    status = app->Initialize("");
    if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(tnlp);
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    if (Ipopt::IsValid(stats)) iterations = stats->IterationCount();
  }

  result.newton_iterations = iterations;
  result.converged = status == Ipopt::Solve_Succeeded;
  result.message = std::string("Ipopt: ") + StatusName(status) + " after " +
                   std::to_string(iterations) + " iterations";
  if (!tnlp->finalized()) {
    result.converged = false;
    result.ellipsoid.C = 0.5 * slack * Mat3::Identity();
    result.ellipsoid.d = interior;
    result.message += "; no iterate returned, the start ball is given";
    return result;
  }

  Mat3 C = internal::UnpackC(tnlp->solution().data());
  const Vec3 d = internal::UnpackD(tnlp->solution().data());
  double gap = std::max(0.0, tnlp->complementarity_gap());
  // Ipopt stops with faces satisfied to constr_viol_tol; shrink C about d so that the returned
  // ellipsoid is inside P (the factor is 1 - O(tolerance) after a successful solve).
  const double centre_slack = -P.SignedViolation(d);
  if (C.allFinite() && d.allFinite() && centre_slack > 0.0 &&
      Eigen::LLT<Mat3>(C).info() == Eigen::Success) {
    double reach = 0.0;
    for (int i = 0; i < m; ++i) {
      const Vec3 a = P.A().row(i).transpose();
      reach = std::max(reach, (C * a).norm() / (P.b()(i) - a.dot(d)));
    }
    if (reach > 1.0) {
      C /= reach;
      gap += 3.0 * std::log(reach);
    }
  } else {
    result.converged = false;
    result.message += "; final iterate is not an ellipsoid centred inside P";
  }
  result.ellipsoid.C = C;
  result.ellipsoid.d = d;
  result.gap_bound = gap;
  return result;
}

}  // namespace navspace::reference
