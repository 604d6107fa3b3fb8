#include "navspace/world/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "navspace/core/error.h"

namespace navspace {
namespace {

double SegmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (q - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - q).norm();
}

double PolygonEdgeDistance(const Polygon2& polygon, const Vec2& q) {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    best = std::min(best, SegmentDistance(q, polygon[i], polygon[(i + 1) % n]));
  }
  return best;
}

bool AllFinite(const Polygon2& polygon) {
  for (const Vec2& v : polygon) {
    if (!v.allFinite()) return false;
  }
  return true;
}

}  // namespace

double PolygonArea(const Polygon2& polygon) {
  double twice = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % n];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return std::abs(twice) / 2.0;
}

bool PolygonContains(const Polygon2& polygon, const Vec2& q) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& pi = polygon[i];
    const Vec2& pj = polygon[j];
    if ((pi.y() > q.y()) != (pj.y() > q.y())) {
      const double x = pj.x() + (q.y() - pj.y()) * (pi.x() - pj.x()) / (pi.y() - pj.y());
      if (q.x() < x) inside = !inside;
    }
  }
  return inside;
}

bool GroundTruth::IsFree2D(const Vec2& q) const {
  bool in_outer = false;
  for (const Polygon2& poly : outer_boundaries) {
    if (PolygonContains(poly, q)) {
      in_outer = true;
      break;
    }
  }
  if (!in_outer) return false;
  for (const Polygon2& poly : obstacles) {
    if (PolygonContains(poly, q)) return false;
  }
  return true;
}

bool GroundTruth::IsFree(const Vec3& p) const {
  return p.z() >= floor_z && p.z() <= ceiling_z && IsFree2D(p.head<2>());
}

double GroundTruth::DistanceToEdges2D(const Vec2& q) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon2& poly : outer_boundaries) best = std::min(best, PolygonEdgeDistance(poly, q));
  for (const Polygon2& poly : obstacles) best = std::min(best, PolygonEdgeDistance(poly, q));
  return best;
}

double GroundTruth::DistanceToWalls(const Vec3& p) const {
  const Vec2 q = p.head<2>();
  const double edge = DistanceToEdges2D(q);
  // Walls: rectangles edge x [floor_z, ceiling_z].
  const double dz_out = std::max({0.0, floor_z - p.z(), p.z() - ceiling_z});
  const double to_walls = std::hypot(edge, dz_out);
  // Floor and ceiling: the floor plan P at z = floor_z and z = ceiling_z. Outside P the nearest
  // point of P lies on its boundary, at distance `edge`.
  const bool in_plan = IsFree2D(q);
  const double plan = in_plan ? 0.0 : edge;
  const double to_floor = std::hypot(plan, p.z() - floor_z);
  const double to_ceiling = std::hypot(plan, p.z() - ceiling_z);
  return std::min({to_walls, to_floor, to_ceiling});
}

double GroundTruth::SignedDistance(const Vec3& p) const {
  const double d = DistanceToWalls(p);
  return IsFree(p) ? d : -d;
}

double GroundTruth::DistanceToFreeSpace(const Vec3& p) const {
  return IsFree(p) ? 0.0 : DistanceToWalls(p);
}

double GroundTruth::FreeVolume() const {
  double area = 0.0;
  for (const Polygon2& poly : outer_boundaries) area += PolygonArea(poly);
  for (const Polygon2& poly : obstacles) area -= PolygonArea(poly);
  return area * (ceiling_z - floor_z);
}

void GroundTruth::UpdateBounds() {
  bounds.setEmpty();
  for (const Polygon2& poly : outer_boundaries) {
    for (const Vec2& v : poly) {
      bounds.extend(Vec3(v.x(), v.y(), floor_z));
      bounds.extend(Vec3(v.x(), v.y(), ceiling_z));
    }
  }
}

void GroundTruth::Validate(const std::string& source_name) const {
  auto fail = [&](const std::string& reason) { throw InputError(source_name, 0, reason); };
  if (!std::isfinite(floor_z) || !std::isfinite(ceiling_z) || !(ceiling_z > floor_z)) {
    fail("ceiling_z = " + std::to_string(ceiling_z) + ", floor_z = " + std::to_string(floor_z) +
         ": both must be finite and ceiling_z > floor_z");
  }
  if (outer_boundaries.empty()) fail("outer_boundaries is empty: need at least one polygon");
  auto check_polygons = [&](const std::vector<Polygon2>& polys, const std::string& field) {
    for (size_t i = 0; i < polys.size(); ++i) {
      const std::string where = field + "[" + std::to_string(i) + "]";
      if (polys[i].size() < 3) {
        fail(where + " has " + std::to_string(polys[i].size()) + " vertices: need at least 3");
      }
      if (!AllFinite(polys[i])) fail(where + " has a non-finite vertex");
      if (!(PolygonArea(polys[i]) > 0.0)) fail(where + " has zero area");
    }
  };
  check_polygons(outer_boundaries, "outer_boundaries");
  check_polygons(obstacles, "obstacles");
  if (walls.empty()) fail("walls is empty: the boundary metric needs at least one wall");
  for (size_t i = 0; i < walls.size(); ++i) {
    const WallSegment& w = walls[i];
    const std::string where = "walls[" + std::to_string(i) + "]";
    if (!w.a.allFinite() || !w.b.allFinite()) fail(where + " has a non-finite end point");
    if (!(w.Length() > 0.0)) fail(where + " has zero length");
    if (w.area < 1) fail(where + ".area = " + std::to_string(w.area) + ": must be >= 1");
    if (!(w.band_depth > 0.0) || !std::isfinite(w.band_depth)) {
      fail(where + ".band_depth = " + std::to_string(w.band_depth) + ": must be > 0");
    }
    const double probe = std::min(1e-3, 1e-3 * w.Length());
    const Vec2 mid = 0.5 * (w.a + w.b);
    if (!IsFree2D(mid + probe * w.InwardNormal())) {
      fail(where +
           ": no free space to the left of a -> b (walls must have the free space on "
           "their left)");
    }
  }
}

}  // namespace navspace
