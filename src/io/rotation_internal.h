#pragma once
// Checks of rotations read from files, shared by the TUM, KITTI and COLMAP readers.

#include "io/text_internal.h"
#include "navspace/core/error.h"
#include "navspace/core/types.h"
#include "navspace/io/trajectory_reader.h"

#include <Eigen/SVD>

#include <cmath>
#include <string>

namespace navspace::internal {

/// The unit quaternion (w, x, y, z) after checking | |q| - 1 | <= kQuaternionNormTolerance.
/// Throws InputError(file, line, ...) with the norm otherwise (including q = 0).
inline Eigen::Quaterniond CheckedUnitQuaternion(double w, double x, double y, double z,
                                                const std::string& file, long line) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    throw InputError(file, line,
                     "quaternion (qw qx qy qz) = (" + FormatNumber(w) + " " + FormatNumber(x) +
                         " " + FormatNumber(y) + " " + FormatNumber(z) + ") has norm " +
                         FormatNumber(norm) + ", expected 1 within " +
                         FormatNumber(kQuaternionNormTolerance));
  }
  return q.normalized();
}

/// max |R^T R - I| entry.
inline double OrthonormalityError(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
}

/// R projected onto the nearest rotation after checking it is one within kRotationTolerance and
/// det R > 0. Throws InputError(file, line, ...) otherwise.
inline Mat3 CheckedRotation(const Mat3& R, const std::string& file, long line) {
  const double err = OrthonormalityError(R);
  const double det = R.determinant();
  if (!(err <= kRotationTolerance) || !(det > 0)) {
    throw InputError(file, line,
                     "the 3x3 part is not a rotation: max |R^T R - I| = " + FormatNumber(err) +
                         " (allowed " + FormatNumber(kRotationTolerance) +
                         "), det R = " + FormatNumber(det) + " (must be > 0)");
  }
  const Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

}  // namespace navspace::internal
