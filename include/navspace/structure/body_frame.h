#pragma once
/// @file
/// Which body frame a trajectory's orientations are written in. navspace works in the camera
/// (optical) convention throughout: x right, y down, z forward (TUM and KITTI camera files,
/// ORB-SLAM, COLMAP; BAL is converted by its reader). Robot and lidar trajectories (wheel
/// odometry, ROS base_link, many TUM files recorded on robots) use x forward, y left, z up. The
/// same poses written in the two conventions must give the same regions, so the pipeline turns
/// a robot-frame trajectory into the camera convention before anything reads an orientation:
///   R_map_camera = R_map_robot * R_robot_camera,  R_robot_camera = [ 0  0  1 ]
///                                                                  [-1  0  0 ]
///                                                                  [ 0 -1  0 ]
/// (the camera's x right is the robot's -y, its y down the robot's -z, its z forward the
/// robot's x).
///
/// ## Detection (BodyFrame::kAuto)
/// From the direction of travel in the body frame: the step-length weighted mean of the unit
/// steps between consecutive poses, R_i^T (p_{i+1} - p_i) / |.|. Mostly along +z (> 0.5): the
/// camera convention. Mostly along +x: the robot convention, unless the body y axis holds still
/// in the map while z turns (the mean resultant length of y exceeds z's by 0.1), which is a
/// camera looking sideways (y is vertical). Anything else, or no orientations or no motion:
/// the camera convention, reported as a default.

#include <string>

#include "navspace/core/types.h"

namespace navspace {

enum class BodyFrame {
  kAuto,    ///< Detect from the direction of travel (see the file comment).
  kCamera,  ///< x right, y down, z forward.
  kRobot,   ///< x forward, y left, z up.
};
/// "auto", "camera" or "robot".
const char* ToString(BodyFrame frame);
/// "auto", "camera" or "robot"; throws OptionError otherwise.
BodyFrame ParseBodyFrame(const std::string& name);

struct BodyFrameEstimate {
  /// kCamera or kRobot: the convention the input was read in.
  BodyFrame frame = BodyFrame::kCamera;
  /// "option", "direction of travel", "steady body y axis (a camera looking sideways)", or
  /// "default: ..." with the reason.
  std::string source = "default: no orientations";
  /// Mean direction of travel in the body frame (see the file comment); zero without motion.
  Vec3 travel_in_body = Vec3::Zero();
  /// Mean resultant lengths of the body y and z axes in the map frame, in [0, 1].
  double steady_y = 0.0;
  double steady_z = 0.0;
  /// Steps between consecutive oriented poses that moved.
  int steps = 0;
};

/// Decides the body frame of `trajectory`. `requested` kCamera or kRobot is taken as given
/// (source "option"), kAuto is detected.
/// @throws InputError if `requested` is kCamera or kRobot and no pose has an orientation (the
///         frame would be meaningless: say auto).
BodyFrameEstimate ResolveBodyFrame(const Trajectory& trajectory, BodyFrame requested);

/// The trajectory with its orientations in the camera convention (a copy; positions, time
/// stamps and poses without orientation unchanged). `frame` is kCamera or kRobot.
Trajectory ToCameraFrame(const Trajectory& trajectory, BodyFrame frame);

/// The inverse: camera-convention orientations written in `frame` (kCamera or kRobot), as a
/// robot's trajectory file would hold them (R_map_robot = R_map_camera R_robot_camera^T).
Trajectory FromCameraFrame(const Trajectory& trajectory, BodyFrame frame);

/// R_robot_camera of the file comment: camera axes as columns in robot coordinates.
Mat3 RobotFromCamera();

}  // namespace navspace
