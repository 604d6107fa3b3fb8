// The readers on the real third-party data in ../shared/data (see its README.md for what each file
// is and the counts quoted here). Skipped where that folder is absent.
#include "io/bal_internal.h"
#include "io/io_test_util.h"
#include "navspace/core/error.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/trajectory_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace navspace {
namespace {

using test::Join;

double PathLength(const Trajectory& t) {
  double length = 0;
  for (std::size_t i = 1; i < t.size(); ++i) length += (t[i].position - t[i - 1].position).norm();
  return length;
}

// Independent of the readers: every whitespace token of a file as a double.
std::vector<double> AllNumbers(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

TEST(RealData, OrbSlamMapPointsPerKeyframe) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string path = Join(data, "orbslam2_mono_keyframes_mappoints/MapPointsInKeyFrames.txt");
  EXPECT_EQ(DetectPointFormat(path), PointFormat::kOrbSlam);
  const MapPoints m = ReadMapPoints(path);
  EXPECT_EQ(m.points.size(), 8386u);
  EXPECT_EQ(m.observations.size(), 49792u);
  int max_pose = -1;
  std::vector<char> seen(m.points.size(), 0);
  for (const Observation& o : m.observations) {
    ASSERT_GE(o.pose, 0);
    ASSERT_LT(o.pose, 198);
    ASSERT_GE(o.point, 0);
    ASSERT_LT(o.point, static_cast<int>(m.points.size()));
    max_pose = std::max(max_pose, o.pose);
    seen[o.point] = 1;
  }
  EXPECT_EQ(max_pose, 197);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(m.points.size()));
}

// Validates the orientation convention: every map point a keyframe lists lies in front of it
// (camera z forward), and our pose is the inverse of the file's own 4x4 T_cam_world
// (columns 9..24).
TEST(RealData, OrbSlamKeyframesSeeTheirPointsInFront) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string kf_path =
      Join(data, "orbslam2_mono_keyframes_mappoints/KeyFrameTrajectory.txt");
  EXPECT_EQ(DetectTrajectoryFormat(kf_path), TrajectoryFormat::kTum);
  const Trajectory kf = ReadTrajectory(kf_path);
  ASSERT_EQ(kf.size(), 198u);
  for (const Pose& p : kf) {
    EXPECT_TRUE(p.has_orientation);
    EXPECT_NEAR(p.orientation.norm(), 1.0, 1e-12);
  }
  for (std::size_t i = 1; i < kf.size(); ++i) EXPECT_GT(kf[i].timestamp, kf[i - 1].timestamp);

  const MapPoints m =
      ReadMapPoints(Join(data, "orbslam2_mono_keyframes_mappoints/MapPointsInKeyFrames.txt"));
  double min_depth = 1e300;
  for (const Observation& o : m.observations) {
    const Pose& pose = kf[o.pose];
    const Vec3 p_cam = pose.orientation.inverse() * (m.points[o.point] - pose.position);
    min_depth = std::min(min_depth, p_cam.z());
  }
  EXPECT_GT(min_depth, 0.0);

  const std::vector<double> raw = AllNumbers(kf_path);
  ASSERT_EQ(raw.size(), 198u * 24u);
  for (std::size_t i = 0; i < kf.size(); ++i) {
    Eigen::Matrix4d T_cam_world;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T_cam_world(r, c) = raw[24 * i + 8 + 4 * r + c];
    Eigen::Matrix4d T_world_cam = Eigen::Matrix4d::Identity();
    T_world_cam.topLeftCorner<3, 3>() = kf[i].orientation.toRotationMatrix();
    T_world_cam.topRightCorner<3, 1>() = kf[i].position;
    // The file prints 7 decimals.
    EXPECT_LT((T_cam_world * T_world_cam - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-5)
        << i;
  }
}

// Reprojects every observation with our poses and the file's own intrinsics, parsed here
// independently: this checks the centres, orientations, path-order mapping and observation order
// at once. For problem-49 the README quotes a "pre" reprojection error of median 1.5 px and
// maximum 53 px; dubrovnik-3-7 (unoptimised tourist photos) has a median of about 11 px.
void CheckBalReprojection(const std::string& path, std::size_t cams, std::size_t points,
                          std::size_t obs, double max_median_px, double max_px) {
  const std::vector<double> raw = AllNumbers(path);
  ASSERT_EQ(raw.size(), 3 + 4 * obs + 9 * cams + 3 * points);
  const internal::BalProblem bal = internal::ReadBal(path);
  const MapPoints m = ReadMapPoints(path);
  const Trajectory t = ReadTrajectory(path);
  ASSERT_EQ(t.size(), cams);
  ASSERT_EQ(m.points.size(), points);
  ASSERT_EQ(m.observations.size(), obs);
  ASSERT_EQ(bal.path_order.size(), cams);
  std::vector<double> errors;
  std::size_t behind = 0;
  for (std::size_t k = 0; k < obs; ++k) {
    const int raw_cam = static_cast<int>(raw[3 + 4 * k]);
    const int raw_pt = static_cast<int>(raw[4 + 4 * k]);
    const Observation& o = m.observations[k];
    ASSERT_EQ(o.point, raw_pt) << k;
    ASSERT_EQ(bal.path_order[o.pose], raw_cam) << k;
    const double* c = &raw[3 + 4 * obs + 9 * raw_cam];
    const Vec3 r(c[0], c[1], c[2]);
    const Mat3 R =
        r.norm() > 0 ? Mat3(Eigen::AngleAxisd(r.norm(), r.normalized())) : Mat3::Identity();
    const Vec3 centre = -R.transpose() * Vec3(c[3], c[4], c[5]);
    ASSERT_LT((t[o.pose].position - centre).norm(), 1e-9 * (1 + centre.norm())) << k;
    // The body frame looks down +z (x right, y down); BAL's P = R X + t is F times it.
    const Vec3 body = t[o.pose].orientation.inverse() * (m.points[o.point] - t[o.pose].position);
    const Vec3 P(body.x(), -body.y(), -body.z());
    if (P.z() >= 0) ++behind;
    const Eigen::Vector2d p = -P.head<2>() / P.z();
    const double r2 = p.squaredNorm();
    const Eigen::Vector2d pixel = c[6] * (1 + c[7] * r2 + c[8] * r2 * r2) * p;
    errors.push_back((pixel - Eigen::Vector2d(raw[5 + 4 * k], raw[6 + 4 * k])).norm());
  }
  // BAL's projection is blind to the sign of the depth, so "pre" data triangulates a few points
  // behind their cameras (31 of 31,843 in problem-49); a wrong orientation would put half there.
  EXPECT_LE(behind, obs / 500) << "observations behind the camera (BAL cameras look down -z)";
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], max_median_px);
  EXPECT_LT(errors.back(), max_px);
}

TEST(RealData, BalLadybugStreet) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string path = Join(data, "bal/problem-49-7776-pre.txt");
  EXPECT_EQ(DetectPointFormat(path), PointFormat::kBal);
  EXPECT_EQ(DetectTrajectoryFormat(path), TrajectoryFormat::kBal);
  CheckBalReprojection(path, 49, 7776, 31843, 2.0, 60.0);

  const Trajectory t = ReadTrajectory(path);
  const double end_to_end = (t.back().position - t.front().position).norm();
  const double length = PathLength(t);
  EXPECT_GT(end_to_end, 4.5);  // "about 5.5 units long"
  EXPECT_LT(end_to_end, 6.5);
  EXPECT_LT(length, 1.1 * end_to_end);  // 5.65 vs. 5.55 with the current ordering
  // The file order is not the path order: it zigzags.
  const internal::BalProblem bal = internal::ReadBal(path);
  std::vector<int> file_order(49);
  for (int i = 0; i < 49; ++i) file_order[bal.path_order[i]] = i;
  Trajectory in_file_order(49);
  for (int i = 0; i < 49; ++i) in_file_order[i] = t[file_order[i]];
  EXPECT_GT(PathLength(in_file_order), 2 * length);
  // One read of the file for both: the same points, observations and cameras.
  test::ExpectSameMapWithPoses(ReadMapWithPoses(path), ReadMapPoints(path), t);
}

TEST(RealData, BalDubrovnikSubset) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string path = Join(data, "bal/dubrovnik-3-7-pre.txt");
  EXPECT_EQ(DetectPointFormat(path), PointFormat::kBal);
  CheckBalReprojection(path, 3, 7, 19, 15.0, 50.0);
}

TEST(RealData, KittiTrajectories) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string gt = Join(data, "evo_trajectories/KITTI_00_gt.txt");
  EXPECT_EQ(DetectTrajectoryFormat(gt), TrajectoryFormat::kKitti);
  const Trajectory t = ReadTrajectory(gt);
  EXPECT_EQ(t.size(), 4541u);
  const double length = PathLength(t);
  EXPECT_GT(length, 3600.0);  // "about 3.7 km"
  EXPECT_LT(length, 3800.0);
  // The world is frame 0's camera.
  EXPECT_LT(t[0].position.norm(), 1e-9);
  EXPECT_LT(t[0].orientation.angularDistance(Eigen::Quaterniond::Identity()), 1e-6);
  EXPECT_EQ(ReadTrajectory(Join(data, "evo_trajectories/KITTI_00_ORB.txt")).size(), 4541u);
  // One number per line is not a trajectory.
  EXPECT_THROW(ReadTrajectory(Join(data, "evo_trajectories/KITTI_00_gt_times.txt")), InputError);
}

TEST(RealData, TumTrajectoriesWithComments) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::pair<const char*, std::size_t> files[] = {{"freiburg1_xyz-groundtruth.txt", 3000},
                                                       {"freiburg1_xyz-ORB_kf_mono.txt", 32},
                                                       {"fr2_desk_groundtruth.txt", 20957},
                                                       {"fr2_desk_ORB_kf_mono.txt", 157}};
  for (const auto& [name, count] : files) {
    const std::string path = Join(data, std::string("evo_trajectories/") + name);
    EXPECT_EQ(DetectTrajectoryFormat(path), TrajectoryFormat::kTum) << name;
    const Trajectory t = ReadTrajectory(path);
    EXPECT_EQ(t.size(), count) << name;
    // fr2_desk's ground truth repeats one time stamp, so non-decreasing.
    for (std::size_t i = 1; i < t.size(); ++i)
      ASSERT_GE(t[i].timestamp, t[i - 1].timestamp) << name << " " << i;
  }
  // fr1/xyz: the first ground-truth line after the three comment lines.
  const Trajectory t = ReadTrajectory(Join(data, "evo_trajectories/freiburg1_xyz-groundtruth.txt"));
  std::ifstream in(Join(data, "evo_trajectories/freiburg1_xyz-groundtruth.txt"));
  std::string line;
  for (int i = 0; i < 4; ++i) std::getline(in, line);
  std::istringstream first(line);
  double ts, x, y, z;
  first >> ts >> x >> y >> z;
  EXPECT_EQ(t[0].timestamp, ts);
  EXPECT_EQ(t[0].position, Vec3(x, y, z));
}

TEST(RealData, OctomapScanAsXyz) {
  NAVSPACE_REQUIRE_SHARED_DATA(data);
  const std::string path = Join(data, "octomap_samples/scan.dat");
  EXPECT_EQ(DetectPointFormat(path), PointFormat::kXyz);
  const MapPoints m = ReadMapPoints(path);
  EXPECT_EQ(m.points.size(), 88206u);
  EXPECT_EQ(m.points[0], Vec3(-0.0434742, -4.82982, 0.499645));
}

}  // namespace
}  // namespace navspace
