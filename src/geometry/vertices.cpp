// The only translation unit that instantiates CGAL's convex hull.
#include "navspace/geometry/vertices.h"

#include "navspace/core/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Convex_hull_3/internal/Indexed_triangle_set.h>
#include <CGAL/Convex_hull_traits_3.h>
#include <CGAL/convex_hull_3.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace navspace {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;

// Intersection of three face planes (unit normals), or false if they are (nearly) parallel:
// Cramer's rule, x = (b_i n_j x n_k + b_j n_k x n_i + b_k n_i x n_j) / (n_i . n_j x n_k).
bool IntersectPlanes(const Polytope& P, int i, int j, int k, Vec3* x) {
  const Vec3 ni = P.A().row(i).transpose(), nj = P.A().row(j).transpose(),
             nk = P.A().row(k).transpose();
  const Vec3 jk = nj.cross(nk), ki = nk.cross(ni), ij = ni.cross(nj);
  const double det = ni.dot(jk);
  if (!(std::abs(det) >= 1e-12)) return false;
  *x = (P.b()(i) * jk + P.b()(j) * ki + P.b()(k) * ij) / det;
  return x->allFinite();
}

// Index of `p` among `points` within `tol` (linear scan: polytopes have tens of vertices), the
// first such. The squared distance, against tol^2 with a relative allowance, passes every point
// the norm would, so the norm decides as before, only for the few that pass.
int FindOrAdd(Points* points, const Vec3& p, double tol) {
  const double loose = tol * tol * (1.0 + 1e-6);
  for (size_t i = 0; i < points->size(); ++i) {
    const Vec3 d = (*points)[i] - p;
    if (d.squaredNorm() <= loose && d.norm() <= tol) return static_cast<int>(i);
  }
  points->push_back(p);
  return static_cast<int>(points->size()) - 1;
}

}  // namespace

PolytopeMesh ComputePolytopeMesh(const Polytope& P, const Vec3& interior, double merge_tolerance) {
  const int m = P.num_faces();
  const double slack = -P.SignedViolation(interior);
  if (!(slack > 0.0)) {
    throw InputError("ComputePolytopeMesh: interior point is not strictly inside (slack " +
                     std::to_string(slack) + ")");
  }
  std::vector<Point3> dual(m);
  // The face of each dual point, by its coordinates, the first face where two coincide (what a
  // map's emplace kept): sorted, then found by binary search.
  std::vector<std::pair<std::array<double, 3>, int>> face_of_dual(m);
  for (int i = 0; i < m; ++i) {
    const Vec3 a = P.A().row(i).transpose();
    const Vec3 y = a / (P.b()(i) - a.dot(interior));
    dual[i] = Point3(y.x(), y.y(), y.z());
    face_of_dual[i] = {{y.x(), y.y(), y.z()}, i};
  }
  std::sort(face_of_dual.begin(), face_of_dual.end());
  auto dual_of = [&](int i) { return Vec3(dual[i].x(), dual[i].y(), dual[i].z()); };
  // The hull as an indexed triangle set (outward, counterclockwise): lighter than a halfedge
  // mesh, and all the walk below needs. CGAL 5.5's public overload for it runs quickhull with
  // the kernel's own traits, whose inexact plane constructions left degenerate facets where
  // faces nearly coincide; the traits with exact plane predicates, the mesh overload's default,
  // go in here through the same adaptor.
  std::vector<Point3> hull_points;
  std::vector<std::array<std::size_t, 3>> hull_triangles;
  {
    CGAL::Convex_hull_3::internal::Indexed_triangle_set<std::vector<Point3>,
                                                        std::vector<std::array<std::size_t, 3>>>
        its(hull_points, hull_triangles);
    CGAL::convex_hull_3(dual.begin(), dual.end(), its, CGAL::Convex_hull_traits_3<Kernel>());
  }
  // A closed triangulated hull has 2V - 4 facets. Anything else is the flat hull of normals in
  // one plane, which CGAL 5.5 writes as a polygon fan whose last index is one past its points:
  // read none of it.
  bool closed = hull_points.size() >= 4 && hull_triangles.size() == 2 * hull_points.size() - 4;
  for (const auto& t : hull_triangles) {
    for (const std::size_t v : t) closed = closed && v < hull_points.size();
  }
  if (!closed) {
    throw InputError("ComputePolytopeMesh: polytope is unbounded (dual hull is flat)");
  }
  // Bounded iff the face normals positively span space: the origin strictly inside the dual
  // hull, on the same side of every facet as the dual points' centroid (exact predicates).
  {
    double cx = 0, cy = 0, cz = 0;
    for (const Point3& p : dual) {
      cx += p.x();
      cy += p.y();
      cz += p.z();
    }
    const Point3 centroid(cx / m, cy / m, cz / m);
    const Point3 origin(0.0, 0.0, 0.0);
    for (const auto& t : hull_triangles) {
      const Point3 &q0 = hull_points[t[0]], &q1 = hull_points[t[1]], &q2 = hull_points[t[2]];
      const CGAL::Orientation o = CGAL::orientation(q0, q1, q2, origin);
      if (o == CGAL::COPLANAR || o != CGAL::orientation(q0, q1, q2, centroid)) {
        throw InputError(
            "ComputePolytopeMesh: polytope is unbounded (its face normals do "
            "not positively span space)");
      }
    }
  }
  // The polytope face of each hull vertex.
  std::vector<int> face_of_vertex(hull_points.size());
  for (size_t v = 0; v < hull_points.size(); ++v) {
    const Point3& p = hull_points[v];
    const std::array<double, 3> key{p.x(), p.y(), p.z()};
    const auto it = std::lower_bound(face_of_dual.begin(), face_of_dual.end(), key,
                                     [](const std::pair<std::array<double, 3>, int>& e,
                                        const std::array<double, 3>& k) { return e.first < k; });
    if (it == face_of_dual.end() || it->first != key) {
      throw std::logic_error("ComputePolytopeMesh: a hull vertex is no dual point");
    }
    face_of_vertex[v] = it->second;
  }

  PolytopeMesh out;
  // The hull's facets and vertices come in an order that depends on its memory (the same input
  // gave other orders on other threads), so the mesh is made in an order of the input's own:
  // facets by their sorted face triple, polygons by face, each from its lowest vertex. The
  // result is then a function of P and `interior` alone.
  std::vector<std::pair<std::array<int, 3>, int>> facets;  // sorted face triple, facet index
  facets.reserve(hull_triangles.size());
  for (size_t f = 0; f < hull_triangles.size(); ++f) {
    std::array<int, 3> face_ids;
    for (int c = 0; c < 3; ++c) face_ids[c] = face_of_vertex[hull_triangles[f][c]];
    std::sort(face_ids.begin(), face_ids.end());
    facets.emplace_back(face_ids, static_cast<int>(f));
  }
  std::sort(facets.begin(), facets.end());
  // One primal vertex per dual facet: the point where its three faces meet.
  std::vector<int> vertex_of_facet(hull_triangles.size(), -1);
  for (const auto& [face_ids, facet] : facets) {
    Vec3 x;
    if (!IntersectPlanes(P, face_ids[0], face_ids[1], face_ids[2], &x)) {
      // A sliver facet of three nearly parallel planes: fall back to the dual facet's plane,
      // n . y = 1, whose normal n is the vertex relative to the interior point.
      Mat3 Y;
      for (int r = 0; r < 3; ++r) Y.row(r) = dual_of(face_ids[r]).transpose();
      x = interior + Y.fullPivLu().solve(Vec3::Ones());
    }
    vertex_of_facet[facet] = FindOrAdd(&out.vertices, x, merge_tolerance);
  }

  // One primal face polygon per dual vertex: the facets around it, in order (clockwise seen
  // from outside, as CGAL's faces_around_target gave them: facet (v, a, b) is followed by the
  // facet (v, c, a)), from its lowest vertex; the faces in order.
  struct Corner {
    size_t after, before;  // the facet's next and previous vertex after v, counterclockwise
    int facet;
  };
  // The corners of each hull vertex, contiguous: those of v at [first[v], first[v + 1]), in
  // facet order.
  const size_t nv = hull_points.size();
  std::vector<size_t> first(nv + 1, 0);
  for (const auto& t : hull_triangles) {
    for (int c = 0; c < 3; ++c) ++first[t[c] + 1];
  }
  for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<Corner> corners(first[nv]);
  {
    std::vector<size_t> fill(first.begin(), first.end() - 1);
    for (size_t f = 0; f < hull_triangles.size(); ++f) {
      const auto& t = hull_triangles[f];
      for (int c = 0; c < 3; ++c) {
        corners[fill[t[c]]++] = {t[(c + 1) % 3], t[(c + 2) % 3], static_cast<int>(f)};
      }
    }
  }
  std::vector<std::pair<int, size_t>> by_face;
  by_face.reserve(nv);
  for (size_t v = 0; v < nv; ++v) by_face.emplace_back(face_of_vertex[v], v);
  std::sort(by_face.begin(), by_face.end());
  std::vector<int> polygon;
  for (const auto& [face, v] : by_face) {
    const Corner* ring = corners.data() + first[v];
    const size_t degree = first[v + 1] - first[v];
    polygon.clear();
    size_t at = 0;
    for (size_t step = 0; step < degree; ++step) {
      const int id = vertex_of_facet[ring[at].facet];
      if (polygon.empty() || (polygon.back() != id && polygon.front() != id)) polygon.push_back(id);
      // The facet after this one around v shares its edge (v, after).
      size_t next = degree;
      for (size_t r = 0; r < degree; ++r) {
        if (ring[r].before == ring[at].after) next = r;
      }
      if (next == degree) break;  // not a closed fan: cannot happen on a closed hull
      at = next;
    }
    if (polygon.size() < 3) continue;
    std::rotate(polygon.begin(), std::min_element(polygon.begin(), polygon.end()), polygon.end());
    const Vec3 normal = P.A().row(face).transpose();
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      std::array<int, 3> tri{polygon[0], polygon[k], polygon[k + 1]};
      const Vec3& a = out.vertices[tri[0]];
      const Vec3& b = out.vertices[tri[1]];
      const Vec3& c = out.vertices[tri[2]];
      if ((b - a).cross(c - a).dot(normal) < 0.0) std::swap(tri[1], tri[2]);
      out.triangles.push_back(tri);
      out.triangle_face.push_back(face);
    }
  }
  // Volume by the divergence theorem about the interior point.
  for (const auto& tri : out.triangles) {
    const Vec3 a = out.vertices[tri[0]] - interior;
    const Vec3 b = out.vertices[tri[1]] - interior;
    const Vec3 c = out.vertices[tri[2]] - interior;
    out.volume += a.dot(b.cross(c)) / 6.0;
  }
  return out;
}

Points EnumerateVerticesBruteForce(const Polytope& P, double tol) {
  Points out;
  const int m = P.num_faces();
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      for (int k = j + 1; k < m; ++k) {
        Vec3 x;
        if (!IntersectPlanes(P, i, j, k, &x)) continue;
        if (P.SignedViolation(x) > tol) continue;
        FindOrAdd(&out, x, tol);
      }
    }
  }
  return out;
}

}  // namespace navspace
