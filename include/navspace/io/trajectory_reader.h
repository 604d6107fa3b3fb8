#pragma once
/// @file
/// Reading camera/robot trajectories. Each Pose is T_map_body in the file's map frame and units:
/// `position` is the body origin (camera centre), `orientation` rotates body-frame vectors into
/// the map frame. The body frame is the camera frame of the source tool (ORB-SLAM, TUM, KITTI,
/// COLMAP: x right, y down, z forward; BAL: x right, y up, looking down -z).
///
/// Errors: every reader throws navspace::InputError (what() = "FILE:LINE: reason") for a missing
/// or unreadable file, a wrong number of columns, a non-numeric token, NaN or Inf, an invalid
/// rotation (quaternion norm off 1 by more than kQuaternionNormTolerance, or a KITTI matrix that
/// is not a rotation within kRotationTolerance) and an empty result (no poses). A single pose is
/// accepted here; stages that need more check it themselves.
///
/// Thread safety: the functions keep no state; concurrent calls on different files are safe.

#include "navspace/core/types.h"

#include <string>

namespace navspace {

/// Trajectory file formats.
/// - kTum: "timestamp tx ty tz qx qy qz qw" per line (T_world_cam); '#' comments; columns after
///   the eighth are ignored (ORB-SLAM's KeyFrameTrajectory.txt with 24 numbers reads as TUM).
///   The quaternion is normalised after the norm check.
/// - kKitti: 12 numbers per line, row-major 3x4 [R|t] = T_world_cam; no time stamps (NaN). R is
///   projected onto the nearest rotation (SVD) after the check.
/// - kXyz: exactly the first three numbers of a line are x y z (a leading time stamp is NOT
///   supported; columns after the third are ignored); has_orientation = false, timestamp NaN.
/// - kColmap: COLMAP images.txt (or a folder holding it): pairs of lines
///   "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME" (world-to-camera) and the 2-D points (skipped).
///   position = -R^T t, orientation = R^T; poses sorted by IMAGE_ID; no time stamps.
/// - kBal: the cameras of a BAL problem file: R = Rodrigues(r), position = -R^T t,
///   orientation = R^T diag(1, -1, -1): BAL's camera frame (looking down -z, y up) turned into the
///   body frame all readers share (x right, y down, z forward). BAL cameras
///   are not in time order, so they are put in path order (see OrderAlongPath in
///   src/io/path_order_internal.h: the shorter open path of a principal-axis sort and a
///   nearest-neighbour chain from an end of the minimum spanning tree's diameter improved by
///   2-opt, oriented so that the first pose has the smaller BAL index of the two ends). Map-point
///   observations of the same file use the same order. No time stamps.
enum class TrajectoryFormat { kAuto, kTum, kKitti, kXyz, kColmap, kBal };

/// | |q| - 1 | allowed before a quaternion is rejected (then it is normalised). Accepts files
/// rounded to 3 decimals; rejects zero and unnormalised quaternions.
inline constexpr double kQuaternionNormTolerance = 5e-3;
/// max |R^T R - I| entry allowed for a KITTI rotation (det R must also be > 0).
inline constexpr double kRotationTolerance = 5e-3;

/// "auto", "tum", "kitti", "xyz", "colmap", "bal" (case-insensitive).
/// Throws OptionError listing the valid names for anything else.
TrajectoryFormat ParseTrajectoryFormat(const std::string& name);

/// The name ParseTrajectoryFormat accepts ("auto", "tum", ...).
const char* ToString(TrajectoryFormat format);

/// Guesses the format of `path`: a folder holding images.txt or a file named images.txt ->
/// kColmap; .ply/.pcd are rejected (not trajectories); otherwise by content (first 64 KiB):
/// COLMAP's "# Image list" header, BAL (first line exactly 3 non-negative integers followed by an
/// observation line), every line exactly 12 numbers -> kKitti, every line >= 8 numbers with a
/// unit quaternion in columns 5..8 -> kTum, every line exactly 3 numbers -> kXyz.
/// Throws InputError if the file is unreadable or fits none of these.
TrajectoryFormat DetectTrajectoryFormat(const std::string& path);

/// Reads the poses of `path` in `format` (kAuto: DetectTrajectoryFormat), in file order (TUM,
/// KITTI, xyz), IMAGE_ID order (COLMAP) or path order (BAL); a pipe or device is read once and its
/// format told from those bytes. Never returns an empty trajectory.
/// Throws InputError as described at the top of this file.
Trajectory ReadTrajectory(const std::string& path,
                          TrajectoryFormat format = TrajectoryFormat::kAuto);

}  // namespace navspace
