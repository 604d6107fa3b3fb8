#pragma once
/// @file
/// Vertices and boundary triangles of a bounded polytope {x | A x <= b}.

#include <array>
#include <vector>

#include "navspace/geometry/polytope.h"

namespace navspace {

struct PolytopeMesh {
  /// Distinct vertices (those closer than the merge tolerance are one vertex).
  Points vertices;
  /// Boundary triangles, indices into `vertices`, counter-clockwise seen from outside.
  std::vector<std::array<int, 3>> triangles;
  /// For each triangle, the row of A of the face it lies on.
  std::vector<int> triangle_face;
  /// Volume enclosed by the triangles.
  double volume = 0.0;
};

/// Vertex enumeration by duality: the faces become the points a_i / (b_i - a_i . c) about an
/// interior point c, whose convex hull (CGAL) has one facet per polytope vertex. Redundant faces
/// drop out.
/// @pre P bounded and `interior` strictly inside it (throws InputError otherwise).
/// @param merge_tolerance vertices closer than this (map units) are merged.
PolytopeMesh ComputePolytopeMesh(const Polytope& P, const Vec3& interior,
                                 double merge_tolerance = 1e-9);

/// Reference enumeration for tests: every triple of faces, kept where the point satisfies all
/// faces to `tol`, de-duplicated to `tol`. O(m^4); for small m only.
Points EnumerateVerticesBruteForce(const Polytope& P, double tol = 1e-9);

}  // namespace navspace
