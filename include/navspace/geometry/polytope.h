#pragma once
/// @file
/// Convex polytope in H-representation, P = {x | A x <= b}.

#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "navspace/core/types.h"

namespace navspace {

/// Rows of A are unit length (the constructor normalizes them and scales b to match), so
/// `b_i - a_i . x` is the Euclidean distance of x to the plane of face i, positive inside.
/// The set may be unbounded or empty; the builder always adds a bounding box, so its regions are
/// bounded. Value type; cheap to copy for the sizes here (tens of faces).
class Polytope {
 public:
  using MatrixX3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;

  Polytope() = default;
  /// @pre A.rows() == b.size(); every row of A nonzero (throws InputError otherwise).
  Polytope(const Eigen::Ref<const MatrixX3>& A, const Eigen::Ref<const Eigen::VectorXd>& b);

  /// The axis-aligned box [lower, upper] as six faces. @pre lower <= upper componentwise.
  static Polytope Box(const Vec3& lower, const Vec3& upper);

  const MatrixX3& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  int num_faces() const { return static_cast<int>(b_.size()); }

  /// Appends the face a . x <= b (a is normalized here).
  void AddFace(const Vec3& a, double b);

  /// Appends the faces a[i] . x <= b[i] in order, as AddFace each, with one allocation. Nothing
  /// is added if any normal is zero or not finite (InputError). @pre a.size() == b.size().
  void AddFaces(const std::vector<Vec3>& a, const std::vector<double>& b);

  /// max_i (a_i . x - b_i): negative inside (minus the distance to the nearest face plane),
  /// positive outside (a lower bound on the distance to the set).
  double SignedViolation(const Vec3& x) const;

  /// SignedViolation(x) where it is below `level`; otherwise some value >= level, returned at the
  /// first face that reaches it. Same rounding as SignedViolation, so tests such as
  /// `v < level` agree exactly with the full evaluation; a far point costs a few faces.
  /// With `hint`, the scan starts at face *hint (cyclically) and *hint becomes the face that
  /// reached `level`: nearby points, scanned in turn, are often beyond the same face.
  double SignedViolationBelow(const Vec3& x, double level, int* hint = nullptr) const;

  /// True iff A x <= b + tol for every face.
  bool Contains(const Vec3& x, double tol = 1e-9) const { return SignedViolation(x) <= tol; }

  /// Parameter interval [t0, t1] of the segment p + t (q - p), t in [0, 1], inside the polytope
  /// (grown by tol). Returns false if the segment misses it. Exact: the set is convex.
  /// With `hint`, the faces are taken from face *hint on (cyclically) and, where the segment
  /// misses, *hint becomes the face that showed it: the answer and the interval are the same in
  /// any order (it only shrinks; an end at zero may come out as -0), and segments side by side
  /// often miss by the same face.
  bool ClipSegment(const Vec3& p, const Vec3& q, double* t0, double* t1, double tol = 0.0,
                   int* hint = nullptr) const;

 private:
  MatrixX3 A_;
  Eigen::VectorXd b_;
};

}  // namespace navspace
