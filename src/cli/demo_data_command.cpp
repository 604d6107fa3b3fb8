#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "cli/commands.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/pcd.h"
#include "navspace/io/ply.h"
#include "navspace/structure/body_frame.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::cli {
namespace {

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Focal length and image size of the virtual camera written with the COLMAP and BAL files.
constexpr double kFocal = 500.0;
constexpr int kWidth = 640, kHeight = 480;

// World-to-camera rotation and translation of a pose (camera axes: x right, y down, z forward).
void WorldToCamera(const Pose& pose, Mat3* R, Vec3* t) {
  *R = pose.orientation.toRotationMatrix().transpose();
  *t = -(*R) * pose.position;
}

// COLMAP text model: cameras.txt (one PINHOLE camera), images.txt (world-to-camera pose, then
// the 2-D observations), points3D.txt (with tracks).
void WriteColmap(const SyntheticWorld& w, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> seen(w.trajectory.size());
  std::vector<std::vector<std::pair<int, int>>> track(w.map.points.size());
  for (const Observation& o : w.map.observations) {
    Mat3 R;
    Vec3 t;
    WorldToCamera(w.trajectory[o.pose], &R, &t);
    const Vec3 p = R * w.map.points[o.point] + t;
    const Eigen::Vector2d px(kFocal * p.x() / p.z() + kWidth / 2.0,
                             kFocal * p.y() / p.z() + kHeight / 2.0);
    track[o.point].emplace_back(o.pose + 1, static_cast<int>(seen[o.pose].size()));
    seen[o.pose].emplace_back(o.point + 1, px);
  }
  std::ostringstream cameras, images, points;
  cameras << "# CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]\n1 PINHOLE " << kWidth << " " << kHeight
          << " " << kFocal << " " << kFocal << " " << kWidth / 2.0 << " " << kHeight / 2.0 << "\n";
  images << "# IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME\n# POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (size_t i = 0; i < w.trajectory.size(); ++i) {
    Mat3 R;
    Vec3 t;
    WorldToCamera(w.trajectory[i], &R, &t);
    const Eigen::Quaterniond q(R);
    images << i + 1 << " " << Num(q.w()) << " " << Num(q.x()) << " " << Num(q.y()) << " "
           << Num(q.z()) << " " << Num(t.x()) << " " << Num(t.y()) << " " << Num(t.z())
           << " 1 frame" << i << ".png\n";
    for (size_t k = 0; k < seen[i].size(); ++k) {
      images << (k ? " " : "") << Num(seen[i][k].second.x()) << " " << Num(seen[i][k].second.y())
             << " " << seen[i][k].first;
    }
    images << "\n";
  }
  points << "# POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (track[i].empty()) continue;  // COLMAP keeps only triangulated, observed points
    const Vec3& p = w.map.points[i];
    points << i + 1 << " " << Num(p.x()) << " " << Num(p.y()) << " " << Num(p.z())
           << " 128 128 128 1.0";
    for (const auto& [image, idx] : track[i]) points << " " << image << " " << idx;
    points << "\n";
  }
  WriteTextFileAtomically((dir / "cameras.txt").string(), cameras.str());
  WriteTextFileAtomically((dir / "images.txt").string(), images.str());
  WriteTextFileAtomically((dir / "points3D.txt").string(), points.str());
}

// A BAL problem: observations (pixels, origin at the image centre, +y up), cameras (angle-axis,
// translation, f, k1, k2 in BAL's camera frame, which looks down -z), points.
std::string BalProblem(const SyntheticWorld& w) {
  std::ostringstream out;
  std::vector<Observation> obs;
  std::vector<char> observed(w.map.points.size(), 0);
  for (const Observation& o : w.map.observations) observed[o.point] = 1;
  std::vector<int> index(w.map.points.size(), -1);
  int n_points = 0;
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (observed[i]) index[i] = n_points++;
  }
  const Mat3 flip = Eigen::Vector3d(1, -1, -1).asDiagonal();  // ORB camera axes -> BAL's
  out << w.trajectory.size() << " " << n_points << " " << w.map.observations.size() << "\n";
  for (const Observation& o : w.map.observations) {
    Mat3 R;
    Vec3 t;
    WorldToCamera(w.trajectory[o.pose], &R, &t);
    const Vec3 P = flip * (R * w.map.points[o.point] + t);
    out << o.pose << " " << index[o.point] << " " << Num(-kFocal * P.x() / P.z()) << " "
        << Num(-kFocal * P.y() / P.z()) << "\n";
  }
  for (const Pose& pose : w.trajectory) {
    Mat3 R;
    Vec3 t;
    WorldToCamera(pose, &R, &t);
    const Eigen::AngleAxisd aa(Mat3(flip * R));
    const Vec3 r = aa.angle() * aa.axis();
    const Vec3 tb = flip * t;
    for (int k = 0; k < 3; ++k) out << Num(r(k)) << "\n";
    for (int k = 0; k < 3; ++k) out << Num(tb(k)) << "\n";
    out << kFocal << "\n0\n0\n";
  }
  for (size_t i = 0; i < w.map.points.size(); ++i) {
    if (!observed[i]) continue;
    for (int k = 0; k < 3; ++k) out << Num(w.map.points[i](k)) << "\n";
  }
  return out.str();
}

}  // namespace

int RunDemoData(const DemoDataArgs& a) {
  const BodyFrame frame = ParseBodyFrame(a.body_frame);
  if (frame == BodyFrame::kAuto)
    throw OptionError("body_frame", a.body_frame, "one of: camera, robot");
  if (a.map_frame != "z-up" && a.map_frame != "y-down")
    throw OptionError("map_frame", a.map_frame, "one of: z-up, y-down");
  SyntheticWorld w = MakeBuiltInWorld(a.world, a.seed);
  if (a.map_frame == "y-down") w = InMapFrame(std::move(w), YDownMapFrame(w));
  const Trajectory written = FromCameraFrame(w.trajectory, frame);  // TUM and KITTI files
  std::filesystem::create_directories(a.out);
  const std::filesystem::path out(a.out);

  WritePlyPoints((out / "points.ply").string(), w.map.points);
  WritePcdPoints((out / "points.pcd").string(), w.map.points);
  std::ostringstream xyz, tum, kitti, orb;
  xyz << "# navspace built-in world '" << a.world << "' seed " << a.seed << ", map frame "
      << a.map_frame << ": x y z\n";
  for (const Vec3& p : w.map.points)
    xyz << Num(p.x()) << " " << Num(p.y()) << " " << Num(p.z()) << "\n";
  tum << "# timestamp tx ty tz qx qy qz qw (T_world_"
      << (frame == BodyFrame::kRobot ? "robot: x forward, y left, z up"
                                     : "camera: x right, y down, z forward")
      << ")\n";
  for (const Pose& p : written) {
    const Eigen::Quaterniond& q = p.orientation;
    tum << Num(p.timestamp) << " " << Num(p.position.x()) << " " << Num(p.position.y()) << " "
        << Num(p.position.z()) << " " << Num(q.x()) << " " << Num(q.y()) << " " << Num(q.z()) << " "
        << Num(q.w()) << "\n";
    const Mat3 R = q.toRotationMatrix();
    for (int r = 0; r < 3; ++r) {
      kitti << Num(R(r, 0)) << " " << Num(R(r, 1)) << " " << Num(R(r, 2)) << " "
            << Num(p.position(r)) << (r < 2 ? " " : "\n");
    }
  }
  // ORB-SLAM style dump: per keyframe, its time stamp then the points it observes.
  std::map<int, std::vector<int>> seen;
  for (const Observation& o : w.map.observations) seen[o.pose].push_back(o.point);
  for (const auto& [pose, pts] : seen) {
    orb << Num(w.trajectory[pose].timestamp);
    for (int i : pts) {
      const Vec3& p = w.map.points[i];
      orb << " " << Num(p.x()) << " " << Num(p.y()) << " " << Num(p.z());
    }
    orb << "\n";
  }
  WriteTextFileAtomically((out / "points.xyz").string(), xyz.str());
  WriteTextFileAtomically((out / "trajectory_tum.txt").string(), tum.str());
  WriteTextFileAtomically((out / "trajectory_kitti.txt").string(), kitti.str());
  WriteTextFileAtomically((out / "MapPointsInKeyFrames.txt").string(), orb.str());
  WriteColmap(w, out / "colmap");
  WriteTextFileAtomically((out / "problem-bal.txt").string(), BalProblem(w));
  WriteTextFileAtomically((out / "truth.json").string(), GroundTruthToJson(w.truth));
  std::cout << "wrote world '" << a.world << "' (" << w.map.points.size() << " points, "
            << w.trajectory.size() << " poses) to " << out.string()
            << ": points.ply points.pcd points.xyz MapPointsInKeyFrames.txt trajectory_tum.txt "
               "trajectory_kitti.txt colmap/{cameras,images,points3D}.txt problem-bal.txt "
               "truth.json\n";
  return 0;
}

}  // namespace navspace::cli
