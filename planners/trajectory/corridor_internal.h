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
