#pragma once
/// @file
/// Maximum-volume ellipsoid inscribed in a polytope:
///
///   maximize    log det C
///   subject to  |C a_i| + a_i . d <= b_i,  i = 1..m,   C symmetric positive definite,
///
/// 9 unknowns in 3-D (6 for C, 3 for d). Solved here by a primal barrier (interior-point) Newton
/// method with exact 9x9 Hessians; no conic solver needed. reference/ has the same problem for
/// Ipopt, used as the reference in tests and benchmarks.

#include <string>

#include "navspace/geometry/ellipsoid.h"
#include "navspace/geometry/polytope.h"

namespace navspace {

struct MvieOptions {
  /// Stop when the bound on the gap in log det C is below this: (nu + (l + sqrt(nu)) l / (1 - l))
  /// / t at barrier parameter t and Newton decrement l, nu = 2m (the cone barrier has parameter
  /// 2 per face). [1e-9, 1]: finer is beyond double precision on polytopes of a few dozen faces.
  double gap_tolerance = 1e-9;
  /// Newton iterations over all barrier stages. >= 1.
  int max_newton_iterations = 200;
  /// Validates; throws OptionError naming field, value and rule.
  void Validate() const;
};

struct MvieResult {
  Ellipsoid ellipsoid;
  /// True when the gap bound reached gap_tolerance.
  bool converged = false;
  int newton_iterations = 0;
  /// Upper bound on (optimal log det) - (returned log det).
  double gap_bound = 0.0;
  std::string message;
};

/// @param P the polytope, bounded with non-empty interior (else converged = false, message says
/// why)
/// @param interior a point strictly inside P; the start of the barrier path.
/// @param start optional ellipsoid to warm-start from: kept as it is where it lies strictly
///        inside P (reach below 1 - 1e-6: typically a solve of a nearby polytope, or a looser
///        solve of this one, near the central path), else shrunk about its own centre to reach
///        0.9 (ignored if that centre is not strictly inside P).
MvieResult SolveMvie(const Polytope& P, const Vec3& interior, const MvieOptions& options = {},
                     const Ellipsoid* start = nullptr);

}  // namespace navspace
