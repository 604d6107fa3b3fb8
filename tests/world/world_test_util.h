#pragma once
// Helpers shared by the synthetic world tests.

#include <algorithm>
#include <vector>

#include "navspace/world/synthetic_world.h"

namespace navspace::test {

inline int Count(const SyntheticWorld& w, PointKind kind) {
  return static_cast<int>(std::count(w.point_kind.begin(), w.point_kind.end(), kind));
}

/// Wall-local coordinate t (from a, along a -> b) and signed offset s (into the free space).
inline void WallCoordinates(const WallSegment& w, const Vec3& p, double* t, double* s) {
  const Vec2 q = p.head<2>() - w.a;
  *t = q.dot(w.Direction());
  *s = q.dot(w.InwardNormal());
}

inline bool InAnyPatch(const std::vector<WallPatch>& patches, int wall, double t, double z) {
  for (const WallPatch& p : patches)
    if (p.wall == wall && t >= p.t0 && t <= p.t1 && z >= p.z0 && z <= p.z1) return true;
  return false;
}

inline double DistanceToNearestTurn(const SyntheticWorld& w, const Vec2& q) {
  double d = 1e9;
  for (const Vec2& t : w.turns) d = std::min(d, (q - t).norm());
  return d;
}

/// Distance from p to the polyline of the trajectory's positions.
inline double PathDistance(const Trajectory& traj, const Vec3& p) {
  double best = 1e9;
  for (size_t k = 0; k + 1 < traj.size(); ++k) {
    const Vec3 a = traj[k].position, ab = traj[k + 1].position - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace navspace::test
