#include "navspace/structure/body_frame.h"

#include "navspace/core/error.h"

namespace navspace {

const char* ToString(BodyFrame frame) {
  switch (frame) {
    case BodyFrame::kAuto:
      return "auto";
    case BodyFrame::kCamera:
      return "camera";
    case BodyFrame::kRobot:
      return "robot";
  }
  return "?";
}

BodyFrame ParseBodyFrame(const std::string& name) {
  if (name == "auto") return BodyFrame::kAuto;
  if (name == "camera") return BodyFrame::kCamera;
  if (name == "robot") return BodyFrame::kRobot;
  throw OptionError("body_frame", name, "one of: auto, camera, robot");
}

Mat3 RobotFromCamera() {
  Mat3 m;
  m << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return m;
}

BodyFrameEstimate ResolveBodyFrame(const Trajectory& trajectory, BodyFrame requested) {
  BodyFrameEstimate out;
  int oriented = 0;
  Vec3 sum_y = Vec3::Zero(), sum_z = Vec3::Zero();
  for (const Pose& p : trajectory) {
    if (!p.has_orientation) continue;
    ++oriented;
    sum_y += p.orientation * Vec3::UnitY();
    sum_z += p.orientation * Vec3::UnitZ();
  }
  if (requested != BodyFrame::kAuto) {
    if (oriented == 0) {
      throw InputError(std::string("body frame '") + ToString(requested) +
                       "' was asked for, but no pose of the trajectory has an orientation "
                       "(use auto)");
    }
    out.frame = requested;
    out.source = "option";
  }
  if (oriented == 0) return out;
  out.steady_y = sum_y.norm() / oriented;
  out.steady_z = sum_z.norm() / oriented;

  // The direction of travel in the body frame, weighted by step length.
  Vec3 travel = Vec3::Zero();
  double length = 0.0;
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
    const Pose& a = trajectory[i];
    if (!a.has_orientation) continue;
    const Vec3 d = trajectory[i + 1].position - a.position;
    const double n = d.norm();
    if (!(n > 0.0)) continue;
    travel += a.orientation.inverse() * d;  // |d| times the unit step
    length += n;
    ++out.steps;
  }
  if (length > 0.0) out.travel_in_body = travel / length;
  if (requested != BodyFrame::kAuto) return out;

  const Vec3& f = out.travel_in_body;
  if (out.steps == 0) {
    out.source = "default: no motion";
  } else if (f.z() > 0.5) {
    out.frame = BodyFrame::kCamera;
    out.source = "direction of travel";
  } else if (f.x() > 0.5) {
    if (out.steady_y > out.steady_z + 0.1) {
      out.frame = BodyFrame::kCamera;
      out.source = "steady body y axis (a camera looking sideways)";
    } else {
      out.frame = BodyFrame::kRobot;
      out.source = "direction of travel";
    }
  } else {
    out.source = "default: travel along no forward axis";
  }
  return out;
}

namespace {
// Every orientation turned on the body side by q: R -> R q.
Trajectory TurnedInBody(const Trajectory& trajectory, const Eigen::Quaterniond& q) {
  Trajectory out = trajectory;
  for (Pose& p : out) {
    if (p.has_orientation) p.orientation = (p.orientation * q).normalized();
  }
  return out;
}
}  // namespace

Trajectory ToCameraFrame(const Trajectory& trajectory, BodyFrame frame) {
  if (frame != BodyFrame::kRobot) return trajectory;
  return TurnedInBody(trajectory, Eigen::Quaterniond(RobotFromCamera()));
}

Trajectory FromCameraFrame(const Trajectory& trajectory, BodyFrame frame) {
  if (frame != BodyFrame::kRobot) return trajectory;
  return TurnedInBody(trajectory, Eigen::Quaterniond(Mat3(RobotFromCamera().transpose())));
}

}  // namespace navspace
