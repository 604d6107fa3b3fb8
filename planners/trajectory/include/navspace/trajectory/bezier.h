#pragma once
/// @file
/// Piecewise polynomials in Bernstein (Bezier) form, the shape of the corridor trajectories.
///
/// A piece of degree n over [0, T] is p(t) = sum_i P_i B_i^n(t / T), B_i^n the Bernstein basis.
/// Its r-th time derivative is again a Bezier curve, of degree n - r, with control points
///   n! / (n - r)! / T^r * Delta^r P_i,   i = 0..n-r   (Delta the forward difference),
/// and every curve lies in the convex hull of its control points: a piece whose control points
/// lie in a convex region lies in it, and |p^(r)(t)| never exceeds the largest norm of the r-th
/// derivative's control points.

#include <vector>

#include "navspace/core/types.h"

namespace navspace::trajectory {

/// One polynomial piece in Bernstein form.
struct BezierPiece {
  /// Control points P_0..P_n, n >= 1 the degree.
  Points control;
  /// Time the piece takes, seconds (> 0).
  double duration = 1.0;
  /// Index into FreeSpaceMap::regions of the region its control points lie in.
  int region = -1;

  int degree() const { return static_cast<int>(control.size()) - 1; }
  /// Control points of the r-th time derivative (degree n - r; empty where r > n).
  Points DerivativeControl(int r) const;
  /// The r-th time derivative at local time t in [0, duration] (clamped), by de Casteljau.
  Vec3 Evaluate(double t, int r = 0) const;
};

/// Pieces one after another in time; t = 0 at the start of the first.
struct PiecewiseBezier {
  std::vector<BezierPiece> pieces;

  double Duration() const;
  /// The piece holding time t (clamped to [0, Duration()]) and the local time in it; -1 where
  /// there is no piece.
  int PieceAt(double t, double* local) const;
  /// The r-th derivative at time t (clamped); zero where there is no piece.
  Vec3 Evaluate(double t, int r = 0) const;
};

/// Values of the Bernstein polynomial with control values `c` at u in [0, 1] (de Casteljau).
Vec3 DeCasteljau(Points c, double u);

}  // namespace navspace::trajectory
