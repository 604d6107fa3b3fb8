#pragma once
/// @file
/// Value types shared by every stage: points, poses, trajectories, observations.
/// Frames and units: everything is in the map frame of the input, in map units
/// (metres for metric SLAM, arbitrary for monocular SLAM).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace navspace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// A set of 3-D points in the map frame. Vector3d has no alignment requirement, so a plain
/// std::vector is safe.
using Points = std::vector<Vec3>;

/// A straight obstacle segment from `a` to `b` (a == b is a point), for example a wall of the
/// frontier of unknown space standing from floor to ceiling.
struct Segment {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  bool operator==(const Segment& o) const { return a == o.a && b == o.b; }
};
using Segments = std::vector<Segment>;

/// A pose of the camera/robot in the map frame, T_map_body: `position` is the body origin
/// (camera centre) and `orientation` rotates body-frame vectors into the map frame. Every reader
/// gives cameras the same body frame, the usual optical one: x right, y down, z forward (TUM,
/// KITTI and COLMAP already use it; BAL's OpenGL-style frame is converted).
struct Pose {
  /// Seconds, or NaN where the input has no time stamps.
  double timestamp = std::numeric_limits<double>::quiet_NaN();
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  /// False where the input gives positions only (plain x y z trajectories).
  bool has_orientation = false;
};

/// Poses in the order the robot drove them.
using Trajectory = std::vector<Pose>;

/// "Pose `pose` saw point `point`": indices into a Trajectory and a Points of the same input.
struct Observation {
  std::int32_t pose = 0;
  std::int32_t point = 0;
};

/// Map points as read from a file, with which pose saw which point where the input says so.
struct MapPoints {
  Points points;
  /// Empty where the input carries no observations. Pose indices refer to the trajectory of the
  /// same input: keyframe line for ORB-SLAM dumps, camera in path order for BAL, image for COLMAP.
  std::vector<Observation> observations;
  /// Points the reader dropped as documented (PCD's NaN "no return" points of organised clouds);
  /// 0 for every other format, which rejects NaN. Reported so that a drop is never silent.
  std::size_t dropped_nan = 0;
};

}  // namespace navspace
