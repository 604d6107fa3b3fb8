#pragma once
/// @file
/// Ellipsoid as the image of the unit ball, E = {C u + d : |u| <= 1}.

#include <Eigen/Cholesky>

#include <cmath>

#include "navspace/core/types.h"

namespace navspace {

/// C symmetric positive definite, d the centre. Volume = (4/3) pi det C.
struct Ellipsoid {
  Mat3 C = Mat3::Identity();
  Vec3 d = Vec3::Zero();

  double LogDet() const { return std::log(C.determinant()); }
  double Volume() const { return 4.0 / 3.0 * 3.14159265358979323846 * C.determinant(); }
  /// |C^{-1} (x - d)|: below 1 inside, 1 on the surface.
  double UnitBallNorm(const Vec3& x) const { return C.llt().solve(x - d).norm(); }
};

}  // namespace navspace
