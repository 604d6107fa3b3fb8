#pragma once
// Private readers of the line-based numeric formats: xyz points, ORB-SLAM map-point dumps, TUM,
// KITTI and xyz trajectories. Comments ('#' to the end of a line) and blank lines are skipped;
// every other line must parse completely (see ParseNumberLine).

#include "navspace/core/types.h"

#include <string>

namespace navspace::internal {

/// "x y z [ignored ...]" per line.
Points ReadXyzPoints(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
Points ParseXyzPoints(const std::string& text, const std::string& path);

/// "timestamp X1 Y1 Z1 ..." per keyframe line (1 + 3n numbers, n >= 0); identical triples merged
/// in order of first appearance; one observation per listed triple, pose = data line index.
MapPoints ReadOrbSlamPoints(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
MapPoints ParseOrbSlamPoints(const std::string& text, const std::string& path);

/// "timestamp tx ty tz qx qy qz qw [ignored ...]" per line (T_world_cam).
Trajectory ReadTumTrajectory(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
Trajectory ParseTumTrajectory(const std::string& text, const std::string& path);

/// 12 numbers per line, row-major [R|t] (T_world_cam).
Trajectory ReadKittiTrajectory(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
Trajectory ParseKittiTrajectory(const std::string& text, const std::string& path);

/// "x y z [ignored ...]" per line, positions only.
Trajectory ReadXyzTrajectory(const std::string& path);
/// The same from the file's bytes in memory (a pipe read once, a fuzzer's input); `path`
/// names the source in errors (and, for COLMAP points, where images.txt is looked for).
Trajectory ParseXyzTrajectory(const std::string& text, const std::string& path);

}  // namespace navspace::internal
