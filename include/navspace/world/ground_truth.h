#pragma once
/// @file
/// Exact free space of a test world, for evaluation: a floor plan extruded between floor and
/// ceiling, and the walls the paper's boundary error is measured against.
///
/// Frame and units: the world frame, z up, metres (map units of the synthetic worlds).
///
/// Free space F = { p : p.xy in P, floor_z <= p.z <= CeilingAt(p.xy) }, with the floor plan
/// P = (union of `outer_boundaries`) minus (union of `obstacles`). Every polygon is simple; the
/// obstacles lie inside an outer boundary and do not overlap each other. CeilingAt is
/// `ceiling_z`, or a ceiling zone's higher ceiling over that zone (a hall higher than its
/// corridors): F is the prism of P from floor to ceiling_z joined with one prism per zone. The
/// boundary of F is made of the floor, the ceilings, the vertical walls over the polygon edges
/// and, where a zone's edge lies inside P, the vertical step from ceiling_z up to the zone's
/// ceiling.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "navspace/core/types.h"

namespace navspace {

using Vec2 = Eigen::Vector2d;

/// A simple polygon in the x-y plane, vertices in order (either orientation), not repeated at the
/// end. (std::vector of Vector2d is safe: C++17 aligned new.)
using Polygon2 = std::vector<Vec2>;

/// A vertical wall between floor and ceiling over the segment a -> b of the floor plan.
/// Convention: the free space lies to the LEFT of a -> b (seen from above, z up), so the unit
/// normal into the free space is (-(b-a).y, (b-a).x) / |b - a|.
struct WallSegment {
  Vec2 a = Vec2::Zero();
  Vec2 b = Vec2::Zero();
  /// Evaluation area label, 1-based (the paper's areas 1-8: 1-4 outer walls, 5-8 inner walls).
  int area = 0;
  /// True for a wall of an outer boundary, false for a wall of an obstacle block.
  bool outer = false;
  /// Depth of the wall's evaluation area into the free space, metres (> 0): the area is the band
  /// {a + t (b - a)/|b - a| + s n : 0 <= t <= |b - a|, 0 <= s <= band_depth}. In the built-in
  /// worlds, half the corridor width (wall to corridor centreline).
  double band_depth = 0.0;

  double Length() const { return (b - a).norm(); }
  Vec2 Direction() const { return (b - a).normalized(); }
  /// Unit normal pointing into the free space.
  Vec2 InwardNormal() const {
    const Vec2 d = Direction();
    return Vec2(-d.y(), d.x());
  }
};

/// A part of the floor plan with a higher ceiling: over the convex polygon `area` (inside the
/// floor plan), free space reaches up to `ceiling_z`.
struct CeilingZone {
  Polygon2 area;
  double ceiling_z = 0.0;
};

/// Exact ground truth of a world. Value type; all queries are const and thread-safe.
/// Invariants (checked by Validate): map_from_world rigid (a rotation and a finite translation),
/// ceiling_z > floor_z, every zone convex, inside the floor plan
/// and with a finite ceiling above ceiling_z, every polygon has >= 3 finite vertices
/// and non-zero area, every wall has positive length, area >= 1, band_depth > 0, and free space
/// just to the left of its midpoint. `walls` is what the boundary metric measures against; the
/// geometric queries use the polygons (in the built-in worlds there is one wall per polygon edge).
struct GroundTruth {
  /// World name, e.g. "square_loop".
  std::string name;
  std::vector<Polygon2> outer_boundaries;
  /// Solid blocks inside the outer boundaries (not free).
  std::vector<Polygon2> obstacles;
  std::vector<WallSegment> walls;
  double floor_z = 0.0;
  double ceiling_z = 0.0;
  /// Higher ceilings over parts of the floor plan; they do not overlap each other.
  std::vector<CeilingZone> ceiling_zones;
  /// Where the map lies: x_map = map_from_world * x_world, a rigid motion. Identity for the
  /// built-in worlds as built; `navspace demo-data --map-frame y-down` writes the world turned as
  /// a visual SLAM system gives it (y down) and records the turn here, so evaluation compares a
  /// map in its own frame with the truth in the world's.
  Eigen::Isometry3d map_from_world = Eigen::Isometry3d::Identity();
  /// Bounding box of the free space: outer boundaries x [floor_z, highest ceiling]. Set by
  /// UpdateBounds.
  Eigen::AlignedBox3d bounds;

  /// The ceiling over q: a zone's where q lies in one, else ceiling_z.
  double CeilingAt(const Vec2& q) const;
  /// True iff p lies in F (points exactly on the boundary may go either way).
  bool IsFree(const Vec3& p) const;
  /// True iff q lies in the floor plan P (ignores z).
  bool IsFree2D(const Vec2& q) const;
  /// Unsigned distance from p to the nearest boundary surface of F (wall, floor or ceiling).
  /// Inside F this is the clearance; outside it is the distance to F.
  double DistanceToWalls(const Vec3& p) const;
  /// +DistanceToWalls inside F, -DistanceToWalls outside.
  double SignedDistance(const Vec3& p) const;
  /// 0 inside F, the Euclidean distance to F outside.
  double DistanceToFreeSpace(const Vec3& p) const;
  /// Distance in the x-y plane from q to the nearest polygon edge.
  double DistanceToEdges2D(const Vec2& q) const;
  /// Exact volume of F: area(P) * (ceiling_z - floor_z) plus each zone's area times its extra
  /// height.
  double FreeVolume() const;
  /// Recomputes `bounds` from the outer boundaries and floor/ceiling.
  void UpdateBounds();
  /// Throws InputError(source_name, 0, reason) if an invariant above does not hold.
  void Validate(const std::string& source_name) const;
};

/// Unsigned area of a simple polygon (shoelace).
double PolygonArea(const Polygon2& polygon);
/// Crossing-number point-in-polygon test (boundary points may go either way).
bool PolygonContains(const Polygon2& polygon, const Vec2& q);

/// Serializes to JSON text, format "navspace.truth/1":
/// { "format", "name", "units": "m", "floor_z", "ceiling_z", "outer_boundaries": [[[x,y],..],..],
///   "obstacles": [...], "walls": [{"a":[x,y], "b":[x,y], "area", "outer", "band_depth"}],
///   "ceiling_zones": [{"area": [[x,y],..], "ceiling_z"}] (written only where there are zones),
///   "map_from_world": {"rotation": [[..],[..],[..]], "translation": [x,y,z]} (written only where
///   it is not the identity) }.
/// Numbers are written with full double precision, so a round trip is exact.
std::string GroundTruthToJson(const GroundTruth& truth);

/// Parses what GroundTruthToJson writes. Throws InputError naming `source_name` (usually the file
/// name), the field and the rule on malformed JSON, a wrong format tag, missing or mistyped
/// fields, non-finite numbers or a violated invariant. `bounds` is recomputed, not read.
GroundTruth GroundTruthFromJson(const std::string& text, const std::string& source_name);

}  // namespace navspace
