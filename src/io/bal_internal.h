#pragma once
// Private reader of Bundle Adjustment in the Large problem files, behind both
// ReadMapPoints(kBal) and ReadTrajectory(kBal).

#include "navspace/core/types.h"

#include <string>
#include <string_view>
#include <vector>

namespace navspace::internal {

struct BalProblem {
  /// Cameras in path order (OrderAlongPath): position = -R^T t, orientation = R^T, no time stamps.
  Trajectory cameras;
  /// cameras[k] is camera path_order[k] of the file.
  std::vector<int> path_order;
  /// Points in file order; observations in file order with pose = path index of the camera.
  MapPoints points;
};

/// Parses a BAL problem (see ../shared/data/README.md): "ncams npoints nobs", nobs lines
/// "cam point x y", 9 numbers per camera (r, t, f, k1, k2), 3 per point; layout-agnostic.
/// Throws InputError(file, line, reason) for bad counts, indices out of range, non-numeric or
/// non-finite values, truncation and trailing data.
BalProblem ReadBal(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
BalProblem ParseBal(const std::string& text, const std::string& path);

/// True if `text` starts like a BAL file: a first data line of exactly 3 non-negative integers
/// (cameras and points > 0), followed by an observation line of 4 numbers whose first two are
/// integer indices below the counts (or by camera data if there are no observations).
bool LooksLikeBal(std::string_view text);
/// The line of a BAL problem's header where lines "camera point x y" (at least 3, integers >= 0
/// first) follow a first line that is not a valid header and has not 4 tokens itself (so an xyz
/// file with 4 columns is never taken for one); 0 otherwise.
long LooksLikeBalWithBadHeader(std::string_view text);

/// R(r) for the angle-axis vector r (Rodrigues), exact to rounding also for tiny angles.
Mat3 RodriguesToMatrix(const Vec3& r);

}  // namespace navspace::internal
