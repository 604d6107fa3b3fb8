#pragma once
// A straight corridor along x with noisy points on its walls, floor and ceiling, for tests.
//
//   z ^   ceiling z = 2   . . . . . . . . .
//     |   o----------------------------->  path at y = 0, z = 1, x in [0, L]
//     |   floor z = 0     . . . . . . . . .      walls at y = +-1
//
#include <random>

#include "navspace/core/types.h"
#include "random_draws.h"

namespace navspace::test {

struct CorridorScene {
  Points points;
  Trajectory trajectory;
};

inline CorridorScene MakeCorridor(std::uint64_t seed, int n_points = 3000, double length = 10.0,
                                  double noise = 0.03, const Vec3& offset = Vec3::Zero()) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, noise);
  CorridorScene s;
  for (int i = 0; i < n_points; ++i) {
    const double x = -1.0 + (length + 2.0) * u(rng);
    const int side = static_cast<int>(4 * u(rng));
    Vec3 p;
    switch (side) {
      case 0:
        p = Vec3(x, -1.0, 2.0 * u(rng));
        break;
      case 1:
        p = Vec3(x, 1.0, 2.0 * u(rng));
        break;
      case 2:
        p = Vec3(x, 2.0 * u(rng) - 1.0, 0.0);
        break;
      default:
        p = Vec3(x, 2.0 * u(rng) - 1.0, 2.0);
        break;
    }
    s.points.push_back(p + test::Draw3(g, rng) + offset);
  }
  for (int i = 0; i <= 100; ++i) {
    Pose pose;
    pose.position = Vec3(length * i / 100.0, 0.0, 1.0) + offset;
    pose.timestamp = i;
    s.trajectory.push_back(pose);
  }
  return s;
}

}  // namespace navspace::test
