// The convex problem of qcqp_internal.h through Ipopt's TNLP interface, exact sparse derivatives.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "navspace/core/error.h"
#include "qcqp_internal.h"

namespace navspace::trajectory::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

int TriangleSize(int n) { return n * (n + 1) / 2; }

// Position of Hessian entry (r, c), r >= c, of block b in the lower-triangle list.
int HessianIndex(const Qcqp& p, int b, int r, int c) {
  return b * TriangleSize(p.block) + r * (r + 1) / 2 + c;
}

int Variable(const Qcqp& p, int piece, int axis, int point) {
  return (3 * piece + axis) * p.block + point;
}

// sum_j coef_j x[...] for axis a of a norm row.
double Combination(const Qcqp& p, const Qcqp::NormRow& row, int axis, const double* x) {
  double s = 0.0;
  for (const auto& [point, coef] : row.terms) s += coef * x[Variable(p, row.piece, axis, point)];
  return s;
}

int JacobianEntries(const Qcqp& p) {
  int n = 0;
  for (const auto& r : p.linear) n += static_cast<int>(r.terms.size());
  for (const auto& r : p.norms) n += 3 * static_cast<int>(r.terms.size());
  return n;
}

double Cost(const Qcqp& p, const double* x, double* grad) {
  double f = 0.0;
  for (int b = 0; b < static_cast<int>(p.hessian.size()); ++b) {
    const Eigen::Map<const Eigen::VectorXd> xb(x + b * p.block, p.block);
    const Eigen::VectorXd hx = p.hessian[b] * xb;
    f += 0.5 * xb.dot(hx);
    if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad + b * p.block, p.block) = hx;
  }
  return f;
}

void Rows(const Qcqp& p, const double* x, double* g) {
  int r = 0;
  for (const auto& row : p.linear) {
    double s = 0.0;
    for (const auto& [j, c] : row.terms) s += c * x[j];
    g[r++] = s;
  }
  for (const auto& row : p.norms) {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) s += std::pow(Combination(p, row, a, x), 2);
    g[r++] = row.weight * s;
  }
}

// Jacobian: structure (rows, cols) or values, in one fixed order.
void Jacobian(const Qcqp& p, const double* x, Index* rows, Index* cols, double* values) {
  int e = 0, r = 0;
  for (const auto& row : p.linear) {
    for (const auto& [j, c] : row.terms) {
      if (values != nullptr) {
        values[e] = c;
      } else {
        rows[e] = r;
        cols[e] = j;
      }
      ++e;
    }
    ++r;
  }
  for (const auto& row : p.norms) {
    for (int a = 0; a < 3; ++a) {
      const double s = values != nullptr ? Combination(p, row, a, x) : 0.0;
      for (const auto& [point, c] : row.terms) {
        if (values != nullptr) {
          values[e] = 2.0 * row.weight * c * s;
        } else {
          rows[e] = r;
          cols[e] = Variable(p, row.piece, a, point);
        }
        ++e;
      }
    }
    ++r;
  }
}

// Lower triangle of sigma * H + sum_r lambda_r * Hessian(g_r), block by block.
void Hessian(const Qcqp& p, double sigma, const double* lambda, double* values) {
  const int blocks = static_cast<int>(p.hessian.size());
  for (int b = 0; b < blocks; ++b) {
    for (int r = 0; r < p.block; ++r) {
      for (int c = 0; c <= r; ++c) values[HessianIndex(p, b, r, c)] = sigma * p.hessian[b](r, c);
    }
  }
  const int linear = static_cast<int>(p.linear.size());
  for (size_t k = 0; k < p.norms.size(); ++k) {
    const Qcqp::NormRow& row = p.norms[k];
    const double scale = 2.0 * row.weight * lambda[linear + static_cast<int>(k)];
    if (scale == 0.0) continue;
    for (int a = 0; a < 3; ++a) {
      const int b = 3 * row.piece + a;
      for (const auto& [pi, ci] : row.terms) {
        for (const auto& [pj, cj] : row.terms) {
          if (pj > pi) continue;  // the lower triangle: each pair once, as (max, min)
          values[HessianIndex(p, b, pi, pj)] += scale * ci * cj;
        }
      }
    }
  }
}

class QcqpTnlp : public Ipopt::TNLP {
 public:
  explicit QcqpTnlp(const Qcqp& p) : p_(p) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.num_vars;
    m = static_cast<Index>(p_.linear.size() + p_.norms.size());
    nnz_jac_g = JacobianEntries(p_);
    nnz_h_lag = static_cast<Index>(p_.hessian.size()) * TriangleSize(p_.block);
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    Index r = 0;
    for (const auto& row : p_.linear) {
      g_l[r] = row.lo;
      g_u[r] = row.hi;
      ++r;
    }
    for (; r < m; ++r) {
      g_l[r] = -2e19;
      g_u[r] = 1.0;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = p_.start(i);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = Cost(p_, x, nullptr);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    Cost(p_, x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    Rows(p_, x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    Jacobian(p_, x, iRow, jCol, values);
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (int b = 0; b < static_cast<int>(p_.hessian.size()); ++b) {
        for (int r = 0; r < p_.block; ++r) {
          for (int c = 0; c <= r; ++c) {
            iRow[HessianIndex(p_, b, r, c)] = b * p_.block + r;
            jCol[HessianIndex(p_, b, r, c)] = b * p_.block + c;
          }
        }
      }
      return true;
    }
    Hessian(p_, sigma, lambda, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*,
                         const Number*, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    lambda_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  Eigen::VectorXd x_, lambda_;

 private:
  const Qcqp& p_;
};

}  // namespace

QcqpSolution SolveQcqp(const Qcqp& problem, double violation_tolerance, int max_iterations) {
  QcqpSolution out;
  Ipopt::SmartPtr<QcqpTnlp> tnlp = new QcqpTnlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetNumericValue("constr_viol_tol", violation_tolerance);
  // No relaxed bounds: what Ipopt calls feasible is feasible up to constr_viol_tol.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("jac_c_constant", "yes");  // every equality row is linear
  app->Options()->SetStringValue("mu_strategy", "monotone");
  // The cost's size follows T^(1 - 2 r): durations of tens of seconds make it 1e-6 and less,
  // below Ipopt's absolute tolerances. Scaled by its Hessian, its curvature is about 1.
  const double curvature = QcqpCurvature(problem);
  if (curvature > 0.0 && std::isfinite(curvature)) {
    app->Options()->SetNumericValue("obj_scaling_factor", 1.0 / curvature);
  }
  app->Options()->SetIntegerValue("max_iter", max_iterations);
  // MUMPS on small banded systems: AMD ordering, no scaling, no forced refinement (the issue's
  // calibration: about half the time of the defaults).
  app->Options()->SetIntegerValue("mumps_pivot_order", 0);
  app->Options()->SetIntegerValue("mumps_scaling", 0);
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.message = "Ipopt did not initialise";
    return out;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); IsValid(stats)) {
    out.iterations = stats->IterationCount();
  }
  out.converged = status == Ipopt::Solve_Succeeded;
  switch (status) {
    case Ipopt::Solve_Succeeded:
      break;
    case Ipopt::Infeasible_Problem_Detected:
      out.message = "Ipopt: infeasible";
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      out.message = "Ipopt: solved only to an acceptable level";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      out.message = "Ipopt: iteration limit";
      break;
    default:
      out.message = "Ipopt: status " + std::to_string(static_cast<int>(status));
      break;
  }
  if (tnlp->x_.size() == problem.num_vars) {
    out.x = tnlp->x_;
    const Eigen::Index linear = static_cast<Eigen::Index>(problem.linear.size());
    out.lambda_linear = tnlp->lambda_.head(linear);
    out.lambda_norm = tnlp->lambda_.tail(tnlp->lambda_.size() - linear);
  }
  return out;
}

double QcqpCost(const Qcqp& p, const Eigen::VectorXd& x, Eigen::VectorXd* gradient) {
  if (gradient != nullptr) gradient->resize(p.num_vars);
  return Cost(p, x.data(), gradient != nullptr ? gradient->data() : nullptr);
}

Eigen::VectorXd QcqpRows(const Qcqp& p, const Eigen::VectorXd& x, Eigen::MatrixXd* jacobian) {
  const int m = static_cast<int>(p.linear.size() + p.norms.size());
  Eigen::VectorXd g(m);
  Rows(p, x.data(), g.data());
  if (jacobian != nullptr) {
    const int e = JacobianEntries(p);
    std::vector<Index> rows(e), cols(e);
    std::vector<double> values(e);
    Jacobian(p, x.data(), rows.data(), cols.data(), nullptr);
    Jacobian(p, x.data(), nullptr, nullptr, values.data());
    *jacobian = Eigen::MatrixXd::Zero(m, p.num_vars);
    for (int k = 0; k < e; ++k) (*jacobian)(rows[k], cols[k]) += values[k];
  }
  return g;
}

Eigen::MatrixXd QcqpLagrangianHessian(const Qcqp& p, const Eigen::VectorXd&, double sigma,
                                      const Eigen::VectorXd& lambda) {
  const int blocks = static_cast<int>(p.hessian.size());
  std::vector<double> values(blocks * TriangleSize(p.block));
  Hessian(p, sigma, lambda.data(), values.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(p.num_vars, p.num_vars);
  for (int b = 0; b < blocks; ++b) {
    for (int r = 0; r < p.block; ++r) {
      for (int c = 0; c <= r; ++c) {
        const double v = values[HessianIndex(p, b, r, c)];
        H(b * p.block + r, b * p.block + c) = v;
        H(b * p.block + c, b * p.block + r) = v;
      }
    }
  }
  return H;
}

}  // namespace navspace::trajectory::internal
