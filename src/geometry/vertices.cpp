// The only translation unit that instantiates CGAL's convex hull.
#include "navspace/geometry/vertices.h"

#include "navspace/core/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace navspace {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;

// Intersection of three face planes, or false if they are (nearly) parallel.
bool IntersectPlanes(const Polytope& P, int i, int j, int k, Vec3* x) {
  Mat3 M;
  M.row(0) = P.A().row(i);
  M.row(1) = P.A().row(j);
  M.row(2) = P.A().row(k);
  const Eigen::FullPivLU<Mat3> lu(M);
  if (lu.rank() < 3 || std::abs(M.determinant()) < 1e-12) return false;
  *x = lu.solve(Vec3(P.b()(i), P.b()(j), P.b()(k)));
  return x->allFinite();
}

// Index of `p` among `points` within `tol` (linear scan: polytopes have tens of vertices).
int FindOrAdd(Points* points, const Vec3& p, double tol) {
  for (size_t i = 0; i < points->size(); ++i) {
    if (((*points)[i] - p).norm() <= tol) return static_cast<int>(i);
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
  std::map<std::array<double, 3>, int> face_of_dual;
  for (int i = 0; i < m; ++i) {
    const Vec3 a = P.A().row(i).transpose();
    const Vec3 y = a / (P.b()(i) - a.dot(interior));
    dual[i] = Point3(y.x(), y.y(), y.z());
    face_of_dual.emplace(std::array<double, 3>{y.x(), y.y(), y.z()}, i);
  }
  auto dual_of = [&](int i) { return Vec3(dual[i].x(), dual[i].y(), dual[i].z()); };
  Mesh hull;
  CGAL::convex_hull_3(dual.begin(), dual.end(), hull);
  if (hull.number_of_faces() < 4) {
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
    for (Mesh::Face_index f : hull.faces()) {
      Point3 q[3];
      int n = 0;
      for (Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull))
        q[n++] = hull.point(v);
      const CGAL::Orientation o = CGAL::orientation(q[0], q[1], q[2], origin);
      if (o == CGAL::COPLANAR || o != CGAL::orientation(q[0], q[1], q[2], centroid)) {
        throw InputError(
            "ComputePolytopeMesh: polytope is unbounded (its face normals do "
            "not positively span space)");
      }
    }
  }

  PolytopeMesh out;
  // The hull's facets and vertices come in an order that depends on its memory (the same input
  // gave other orders on other threads), so the mesh is made in an order of the input's own:
  // facets by their sorted face triple, polygons by face, each from its lowest vertex. The
  // result is then a function of P and `interior` alone.
  std::vector<std::pair<std::array<int, 3>, int>> facets;  // sorted face triple, facet index
  facets.reserve(hull.num_faces());
  for (Mesh::Face_index f : hull.faces()) {
    std::array<int, 3> face_ids;
    int n = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      const Point3& p = hull.point(v);
      face_ids[n++] = face_of_dual.at({p.x(), p.y(), p.z()});
    }
    std::sort(face_ids.begin(), face_ids.end());
    facets.emplace_back(face_ids, static_cast<int>(f.idx()));
  }
  std::sort(facets.begin(), facets.end());
  // One primal vertex per dual facet: the point where its three faces meet.
  std::vector<int> vertex_of_facet(hull.num_faces(), -1);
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

  // One primal face polygon per dual vertex: the facets around it, in order, from its lowest
  // vertex; the faces in order.
  std::vector<std::pair<int, Mesh::Vertex_index>> by_face;
  for (Mesh::Vertex_index v : hull.vertices()) {
    const Point3& p = hull.point(v);
    by_face.emplace_back(face_of_dual.at({p.x(), p.y(), p.z()}), v);
  }
  std::sort(by_face.begin(), by_face.end());
  for (const auto& [face, v] : by_face) {
    std::vector<int> polygon;
    for (Mesh::Face_index f : CGAL::faces_around_target(hull.halfedge(v), hull)) {
      if (f == Mesh::null_face()) continue;
      const int id = vertex_of_facet[f.idx()];
      if (polygon.empty() || (polygon.back() != id && polygon.front() != id)) polygon.push_back(id);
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
