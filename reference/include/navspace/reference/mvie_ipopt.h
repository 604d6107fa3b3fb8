#pragma once
/// @file
/// The maximum-volume inscribed ellipsoid of navspace/geometry/mvie.h, posed for Ipopt: the
/// reference the fast solver (navspace::SolveMvie) is tested and benchmarked against.
///
///   minimize    -log det C
///   over        x = (C00, C11, C22, C01, C02, C12, d0, d1, d2)      (C symmetric)
///   subject to  g_i(x) = |C a_i| + a_i . d <= b_i,   i = 1..m        (rows of A unit length)
///
/// The feasible set is convex and -log det is strictly convex in C, so the optimum is unique and
/// Ipopt's local solution is global. g_i is smooth wherever C a_i != 0, which holds on the domain
/// C positive definite. Exact first and second derivatives are supplied (Hessian of the
/// Lagrangian, no quasi-Newton).

#include <string>

#include "navspace/geometry/mvie.h"
#include "navspace/geometry/polytope.h"

namespace navspace::reference {

struct MvieIpoptOptions {
  /// Ipopt's `tol` (scaled NLP error at which it stops); also used as `constr_viol_tol`, so
  /// faces are violated by at most this much in map units before the final clean-up below.
  /// (0, 1e-2].
  double tolerance = 1e-10;
  /// Ipopt's `max_iter`. >= 1.
  int max_iterations = 500;
  /// Ipopt's `print_level`, to stdout. 0 (silent) to 12.
  int print_level = 0;
  /// Throws OptionError naming field, value and rule, e.g.
  /// "mvie_ipopt.tolerance = 0. Violated constraint: 0 < tolerance <= 1e-2".
  void Validate() const;
};

/// Solves the problem above with Ipopt from the feasible start C = eps I, d = interior, where
/// eps is half the smallest slack b_i - a_i . interior.
///
/// @param P bounded with non-empty interior. Fewer than 4 faces, or an unbounded P (checked
///        before Ipopt runs, by testing the O(m^2) candidate recession rays +-(a_i x a_j)
///        against all faces), gives converged = false and a message; no exception.
/// @param interior a point strictly inside P (else converged = false, message says so).
/// @return `ellipsoid` from Ipopt's final iterate; if that iterate overshoots a face (by at most
///         about `tolerance`), C is scaled down so the ellipsoid lies in P.
///         `converged` is true iff Ipopt returned Solve_Succeeded; `newton_iterations` is
///         Ipopt's iteration count; `gap_bound` is the duality-gap estimate sum_i lambda_i
///         (b_i - g_i(x)) from Ipopt's multipliers plus what the clean-up scaling cost (exact for
///         a stationary point, so an estimate to Ipopt's dual tolerance, not a certificate);
///         `message` names Ipopt's status.
/// @throws OptionError if `options` is out of range.
///
/// Thread safety: safe to call from several threads; the calls are serialized internally
/// because the MUMPS build Debian's Ipopt uses keeps global state.
MvieResult SolveMvieIpopt(const Polytope& P, const Vec3& interior,
                          const MvieIpoptOptions& options = {});

}  // namespace navspace::reference
