#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "cli/commands.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/ply.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::cli {
namespace {

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

void RegisterDemoData(CLI::App& app, DemoDataArgs* a) {
  CLI::App* c = app.add_subcommand("demo-data", "write a built-in world as files in the formats "
                                                "navspace reads, with its ground truth");
  c->add_option("--out", a->out, "output folder")->required();
  c->add_option("--world", a->world, "world name")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed")->capture_default_str();
}

int RunDemoData(const DemoDataArgs& a) {
  const SyntheticWorld w = MakeBuiltInWorld(a.world, a.seed);
  std::filesystem::create_directories(a.out);
  const std::filesystem::path out(a.out);

  WritePlyPoints((out / "points.ply").string(), w.map.points);
  std::ostringstream xyz, tum, kitti, orb;
  xyz << "# navspace built-in world '" << a.world << "' seed " << a.seed << ": x y z\n";
  for (const Vec3& p : w.map.points) xyz << Num(p.x()) << " " << Num(p.y()) << " " << Num(p.z()) << "\n";
  tum << "# timestamp tx ty tz qx qy qz qw (T_world_camera)\n";
  for (const Pose& p : w.trajectory) {
    const Eigen::Quaterniond& q = p.orientation;
    tum << Num(p.timestamp) << " " << Num(p.position.x()) << " " << Num(p.position.y()) << " "
        << Num(p.position.z()) << " " << Num(q.x()) << " " << Num(q.y()) << " " << Num(q.z())
        << " " << Num(q.w()) << "\n";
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
  WriteTextFileAtomically((out / "truth.json").string(), GroundTruthToJson(w.truth));
  std::cout << "wrote world '" << a.world << "' (" << w.map.points.size() << " points, "
            << w.trajectory.size() << " poses) to " << out.string()
            << ": points.ply points.xyz MapPointsInKeyFrames.txt trajectory_tum.txt "
               "trajectory_kitti.txt truth.json\n";
  return 0;
}

}  // namespace navspace::cli
