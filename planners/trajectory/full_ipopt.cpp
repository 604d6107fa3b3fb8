// The whole corridor problem (control points and log-durations together) through Ipopt, exact
// sparse first and second derivatives: the reference the time allocation's descent is measured
// against. Every function is a sum of terms phi(x_k) exp(-e tau_k) of one piece, so the Hessian
// is block diagonal by piece (the piece's control points and its tau).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>

#include "corridor_internal.h"

namespace navspace::trajectory::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using Term = FullProblem::Term;

int Local(const FullProblem& p) { return 3 * p.block + 1; }  // a piece's variables, tau last
int TriangleSize(int n) { return n * (n + 1) / 2; }

// Global index of local variable l of piece k.
int Global(const FullProblem& p, int k, int l) {
  return l < 3 * p.block ? k * 3 * p.block + l : p.num_control() + k;
}
int HessianIndex(const FullProblem& p, int k, int r, int c) {  // r >= c, local
  return k * TriangleSize(Local(p)) + r * (r + 1) / 2 + c;
}

// sum_j coef_j x[point j, axis a] of a norm term.
double Combination(const FullProblem& p, const Term& t, int a, const double* z) {
  double s = 0.0;
  for (const auto& [i, coef] : t.terms) s += coef * z[Global(p, t.piece, a * p.block + i)];
  return s;
}

// phi of a term (without the exp factor).
double Phi(const FullProblem& p, const Term& t, const double* z) {
  double s = 0.0;
  if (!t.norm) {
    for (const auto& [l, coef] : t.terms) s += coef * z[Global(p, t.piece, l)];
    return s;
  }
  for (int a = 0; a < 3; ++a) s += std::pow(Combination(p, t, a, z), 2);
  return t.weight * s;
}

double Factor(const FullProblem& p, const Term& t, const double* z) {
  return t.exponent == 0 ? 1.0 : std::exp(-t.exponent * z[p.num_control() + t.piece]);
}

int TermEntries(const Term& t) {
  return (t.norm ? 3 : 1) * static_cast<int>(t.terms.size()) + (t.exponent != 0 ? 1 : 0);
}

int JacobianEntries(const FullProblem& p) {
  int e = 0;
  for (const auto& row : p.rows)
    for (const Term& t : row.terms) e += TermEntries(t);
  return e;
}

double Cost(const FullProblem& p, const double* z, double* grad) {
  const int B = p.block, m = p.cost_exponent;
  double f = 0.0;
  for (int k = 0; k < p.pieces; ++k) {
    const double tau = z[p.num_control() + k], E = std::exp(-m * tau), T = std::exp(tau);
    double q = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Map<const Eigen::VectorXd> P(z + (3 * k + a) * B, B);
      const Eigen::VectorXd QP = p.smoothness * P;
      q += P.dot(QP);
      if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad + (3 * k + a) * B, B) = 2.0 * E * QP;
    }
    f += E * q + p.time_weight * T;
    if (grad != nullptr) grad[p.num_control() + k] = -m * E * q + p.time_weight * T;
  }
  return f;
}

void Rows(const FullProblem& p, const double* z, double* g) {
  for (size_t r = 0; r < p.rows.size(); ++r) {
    double s = 0.0;
    for (const Term& t : p.rows[r].terms) s += Factor(p, t, z) * Phi(p, t, z);
    g[r] = s;
  }
}

// Structure (rows, cols) or values of the Jacobian, in one fixed order.
void Jacobian(const FullProblem& p, const double* z, Index* rows, Index* cols, double* values) {
  int e = 0;
  auto put = [&](int r, int col, double v) {
    if (values != nullptr) {
      values[e] = v;
    } else {
      rows[e] = r;
      cols[e] = col;
    }
    ++e;
  };
  for (int r = 0; r < static_cast<int>(p.rows.size()); ++r) {
    for (const Term& t : p.rows[r].terms) {
      const double E = values != nullptr ? Factor(p, t, z) : 0.0;
      if (!t.norm) {
        for (const auto& [l, coef] : t.terms) put(r, Global(p, t.piece, l), E * coef);
      } else {
        for (int a = 0; a < 3; ++a) {
          const double D = values != nullptr ? Combination(p, t, a, z) : 0.0;
          for (const auto& [i, coef] : t.terms) {
            put(r, Global(p, t.piece, a * p.block + i), 2.0 * t.weight * E * D * coef);
          }
        }
      }
      if (t.exponent != 0) {
        put(r, p.num_control() + t.piece, values != nullptr ? -t.exponent * E * Phi(p, t, z) : 0.0);
      }
    }
  }
}

// Lower triangle of sigma f'' + sum_r lambda_r g_r'', piece by piece.
void Hessian(const FullProblem& p, const double* z, double sigma, const double* lambda,
             double* values) {
  const int B = p.block, L = Local(p), tl = 3 * B, m = p.cost_exponent;
  std::fill(values, values + p.pieces * TriangleSize(L), 0.0);
  auto add = [&](int k, int r, int c, double v) {
    if (r < c) std::swap(r, c);
    values[HessianIndex(p, k, r, c)] += v;
  };
  for (int k = 0; k < p.pieces; ++k) {
    const double tau = z[p.num_control() + k], E = sigma * std::exp(-m * tau);
    double q = 0.0;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Map<const Eigen::VectorXd> P(z + (3 * k + a) * B, B);
      const Eigen::VectorXd QP = p.smoothness * P;
      q += P.dot(QP);
      for (int i = 0; i < B; ++i) {
        for (int j = 0; j <= i; ++j) add(k, a * B + i, a * B + j, 2.0 * E * p.smoothness(i, j));
        add(k, tl, a * B + i, -m * 2.0 * E * QP(i));
      }
    }
    add(k, tl, tl, m * m * E * q + sigma * p.time_weight * std::exp(tau));
  }
  for (size_t r = 0; r < p.rows.size(); ++r) {
    if (lambda[r] == 0.0) continue;
    for (const Term& t : p.rows[r].terms) {
      const int e = t.exponent, k = t.piece;
      const double E = lambda[r] * Factor(p, t, z);
      if (!t.norm) {
        if (e == 0) continue;
        for (const auto& [l, coef] : t.terms) add(k, tl, l, -e * E * coef);
        add(k, tl, tl, e * e * E * Phi(p, t, z));
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        const double D = Combination(p, t, a, z);
        for (const auto& [i, ci] : t.terms) {
          for (const auto& [j, cj] : t.terms) {
            if (j <= i) add(k, a * B + i, a * B + j, 2.0 * t.weight * E * ci * cj);
          }
          add(k, tl, a * B + i, -e * 2.0 * t.weight * E * D * ci);
        }
      }
      add(k, tl, tl, e * e * E * Phi(p, t, z));
    }
  }
}

class FullTnlp : public Ipopt::TNLP {
 public:
  explicit FullTnlp(const FullProblem& p) : p_(p) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = p_.num_vars();
    m = static_cast<Index>(p_.rows.size());
    nnz_jac_g = JacobianEntries(p_);
    nnz_h_lag = p_.pieces * TriangleSize(Local(p_));
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = p_.rows[r].lo;
      g_u[r] = p_.rows[r].hi;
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
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      const int L = Local(p_);
      for (int k = 0; k < p_.pieces; ++k) {
        for (int r = 0; r < L; ++r) {
          for (int c = 0; c <= r; ++c) {
            iRow[HessianIndex(p_, k, r, c)] = Global(p_, k, r);
            jCol[HessianIndex(p_, k, r, c)] = Global(p_, k, c);
          }
        }
      }
      return true;
    }
    Hessian(p_, x, sigma, lambda, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  Eigen::VectorXd x_;

 private:
  const FullProblem& p_;
};

}  // namespace

QcqpSolution SolveFull(const FullProblem& problem, double violation_tolerance, int max_iterations) {
  QcqpSolution out;
  Ipopt::SmartPtr<FullTnlp> tnlp = new FullTnlp(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-9);
  app->Options()->SetNumericValue("constr_viol_tol", violation_tolerance);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  // The cost scaled by its curvature at the start, as for the convex problems.
  double curvature = 0.0;
  for (int k = 0; k < problem.pieces; ++k) {
    curvature =
        std::max(curvature,
                 2.0 * std::exp(-problem.cost_exponent * problem.start(problem.num_control() + k)) *
                     problem.smoothness.cwiseAbs().maxCoeff());
  }
  if (curvature > 0.0 && std::isfinite(curvature)) {
    app->Options()->SetNumericValue("obj_scaling_factor", 1.0 / curvature);
  }
  app->Options()->SetIntegerValue("max_iter", max_iterations);
  // The monotone barrier ends in a failed restoration on the BAL street corridor; the adaptive
  // one solves it (and the others, to the same costs).
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("mumps_pivot_order", 0);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.message = "Ipopt did not initialise";
    return out;
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); IsValid(stats)) {
    out.iterations = stats->IterationCount();
  }
  out.converged = status == Ipopt::Solve_Succeeded;
  if (!out.converged) out.message = "Ipopt (whole problem): status " + std::to_string(status);
  if (tnlp->x_.size() == problem.num_vars()) out.x = tnlp->x_;
  return out;
}

double FullCost(const FullProblem& p, const Eigen::VectorXd& z, Eigen::VectorXd* gradient) {
  if (gradient != nullptr) gradient->resize(p.num_vars());
  return Cost(p, z.data(), gradient != nullptr ? gradient->data() : nullptr);
}

Eigen::VectorXd FullRows(const FullProblem& p, const Eigen::VectorXd& z,
                         Eigen::MatrixXd* jacobian) {
  const int m = static_cast<int>(p.rows.size());
  Eigen::VectorXd g(m);
  Rows(p, z.data(), g.data());
  if (jacobian != nullptr) {
    const int e = JacobianEntries(p);
    std::vector<Index> rows(e), cols(e);
    std::vector<double> values(e);
    Jacobian(p, z.data(), rows.data(), cols.data(), nullptr);
    Jacobian(p, z.data(), nullptr, nullptr, values.data());
    *jacobian = Eigen::MatrixXd::Zero(m, p.num_vars());
    for (int k = 0; k < e; ++k) (*jacobian)(rows[k], cols[k]) += values[k];
  }
  return g;
}

Eigen::MatrixXd FullLagrangianHessian(const FullProblem& p, const Eigen::VectorXd& z, double sigma,
                                      const Eigen::VectorXd& lambda) {
  const int L = Local(p);
  std::vector<double> values(p.pieces * TriangleSize(L));
  Hessian(p, z.data(), sigma, lambda.data(), values.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(p.num_vars(), p.num_vars());
  for (int k = 0; k < p.pieces; ++k) {
    for (int r = 0; r < L; ++r) {
      for (int c = 0; c <= r; ++c) {
        const double v = values[HessianIndex(p, k, r, c)];
        H(Global(p, k, r), Global(p, k, c)) = v;
        H(Global(p, k, c), Global(p, k, r)) = v;
      }
    }
  }
  return H;
}

}  // namespace navspace::trajectory::internal
