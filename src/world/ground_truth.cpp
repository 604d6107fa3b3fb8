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

double GroundTruth::CeilingAt(const Vec2& q) const {
  for (const CeilingZone& z : ceiling_zones) {
    if (PolygonContains(z.area, q)) return z.ceiling_z;
  }
  return ceiling_z;
}

bool GroundTruth::IsFree(const Vec3& p) const {
  const Vec2 q = p.head<2>();
  return p.z() >= floor_z && IsFree2D(q) && p.z() <= CeilingAt(q);
}

double GroundTruth::DistanceToEdges2D(const Vec2& q) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon2& poly : outer_boundaries) best = std::min(best, PolygonEdgeDistance(poly, q));
  for (const Polygon2& poly : obstacles) best = std::min(best, PolygonEdgeDistance(poly, q));
  return best;
}

namespace {

// Distance from p to the prism of the floor plan (or its boundary, from inside) between floor
// and ceiling: walls over the polygon edges, floor and ceiling over the plan.
double DistanceToPrism(const GroundTruth& t, const Vec3& p, double ceiling) {
  const Vec2 q = p.head<2>();
  const double edge = t.DistanceToEdges2D(q);
  // Walls: rectangles edge x [floor_z, ceiling].
  const double dz_out = std::max({0.0, t.floor_z - p.z(), p.z() - ceiling});
  const double to_walls = std::hypot(edge, dz_out);
  // Floor and ceiling: the floor plan P at z = floor_z and z = ceiling. Outside P the nearest
  // point of P lies on its boundary, at distance `edge`.
  const double plan = t.IsFree2D(q) ? 0.0 : edge;
  const double to_floor = std::hypot(plan, p.z() - t.floor_z);
  const double to_ceiling = std::hypot(plan, p.z() - ceiling);
  return std::min({to_walls, to_floor, to_ceiling});
}

}  // namespace

double GroundTruth::DistanceToWalls(const Vec3& p) const {
  const double base = DistanceToPrism(*this, p, ceiling_z);
  if (ceiling_zones.empty()) return base;
  const Vec2 q = p.head<2>();
  if (!IsFree(p)) {
    // Outside F (so outside the base prism too): the distance to the nearest of the prisms F is
    // the union of.
    double best = base;
    for (const CeilingZone& z : ceiling_zones) {
      const double d2 = PolygonContains(z.area, q) ? 0.0 : PolygonEdgeDistance(z.area, q);
      const double dz = std::max({0.0, floor_z - p.z(), p.z() - z.ceiling_z});
      best = std::min(best, std::hypot(d2, dz));
    }
    return best;
  }
  for (const CeilingZone& z : ceiling_zones) {
    if (!PolygonContains(z.area, q)) continue;
    // Inside a zone: walls, floor, the zone's ceiling, and the step down to ceiling_z beyond
    // the zone's edges (edges on walls are no nearer than the walls themselves).
    const double step =
        std::hypot(PolygonEdgeDistance(z.area, q), std::max(0.0, ceiling_z - p.z()));
    return std::min({DistanceToEdges2D(q), p.z() - floor_z, z.ceiling_z - p.z(), step});
  }
  return base;  // under ceiling_z, outside every zone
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
  double volume = area * (ceiling_z - floor_z);
  for (const CeilingZone& z : ceiling_zones)
    volume += PolygonArea(z.area) * (z.ceiling_z - ceiling_z);
  return volume;
}

void GroundTruth::UpdateBounds() {
  bounds.setEmpty();
  for (const Polygon2& poly : outer_boundaries) {
    for (const Vec2& v : poly) {
      bounds.extend(Vec3(v.x(), v.y(), floor_z));
      bounds.extend(Vec3(v.x(), v.y(), ceiling_z));
    }
  }
  for (const CeilingZone& z : ceiling_zones) {
    for (const Vec2& v : z.area) bounds.extend(Vec3(v.x(), v.y(), z.ceiling_z));
  }
}

void GroundTruth::Validate(const std::string& source_name) const {
  auto fail = [&](const std::string& reason) { throw InputError(source_name, 0, reason); };
  if (!std::isfinite(floor_z) || !std::isfinite(ceiling_z) || !(ceiling_z > floor_z)) {
    fail("ceiling_z = " + std::to_string(ceiling_z) + ", floor_z = " + std::to_string(floor_z) +
         ": both must be finite and ceiling_z > floor_z");
  }
  {
    const Mat3 R = map_from_world.linear();
    const Vec3 t = map_from_world.translation();
    if (!R.allFinite() || !t.allFinite() || (R.transpose() * R - Mat3::Identity()).norm() > 1e-9 ||
        !(R.determinant() > 0.0)) {
      fail(
          "map_from_world must be a rotation (orthonormal, determinant +1) and a finite "
          "translation");
    }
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
  for (size_t i = 0; i < ceiling_zones.size(); ++i) {
    const CeilingZone& z = ceiling_zones[i];
    const std::string where = "ceiling_zones[" + std::to_string(i) + "]";
    check_polygons({z.area}, where + ".area");
    if (!std::isfinite(z.ceiling_z) || !(z.ceiling_z > ceiling_z)) {
      fail(where + ".ceiling_z = " + std::to_string(z.ceiling_z) +
           ": must be finite and above ceiling_z");
    }
    Vec2 centre = Vec2::Zero();
    for (const Vec2& v : z.area) centre += v;
    centre /= static_cast<double>(z.area.size());
    const size_t n = z.area.size();
    double sign = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const Vec2 e = z.area[(k + 1) % n] - z.area[k], f = z.area[(k + 2) % n] - z.area[(k + 1) % n];
      const double c = e.x() * f.y() - e.y() * f.x();
      if (sign * c < 0.0) fail(where + ".area is not convex");
      if (c != 0.0) sign = c;
      // Each vertex, nudged towards the centre, in the floor plan.
      if (!IsFree2D(z.area[k] + 1e-6 * (centre - z.area[k])))
        fail(where + ".area leaves the floor plan");
    }
  }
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
