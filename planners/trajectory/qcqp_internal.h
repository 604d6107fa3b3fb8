#pragma once
// The convex problem of one set of durations, in a form Ipopt takes: a block-diagonal quadratic
// cost, linear rows, and rows that bound a weighted squared norm of a combination of control
// points. Not installed; exposed for the derivative tests.

#include <Eigen/Core>

#include <algorithm>

#include <string>
#include <utility>
#include <vector>

namespace navspace::trajectory::internal {

struct Qcqp {
  /// Variables in blocks of `block` (one block per piece and axis: x[(3 k + a) * block + i] is
  /// coordinate a of control point i of piece k).
  int num_vars = 0;
  int block = 0;
  /// Cost 0.5 x^T H x with H block diagonal: hessian[b] is block b (symmetric, block x block).
  std::vector<Eigen::MatrixXd> hessian;

  /// lo <= sum_j coef_j x[index_j] <= hi.
  struct LinearRow {
    std::vector<std::pair<int, double>> terms;
    double lo = 0.0, hi = 0.0;
  };
  std::vector<LinearRow> linear;

  /// weight * sum_{a=0..2} (sum_j coef_j x[(3 piece + a) * block + point_j])^2 <= 1.
  struct NormRow {
    int piece = 0;
    std::vector<std::pair<int, double>> terms;  // (point within the piece, coefficient)
    double weight = 1.0;
  };
  std::vector<NormRow> norms;

  Eigen::VectorXd start;  // the starting point
};

struct QcqpSolution {
  bool converged = false;
  std::string message;  // Ipopt's status where not converged
  int iterations = 0;
  Eigen::VectorXd x;
  /// Multipliers (Ipopt's sign: >= 0 for an active upper bound), linear rows then norm rows.
  Eigen::VectorXd lambda_linear, lambda_norm;
  /// The banded solver's own equality and inequality multipliers, for a warm start of a
  /// problem with the same rows.
  Eigen::VectorXd banded_y, banded_lambda;
};

/// How the banded solver runs beyond its tolerances.
struct BandedOptions {
  int max_iterations = 500;
  /// Relative dual residual and complementarity at which it stops (1e-9: as Ipopt's tol 1e-10).
  double optimality_tolerance = 1e-9;
  /// Multipliers of a solved problem with the same rows (banded_y, banded_lambda): the start's
  /// duals, lifted to a complementarity of `warm_gap` (relative to a cold start's).
  const QcqpSolution* warm = nullptr;
  double warm_gap = 1e-3;
  /// A trial that may fail: stop as infeasible when six iterations have not halved the
  /// violation of the rows, or twelve have not cut it a hundredfold (a feasible neighbour of a
  /// warm start is reached in a few).
  bool give_up_early = false;
};

/// Ipopt, exact derivatives, MUMPS. `violation_tolerance` is Ipopt's constr_viol_tol.
QcqpSolution SolveQcqp(const Qcqp& problem, double violation_tolerance, int max_iterations = 500);

/// The same problem by our own interior point method on the KKT system's band (qcqp_banded.cpp):
/// same stopping rules in effect (constraint violation below `violation_tolerance`, relative
/// dual residual and complementarity below BandedOptions::optimality_tolerance) and multipliers
/// in Ipopt's sign.
/// Needs the corridor's structure (inequalities within one piece, equalities within two
/// consecutive ones); says so in `message` otherwise. For tuning, NAVSPACE_IPM_TRACE set in the
/// environment prints a line per iteration on stderr (NAVSPACE_CORRIDOR_TRACE: one per solve).
QcqpSolution SolveQcqpBanded(const Qcqp& problem, double violation_tolerance,
                             const BandedOptions& options = {});

/// The largest entry of the cost's Hessian: both solvers' sense of the cost's scale.
inline double QcqpCurvature(const Qcqp& p) {
  double curvature = 0.0;
  for (const Eigen::MatrixXd& h : p.hessian)
    curvature = std::max(curvature, h.cwiseAbs().maxCoeff());
  return curvature;
}

/// For the derivative tests: the cost, its gradient, the rows and their Jacobian (dense), and the
/// Hessian of sum_r lambda_r g_r + sigma f (dense), as Ipopt sees them.
double QcqpCost(const Qcqp& p, const Eigen::VectorXd& x, Eigen::VectorXd* gradient);
Eigen::VectorXd QcqpRows(const Qcqp& p, const Eigen::VectorXd& x, Eigen::MatrixXd* jacobian);
Eigen::MatrixXd QcqpLagrangianHessian(const Qcqp& p, const Eigen::VectorXd& x, double sigma,
                                      const Eigen::VectorXd& lambda);

}  // namespace navspace::trajectory::internal
