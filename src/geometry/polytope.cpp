#include "navspace/geometry/polytope.h"

#include "navspace/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace navspace {

Polytope::Polytope(const Eigen::Ref<const MatrixX3>& A, const Eigen::Ref<const Eigen::VectorXd>& b)
    : A_(A), b_(b) {
  if (A.rows() != b.size()) {
    throw InputError("Polytope: A has " + std::to_string(A.rows()) + " rows but b has " +
                     std::to_string(b.size()) + " entries");
  }
  for (int i = 0; i < A_.rows(); ++i) {
    const double n = A_.row(i).norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
      throw InputError("Polytope: row " + std::to_string(i) + " of A is zero or not finite");
    }
    // Rows already unit to round-off are kept bit for bit, so reading back a written polytope
    // gives the same doubles.
    if (std::abs(n - 1.0) > 4.0 * std::numeric_limits<double>::epsilon()) {
      A_.row(i) /= n;
      b_(i) /= n;
    }
  }
}

Polytope Polytope::Box(const Vec3& lower, const Vec3& upper) {
  MatrixX3 A(6, 3);
  Eigen::VectorXd b(6);
  A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  b << upper.x(), -lower.x(), upper.y(), -lower.y(), upper.z(), -lower.z();
  return Polytope(A, b);
}

void Polytope::AddFace(const Vec3& a, double b) {
  const double n = a.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw InputError("Polytope::AddFace: normal is zero or not finite");
  }
  const int r = num_faces();
  A_.conservativeResize(r + 1, Eigen::NoChange);
  b_.conservativeResize(r + 1);
  A_.row(r) = a.transpose() / n;
  b_(r) = b / n;
}

void Polytope::AddFaces(const std::vector<Vec3>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) {
    throw InputError("Polytope::AddFaces: " + std::to_string(a.size()) + " normals and " +
                     std::to_string(b.size()) + " offsets");
  }
  for (const Vec3& n : a) {
    const double norm = n.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) {
      throw InputError("Polytope::AddFaces: normal is zero or not finite");
    }
  }
  const int r = num_faces(), k = static_cast<int>(a.size());
  if (k == 0) return;
  A_.conservativeResize(r + k, Eigen::NoChange);
  b_.conservativeResize(r + k);
  for (int i = 0; i < k; ++i) {
    const double n = a[i].norm();
    A_.row(r + i) = a[i].transpose() / n;
    b_(r + i) = b[i] / n;
  }
}

double Polytope::SignedViolation(const Vec3& x) const {
  // No face reaches +inf: the full maximum, in the same arithmetic as the early-exit form.
  return SignedViolationBelow(x, std::numeric_limits<double>::infinity());
}

double Polytope::SignedViolationBelow(const Vec3& x, double level, int* hint) const {
  double worst = -std::numeric_limits<double>::infinity();
  const Eigen::Index m = b_.size();
  const double* a0 = A_.col(0).data();
  const double* a1 = A_.col(1).data();
  const double* a2 = A_.col(2).data();
  const double* b = b_.data();
  const Eigen::Index start = hint != nullptr && *hint >= 0 && *hint < m ? *hint : 0;
  for (Eigen::Index k = 0, i = start; k < m; ++k, i = i + 1 == m ? 0 : i + 1) {
    const double v = a0[i] * x.x() + a1[i] * x.y() + a2[i] * x.z() - b[i];
    if (v >= level) {
      if (hint != nullptr) *hint = static_cast<int>(i);
      return v;
    }
    worst = std::max(worst, v);
  }
  return worst;
}

bool Polytope::ClipSegment(const Vec3& p, const Vec3& q, double* t0, double* t1, double tol,
                           int* hint) const {
  double lo = 0.0, hi = 1.0;
  const Vec3 dir = q - p;
  const int m = num_faces();
  const int start = hint != nullptr && *hint >= 0 && *hint < m ? *hint : 0;
  for (int k = 0, i = start; k < m; ++k, i = i + 1 == m ? 0 : i + 1) {
    const double num = b_(i) + tol - A_.row(i).dot(p);
    const double den = A_.row(i).dot(dir);
    if (den == 0.0) {
      if (num < 0.0) {
        if (hint != nullptr) *hint = i;
        return false;
      }
      continue;
    }
    const double t = num / den;
    if (den > 0.0) {
      hi = std::min(hi, t);
    } else {
      lo = std::max(lo, t);
    }
    if (lo > hi) {
      if (hint != nullptr) *hint = i;
      return false;
    }
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

}  // namespace navspace
