#include "navspace/geometry/vertices.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/random_polytopes.h"
#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace {
namespace {

bool HasPoint(const Points& points, const Vec3& p, double tol) {
  for (const Vec3& q : points) {
    if ((q - p).norm() <= tol) return true;
  }
  return false;
}

TEST(Vertices, BoxHasEightCornersTwelveTriangles) {
  const Polytope box = Polytope::Box(Vec3(0, 0, 0), Vec3(1, 2, 3));
  const PolytopeMesh mesh = ComputePolytopeMesh(box, Vec3(0.5, 1, 1.5));
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_NEAR(mesh.volume, 6.0, 1e-12);
}

TEST(Vertices, RedundantFacesDropOut) {
  Polytope box = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  box.AddFace(Vec3(1, 0, 0), 5.0);  // far outside: redundant
  box.AddFace(Vec3(1, 1, 1), 3.0);  // touches the corner (1,1,1) only: still 8 vertices
  const PolytopeMesh mesh = ComputePolytopeMesh(box, Vec3::Zero());
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_NEAR(mesh.volume, 8.0, 1e-9);
}

// CGAL's dual hull agrees with brute-force enumeration of all face triples.
TEST(Vertices, MatchesBruteForce) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 40; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 4 + trial / 2);
    const PolytopeMesh mesh = ComputePolytopeMesh(P, Vec3::Zero());
    const Points brute = EnumerateVerticesBruteForce(P, 1e-9);
    EXPECT_EQ(mesh.vertices.size(), brute.size()) << "trial " << trial;
    for (const Vec3& v : brute) EXPECT_TRUE(HasPoint(mesh.vertices, v, 1e-7)) << "trial " << trial;
    // Every triangle lies on its face and faces outward.
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Vec3 a = P.A().row(mesh.triangle_face[t]).transpose();
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.dot(mesh.vertices[tri[k]]), P.b()(mesh.triangle_face[t]), 1e-8);
      }
      const Vec3 n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                         .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
      EXPECT_GE(n.dot(a), 0.0);
    }
    // Volume against Monte Carlo in the bounding box.
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    int inside = 0;
    constexpr int kSamples = 20000;
    for (int s = 0; s < kSamples; ++s) inside += P.Contains(test::Draw3(u, rng), 0.0);
    const double p = static_cast<double>(inside) / kSamples;
    const double sigma = 216.0 * std::sqrt(p * (1 - p) / kSamples);
    EXPECT_NEAR(mesh.volume, 216.0 * p, 4.0 * sigma + 1e-9) << "trial " << trial;
  }
}

TEST(Vertices, RejectsOutsideInteriorAndUnbounded) {
  const Polytope box = Polytope::Box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_THROW(ComputePolytopeMesh(box, Vec3(2, 0, 0)), std::invalid_argument);
  Polytope slab;
  slab.AddFace(Vec3(0, 0, 1), 1.0);
  slab.AddFace(Vec3(0, 0, -1), 1.0);
  slab.AddFace(Vec3(1, 0, 0), 1.0);
  slab.AddFace(Vec3(-1, 0, 0), 1.0);
  EXPECT_THROW(ComputePolytopeMesh(slab, Vec3::Zero()), std::invalid_argument);
  // An open prism: six normals in one plane, a flat dual hull of six points (CGAL writes its fan
  // with an index past the points; the mesh must refuse it without reading them).
  Polytope prism;
  for (int k = 0; k < 6; ++k) {
    const double a = k * kPi / 3.0;
    prism.AddFace(Vec3(std::cos(a), std::sin(a), 0.0), 1.0 + 0.1 * k);
  }
  NAVSPACE_EXPECT_THROW_MESSAGE(ComputePolytopeMesh(prism, Vec3::Zero()), InputError, "unbounded");
}

}  // namespace
}  // namespace navspace
