#pragma once
/// @file
/// Reading sparse map points (and which pose saw which point) from the files SLAM and SfM tools
/// write. Frame and units: points come back exactly as the file states them, in the file's map
/// frame and units (metres for metric SLAM, arbitrary for monocular SLAM and BAL); nothing is
/// rescaled or re-centred.
///
/// Errors: every reader throws navspace::InputError (what() = "FILE:LINE: reason", LINE omitted
/// where no line applies) for a missing or unreadable file, a wrong number of columns, a
/// non-numeric token, a NaN or Inf value, a truncated file and an empty result (no points).
/// Nothing is silently skipped except what a function documents (comments, blank lines, the NaN
/// "no return" points of PCD).
///
/// Thread safety: the functions keep no state; concurrent calls on different files are safe.

#include "navspace/core/types.h"

#include <string>

namespace navspace {

/// Map-point file formats.
/// - kPly: PLY, ascii / binary_little_endian / binary_big_endian; the `vertex` element's x, y, z
///   (float or double) in any property order; other properties (colour, normals) and elements
///   after the vertices (faces) are ignored. No observations.
/// - kPcd: PCL's PCD (ascii, binary, binary_compressed); x, y, z of type float32 or float64, kept
///   at their precision. Header and body are read here (file and line in errors; binary and LZF
///   bodies without PCL's io library, whose reader the tests keep as the reference). Points with a
///   NaN coordinate are dropped (organised clouds mark "no return" with NaN) and counted in
///   MapPoints::dropped_nan; an Inf coordinate is an error. No observations.
/// - kXyz: one point per line, "x y z" separated by spaces, tabs or commas; '#' starts a comment,
///   blank lines are skipped, columns after the third are ignored. No observations.
/// - kOrbSlam: ORB-SLAM map points per keyframe, one keyframe per line:
///   "timestamp X1 Y1 Z1 X2 Y2 Z2 ..." (1 + 3n numbers, n >= 0). Bit-identical triples are one
///   point; points are numbered in order of first appearance. Each listed triple is one
///   Observation{pose = keyframe line index (0-based, counting data lines only), point}.
/// - kBal: a Bundle Adjustment in the Large problem file. Observations in file order, with
///   `pose` = the camera's index in the path order of ReadTrajectory(path, TrajectoryFormat::kBal).
/// - kColmap: COLMAP text model points3D.txt (or a folder holding it). Observations from each
///   point's track, `pose` = index of the image in ReadTrajectory(images.txt beside it), i.e. in
///   IMAGE_ID order; where images.txt is absent the observations are left empty.
enum class PointFormat { kAuto, kPly, kPcd, kXyz, kOrbSlam, kBal, kColmap };

/// "auto", "ply", "pcd", "xyz", "orbslam", "bal", "colmap" (case-insensitive).
/// Throws OptionError listing the valid names for anything else.
PointFormat ParsePointFormat(const std::string& name);

/// The name ParsePointFormat accepts ("auto", "ply", ...).
const char* ToString(PointFormat format);

/// Guesses the format of `path`: a folder holding points3D.txt -> kColmap; by extension .ply,
/// .pcd; by name points3D.txt -> kColmap; otherwise by content: "ply" magic, PCD header,
/// COLMAP's "# 3D point list" header, BAL (a first line of exactly 3 non-negative integers followed
/// by an observation line "cam point x y"), ORB-SLAM (every line 1 + 3n numbers, n >= 2, with
/// varying counts or Unix-time first columns), then plain xyz (every line >= 3 numbers). Looks at
/// the first 64 KiB only (more where the first line is longer, up to 16 MiB). A BAL problem
/// whose header line is broken is an error naming that line, not xyz. Throws InputError if the
/// file is unreadable or fits none of these (pass the format explicitly then); a line that is not
/// numbers is named with its line and column, as the readers would. A pipe or device: InputError
/// (detection would consume it; ReadMapPoints reads it once and detects on the same bytes).
PointFormat DetectPointFormat(const std::string& path);

/// Reads the map points of `path` in `format` (kAuto: DetectPointFormat). A pipe or device
/// (/dev/stdin) is read once, up to 1 GiB, and its format told from those bytes. Never returns an
/// empty point set. Throws InputError as described at the top of this file.
MapPoints ReadMapPoints(const std::string& path, PointFormat format = PointFormat::kAuto);

/// Map points with the poses that saw them, from a file that holds both.
struct MapWithPoses {
  MapPoints map;
  Trajectory trajectory;
};

/// Reads the points and the poses of a file that holds both (kBal: its points and observations
/// as ReadMapPoints gives them, its cameras as ReadTrajectory(path, TrajectoryFormat::kBal)
/// does), parsing it once: half the time of the two calls. kAuto: DetectPointFormat, or from the
/// bytes of a pipe or device, which is read once. Throws InputError as ReadMapPoints does, and
/// where the format holds no poses.
MapWithPoses ReadMapWithPoses(const std::string& path, PointFormat format = PointFormat::kAuto);

}  // namespace navspace
