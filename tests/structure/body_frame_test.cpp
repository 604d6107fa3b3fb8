#include "navspace/structure/body_frame.h"

#include <gtest/gtest.h>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

TEST(BodyFrame, RobotFromCameraMapsTheAxes) {
  const Mat3 m = RobotFromCamera();
  EXPECT_TRUE(m.col(0).isApprox(-Vec3::UnitY()));  // camera right = robot -y (y is left)
  EXPECT_TRUE(m.col(1).isApprox(-Vec3::UnitZ()));  // camera down = robot -z
  EXPECT_TRUE(m.col(2).isApprox(Vec3::UnitX()));   // camera forward = robot x
  EXPECT_NEAR(m.determinant(), 1.0, 1e-15);
}

TEST(BodyFrame, DetectsCameraAndRobotFromTheDirectionOfTravel) {
  const Trajectory camera = MakeBuiltInWorld("square_loop", 1).trajectory;
  const BodyFrameEstimate c = ResolveBodyFrame(camera, BodyFrame::kAuto);
  EXPECT_EQ(c.frame, BodyFrame::kCamera);
  EXPECT_EQ(c.source, "direction of travel");
  EXPECT_GT(c.travel_in_body.z(), 0.95);
  const Trajectory robot = FromCameraFrame(camera, BodyFrame::kRobot);
  const BodyFrameEstimate r = ResolveBodyFrame(robot, BodyFrame::kAuto);
  EXPECT_EQ(r.frame, BodyFrame::kRobot);
  EXPECT_GT(r.travel_in_body.x(), 0.95);
  EXPECT_GT(r.steady_z, 0.99);  // z is up and holds still while the heading turns
  // Turned back into the camera convention, the orientations are the original ones.
  const Trajectory back = ToCameraFrame(robot, r.frame);
  for (size_t i = 0; i < camera.size(); ++i) {
    EXPECT_LT(back[i].orientation.angularDistance(camera[i].orientation), 1e-12) << i;
    EXPECT_EQ(back[i].position, camera[i].position);
  }
}

// A camera looking left while the robot drives the loop travels along its own +x, as a robot
// frame would; its y axis stays vertical while z turns, so it is still a camera.
TEST(BodyFrame, SidewaysCameraOnATurningPathStaysCamera) {
  Trajectory t = MakeBuiltInWorld("square_loop", 1).trajectory;
  const Eigen::Quaterniond look_left(
      Eigen::AngleAxisd(-0.5 * 3.14159265358979323846, Vec3::UnitY()));
  for (Pose& p : t) p.orientation = p.orientation * look_left;
  const BodyFrameEstimate e = ResolveBodyFrame(t, BodyFrame::kAuto);
  EXPECT_GT(e.travel_in_body.x(), 0.9);
  EXPECT_EQ(e.frame, BodyFrame::kCamera);
  EXPECT_EQ(e.source, "steady body y axis (a camera looking sideways)");
}

TEST(BodyFrame, DefaultsAndOptions) {
  Trajectory positions(3);
  for (int i = 0; i < 3; ++i) positions[i].position = Vec3(i, 0, 0);
  const BodyFrameEstimate e = ResolveBodyFrame(positions, BodyFrame::kAuto);
  EXPECT_EQ(e.frame, BodyFrame::kCamera);
  EXPECT_EQ(e.source, "default: no orientations");
  NAVSPACE_EXPECT_THROW_MESSAGE(ResolveBodyFrame(positions, BodyFrame::kCamera), InputError,
                                "no pose of the trajectory has an orientation");
  NAVSPACE_EXPECT_THROW_MESSAGE(ParseBodyFrame("base_link"), OptionError,
                                "one of: auto, camera, robot");
  Trajectory still(2);
  for (Pose& p : still) p.has_orientation = true;
  EXPECT_EQ(ResolveBodyFrame(still, BodyFrame::kAuto).source, "default: no motion");
  const BodyFrameEstimate forced =
      ResolveBodyFrame(MakeBuiltInWorld("square_loop", 1).trajectory, BodyFrame::kRobot);
  EXPECT_EQ(forced.frame, BodyFrame::kRobot);
  EXPECT_EQ(forced.source, "option");
  EXPECT_EQ(ParseBodyFrame(ToString(BodyFrame::kRobot)), BodyFrame::kRobot);
}

}  // namespace
}  // namespace navspace
