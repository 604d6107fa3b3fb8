#pragma once
/// @file
/// Small geometric and statistical primitives, in one place: every part of navspace that projects
/// onto a segment, takes a median or measures a polyline uses these.

#include <algorithm>
#include <vector>

#include "navspace/core/types.h"

namespace navspace {

inline constexpr double kPi = 3.14159265358979323846;
/// One degree in radians.
inline constexpr double kDegree = kPi / 180.0;

/// The parameter t in [0, 1] of the point a + t (b - a) of segment [a, b] nearest to x; 0 for a
/// segment of zero length. Any fixed-size Eigen vector (2-D or 3-D).
template <typename Vector>
double SegmentParameter(const Vector& x, const Vector& a, const Vector& b) {
  const Vector d = b - a;
  const double len2 = d.squaredNorm();
  return len2 > 0.0 ? std::clamp((x - a).dot(d) / len2, 0.0, 1.0) : 0.0;
}

/// The point of segment [a, b] nearest to x.
template <typename Vector>
Vector ClosestPointOnSegment(const Vector& x, const Vector& a, const Vector& b) {
  return a + SegmentParameter(x, a, b) * (b - a);
}

/// The distance from x to segment [a, b].
template <typename Vector>
double DistanceToSegment(const Vector& x, const Vector& a, const Vector& b) {
  return (ClosestPointOnSegment(x, a, b) - x).norm();
}

/// The median of `values`: the element at index size/2 once sorted (the upper one of the two
/// middle elements for an even count); `empty` where there are none.
inline double Median(std::vector<double> values, double empty = 0.0) {
  if (values.empty()) return empty;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

/// The length of the polyline through `points` (0 for fewer than two).
inline double PathLength(const Points& points) {
  double length = 0.0;
  for (size_t i = 0; i + 1 < points.size(); ++i) length += (points[i + 1] - points[i]).norm();
  return length;
}

}  // namespace navspace
