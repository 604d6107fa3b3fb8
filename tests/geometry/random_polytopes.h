#pragma once
// Random bounded polytopes with a known interior point, for property tests.

#include <random>

#include "navspace/geometry/polytope.h"
#include "random_draws.h"

namespace navspace::test {

/// `faces` planes tangent to spheres of random radius in [r_min, r_max] about `centre`, in
/// random directions, intersected with the box centre +- box_half. `centre` is strictly inside.
inline Polytope RandomPolytope(std::mt19937_64* rng, int faces, const Vec3& centre = Vec3::Zero(),
                               double r_min = 0.3, double r_max = 2.0, double box_half = 3.0) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> r(r_min, r_max);
  Polytope P = Polytope::Box(centre - Vec3::Constant(box_half), centre + Vec3::Constant(box_half));
  for (int i = 0; i < faces; ++i) {
    Vec3 a = test::Draw3(n, *rng);
    a.normalize();
    P.AddFace(a, a.dot(centre) + r(*rng));
  }
  return P;
}

}  // namespace navspace::test
