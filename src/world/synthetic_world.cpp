// Registry of the built-in worlds. A new world adds one entry to kWorlds.
#include "navspace/world/synthetic_world.h"

#include <string>

#include "navspace/core/error.h"

namespace navspace {
namespace {

struct BuiltIn {
  const char* name;
  SyntheticWorld (*make)(std::uint64_t seed);
};

SyntheticWorld MakeSquareLoopWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeSquareLoopWorld(options);
}

SyntheticWorld MakeTwoLoopsWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeTwoLoopsWorld(options);
}

SyntheticWorld MakeHighHallWithSeed(std::uint64_t seed) {
  SquareLoopOptions options;
  options.seed = seed;
  return MakeHighHallWorld(options);
}

constexpr BuiltIn kWorlds[] = {
    {"square_loop", &MakeSquareLoopWithSeed},
    {"two_loops", &MakeTwoLoopsWithSeed},
    {"high_hall", &MakeHighHallWithSeed},
};

}  // namespace

const char* ToString(PointKind kind) {
  switch (kind) {
    case PointKind::kSurface:
      return "surface";
    case PointKind::kFarOutlier:
      return "far_outlier";
    case PointKind::kMisleading:
      return "misleading";
  }
  return "unknown";
}

std::vector<std::string> BuiltInWorldNames() {
  std::vector<std::string> names;
  for (const BuiltIn& w : kWorlds) names.emplace_back(w.name);
  return names;
}

SyntheticWorld MakeBuiltInWorld(const std::string& name, std::uint64_t seed) {
  for (const BuiltIn& w : kWorlds) {
    if (name == w.name) return w.make(seed);
  }
  std::string known;
  for (const BuiltIn& w : kWorlds) known += (known.empty() ? "" : ", ") + std::string(w.name);
  throw OptionError("world", name, "one of: " + known);
}

SyntheticWorld InMapFrame(SyntheticWorld world, const Eigen::Isometry3d& map_from_world) {
  const Mat3 R = map_from_world.linear();
  const Vec3 t = map_from_world.translation();
  if (!R.allFinite() || !t.allFinite() || (R.transpose() * R - Mat3::Identity()).norm() > 1e-9 ||
      !(R.determinant() > 0.0)) {
    throw OptionError("map_from_world", "(not rigid)",
                      "a rotation (orthonormal, determinant +1) and a finite translation");
  }
  const Eigen::Quaterniond q(R);
  for (Vec3& p : world.map.points) p = R * p + t;
  for (Vec3& p : world.true_points) p = R * p + t;
  for (Trajectory* traj : {&world.trajectory, &world.true_trajectory}) {
    for (Pose& pose : *traj) {
      pose.position = R * pose.position + t;
      pose.orientation = (q * pose.orientation).normalized();
    }
  }
  world.truth.map_from_world = map_from_world * world.truth.map_from_world;
  return world;
}

Eigen::Isometry3d YDownMapFrame(const SyntheticWorld& world) {
  Mat3 R;
  R << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;   // world z -> map -y
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  if (!world.trajectory.empty()) T.translation() = -(R * world.trajectory.front().position);
  return T;
}

}  // namespace navspace
