#pragma once
// The built-in world's certified map, built once per test program.

#include <utility>

#include "navspace/pipeline/build.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::test {

struct BuiltWorld {
  SyntheticWorld world;
  FreeSpaceMap map;
};

/// The square loop (seed 1) under the default policy; `margin` on every region.
inline BuiltWorld BuildSquareLoop(double margin) {
  BuiltWorld b{MakeBuiltInWorld("square_loop", 1), {}};
  BuildOptions o;
  o.inflation.margin = margin;
  b.map = BuildFreeSpace(b.world.map, b.world.trajectory, o);
  return b;
}

inline const BuiltWorld& SquareLoop() {
  static const BuiltWorld b = BuildSquareLoop(0.0);
  return b;
}

/// Built with margin 0.1: a sphere robot of that radius fits.
inline const BuiltWorld& SquareLoopWithMargin() {
  static const BuiltWorld b = BuildSquareLoop(0.1);
  return b;
}

/// The first region's seed and the seed farthest from it: two far-apart points on the loop
/// (the pair `navspace plan` uses by default, up to seeds instead of poses).
inline std::pair<Vec3, Vec3> FarApart(const FreeSpaceMap& map) {
  const Vec3 start = map.regions.front().seed;
  Vec3 goal = start;
  for (const Region& r : map.regions) {
    if ((r.seed - start).norm() > (goal - start).norm()) goal = r.seed;
  }
  return {start, goal};
}

}  // namespace navspace::test
