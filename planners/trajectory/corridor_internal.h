#pragma once
// The convex problem of one set of durations and its cost's gradient in the durations. Not
// installed; exposed for the tests.

#include <string>
#include <vector>

#include "navspace/trajectory/corridor.h"
#include "qcqp_internal.h"

namespace navspace::trajectory::internal {

double Binomial(int n, int k);
/// n! / (n - r)!
double Falling(int n, int r);
/// Q with integral_0^1 |d^r p / du^r|^2 du = P^T Q P for one axis of a degree-n Bezier curve.
Eigen::MatrixXd SmoothnessForm(int n, int r);

/// The whole problem with the durations as variables too: control points x as in Qcqp, then
/// tau_k = log T_k, one per piece. Every row and the cost are sums of terms
/// phi(piece k's control points) * exp(-e tau_k), phi linear or a weighted squared norm, so the
/// problem is smooth but not convex (the T^-e factors). Ipopt solves it directly
/// (CorridorSolver::kIpoptFull), the reference for the time allocation's descent.
struct FullProblem {
  struct Term {
    int piece = 0;
    int exponent = 0;  // e of exp(-e tau_piece)
    bool norm = false;
    double weight = 1.0;  // norm terms: weight * sum_a (sum_j coef_j x[point j, axis a])^2
    /// Linear terms: (a * block + i, coef) over the piece's variables; norm terms: (point, coef).
    std::vector<std::pair<int, double>> terms;
  };
  struct Row {
    std::vector<Term> terms;  // one, or two of consecutive pieces
    double lo = 0.0, hi = 0.0;
  };
  int pieces = 0, block = 0;
  std::vector<Row> rows;
  /// Cost: sum_k exp(-cost_exponent tau_k) sum_a P_ka^T smoothness P_ka + time_weight sum_k T_k.
  Eigen::MatrixXd smoothness;
  int cost_exponent = 0;
  double time_weight = 0.0;
  Eigen::VectorXd start;  // x then tau

  int num_control() const { return pieces * 3 * block; }
  int num_vars() const { return num_control() + pieces; }
};

/// Ipopt on FullProblem (exact Hessian, MUMPS). x and tau in QcqpSolution::x (multipliers not
/// filled).
QcqpSolution SolveFull(const FullProblem& problem, double violation_tolerance,
                       int max_iterations = 3000);

/// For the derivative tests, dense: the cost and its gradient, the rows and their Jacobian, the
/// Hessian of sigma f + sum_r lambda_r g_r.
double FullCost(const FullProblem& p, const Eigen::VectorXd& z, Eigen::VectorXd* gradient);
Eigen::VectorXd FullRows(const FullProblem& p, const Eigen::VectorXd& z, Eigen::MatrixXd* jacobian);
Eigen::MatrixXd FullLagrangianHessian(const FullProblem& p, const Eigen::VectorXd& z, double sigma,
                                      const Eigen::VectorXd& lambda);

class CorridorProblem {
 public:
  /// `regions` eroded by the safety (Build erodes by the robot radius and the safety again; pass
  /// them uneroded to get exactly radius + safety). Holds `regions` by reference.
  CorridorProblem(const std::vector<Polytope>& regions, const State& start, const State& goal,
                  const CorridorOptions& options, double safety);

  /// The convex problem for durations T. *linear_exponents (*norm_exponents): per row, the power
  /// e with which its coefficients (weight) scale as T^-e.
  Qcqp Build(const Eigen::VectorXd& T, std::vector<int>* linear_exponents,
             std::vector<int>* norm_exponents) const;

  /// At the solution `s` of Build(T): the smoothness part of the cost, and in *grad
  /// dJ/dT_k (J = smoothness + time_weight sum T) by the envelope theorem.
  double CostGradient(const Qcqp& p, const QcqpSolution& s, const Eigen::VectorXd& T,
                      const std::vector<int>& linear_exponents,
                      const std::vector<int>& norm_exponents, Eigen::VectorXd* grad) const;

  /// The whole problem (durations free) with the faces of SetFaces, starting at control points
  /// x0 and durations T0 (which also scale its rows, as Build's).
  FullProblem BuildFull(const Eigen::VectorXd& T0, const Eigen::VectorXd& x0) const;

  int degree() const { return degree_; }
  /// Faces of region k that Build writes (all of them unless set): faces far from a piece cannot
  /// bind, and a solution that crosses one left out is solved again with it (OptimizeCorridor).
  void SetFaces(int k, std::vector<int> faces) { faces_[k] = std::move(faces); }
  const std::vector<int>& faces(int k) const { return faces_[k]; }

 private:
  const std::vector<Polytope>& regions_;
  State start_, goal_;
  CorridorOptions o_;
  double safety_;
  int degree_;
  Eigen::MatrixXd smoothness_;
  std::vector<std::vector<int>> faces_;
};

/// "" where the curve keeps every promise (control points in the regions eroded by the robot
/// radius, limits on the derivative control points, start and goal, continuity), else what
/// fails.
std::string CheckCorridorTrajectory(const PiecewiseBezier& curve, const FreeSpaceMap& map,
                                    const State& start, const State& goal,
                                    const CorridorOptions& options, double size);

}  // namespace navspace::trajectory::internal
