#pragma once
/// @file
/// Chebyshev ball of a polytope: the largest ball inside it,
///
///   maximize r  subject to  a_i . x + r <= b_i  (rows of A unit length).
///
/// A negative radius means the set is empty: -r is how far the most violated face is from
/// being satisfiable. Used for region intersection tests (overlap depth and a point deep inside).

#include "navspace/geometry/polytope.h"

namespace navspace {

struct ChebyshevBall {
  Vec3 center = Vec3::Zero();
  /// Largest r with a ball of radius r about `center` inside; negative if the polytope is empty.
  double radius = 0.0;
  /// False if the polytope is unbounded (radius then meaningless) or the solver failed.
  bool ok = false;
};

/// @param guess any point (need not be inside); the answer does not depend on it beyond
///        round-off.
/// @param tolerance absolute accuracy of `radius`, map units.
ChebyshevBall ComputeChebyshevBall(const Polytope& P, const Vec3& guess, double tolerance = 1e-9);

/// Chebyshev ball of the intersection P ∩ Q.
ChebyshevBall ComputeIntersectionBall(const Polytope& P, const Polytope& Q, const Vec3& guess,
                                      double tolerance = 1e-9);

/// True iff P ∩ Q holds a ball of radius above `min_radius` (map units). Stops as soon as the
/// barrier iterate proves it (a feasible radius above) or disproves it (the duality bound below),
/// so it is much cheaper than the full ball for clear cases.
bool IntersectionDeeperThan(const Polytope& P, const Polytope& Q, const Vec3& guess,
                            double min_radius);

}  // namespace navspace
