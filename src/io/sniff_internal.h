#pragma once
// Content tests shared by DetectPointFormat and DetectTrajectoryFormat. They look at the numbers
// of the first data lines (SniffNumberLines) and are conservative: a test passes only if every
// sampled line fits.

#include "io/rotation_internal.h"
#include "navspace/core/types.h"

#include <cmath>
#include <cstddef>
#include <set>
#include <vector>

namespace navspace::internal {

using NumberLines = std::vector<std::vector<double>>;

inline constexpr std::size_t kSniffBytes = 64 * 1024;
inline constexpr std::size_t kSniffLines = 200;

/// Every line has >= 8 numbers and columns 5..8 (qx qy qz qw) form a unit quaternion.
inline bool LooksLikeTum(const NumberLines& lines) {
  if (lines.empty()) return false;
  for (const auto& v : lines) {
    if (v.size() < 8) return false;
    const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) return false;
  }
  return true;
}

/// Every line has exactly 12 numbers.
inline bool AllTwelve(const NumberLines& lines) {
  if (lines.empty()) return false;
  for (const auto& v : lines) {
    if (v.size() != 12) return false;
  }
  return true;
}

/// Every line has exactly 12 numbers whose 3x3 part is a rotation.
inline bool LooksLikeKitti(const NumberLines& lines) {
  if (!AllTwelve(lines)) return false;
  for (const auto& v : lines) {
    Mat3 R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if (!(OrthonormalityError(R) <= kRotationTolerance) || !(R.determinant() > 0)) return false;
  }
  return true;
}

/// ORB-SLAM map points per keyframe: every line 1 + 3n numbers with n >= 2, first column (the
/// time stamp) non-decreasing, and either the counts vary between lines (keyframes see different
/// numbers of points) or every first column is a Unix time (> 1e8 s, later than 1973), which a
/// fixed-width xyz file with extra columns would not have.
inline bool LooksLikeOrbSlam(const NumberLines& lines, long* unordered_line = nullptr) {
  if (lines.empty()) return false;
  std::set<std::size_t> counts;
  bool unix_times = true;
  long unordered = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& v = lines[i];
    if (v.size() < 7 || (v.size() - 1) % 3 != 0) return false;
    if (i > 0 && v[0] < lines[i - 1][0] && unordered == 0) unordered = static_cast<long>(i) + 1;
    counts.insert(v.size());
    unix_times = unix_times && v[0] > 1e8;
  }
  if (!(counts.size() > 1 || unix_times)) return false;
  // The structure of a dump, with its timestamps out of order: say so rather than read it as xyz.
  if (unordered != 0) {
    if (unordered_line != nullptr) *unordered_line = unordered;
    return false;
  }
  return true;
}

/// Every line has at least / exactly `n` numbers (false for no lines).
inline bool AllCountsAtLeast(const NumberLines& lines, std::size_t n) {
  if (lines.empty()) return false;
  for (const auto& v : lines) {
    if (v.size() < n) return false;
  }
  return true;
}
inline bool AllCountsExactly(const NumberLines& lines, std::size_t n) {
  if (lines.empty()) return false;
  for (const auto& v : lines) {
    if (v.size() != n) return false;
  }
  return true;
}

}  // namespace navspace::internal
