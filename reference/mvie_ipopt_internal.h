#pragma once
// The Ipopt TNLP behind SolveMvieIpopt, exposed for the derivative tests only. Not installed.

#include <IpTNLP.hpp>

#include <array>

#include "navspace/geometry/ellipsoid.h"
#include "navspace/geometry/polytope.h"

namespace navspace::reference::internal {

/// Number of unknowns: 6 for the symmetric C, 3 for d.
constexpr int kNumVars = 9;
/// Lower triangle of the 6x6 C block of the Lagrangian's Hessian; the d block is zero because
/// d enters linearly.
constexpr int kNumHessianEntries = 21;

/// x = (C00, C11, C22, C01, C02, C12, d0, d1, d2) -> (C, d).
Mat3 UnpackC(const double* x);
Vec3 UnpackD(const double* x);

/// The MVIE problem of mvie_ipopt.h. Holds P by reference: P must outlive the object.
class MvieTnlp : public Ipopt::TNLP {
 public:
  /// @pre start_C positive definite (SolveMvieIpopt also makes the start feasible).
  MvieTnlp(const Polytope& P, const Mat3& start_C, const Vec3& start_d);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda) override;
  /// Returns false where C is not positive definite (outside the domain of log det), which makes
  /// Ipopt shorten the step.
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess,
              Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  /// Set by finalize_solution.
  bool finalized() const { return finalized_; }
  const std::array<double, kNumVars>& solution() const { return x_final_; }
  /// sum_i lambda_i (b_i - g_i(x)) at the final iterate: the duality gap where x is stationary.
  double complementarity_gap() const { return gap_; }

 private:
  const Polytope& P_;
  Mat3 start_C_;
  Vec3 start_d_;
  bool finalized_ = false;
  std::array<double, kNumVars> x_final_{};
  double gap_ = 0.0;
};

}  // namespace navspace::reference::internal
