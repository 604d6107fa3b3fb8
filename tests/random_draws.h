#pragma once
// Random draws in a fixed order, so that a test sees the same numbers with every compiler.
//
// The order in which function arguments and the operands of + and * are evaluated is unspecified:
// GCC goes right to left, Clang left to right, so Vec3(u(rng), u(rng), u(rng)) is (z, y, x) of
// three draws with one and (x, y, z) with the other, and a test tuned on one sees another scene on
// the other. Draw through these instead, or draw into named variables first. They draw z, then y,
// then x: the numbers the tests were written against (GCC's order).

#include <Eigen/Core>

namespace navspace::test {

/// (dx(rng), dy(rng), dz(rng)), drawn z first.
template <class Dx, class Dy, class Dz, class Rng>
Eigen::Vector3d Draw3(Dx& dx, Dy& dy, Dz& dz, Rng& rng) {
  const double z = dz(rng);
  const double y = dy(rng);
  const double x = dx(rng);
  return {x, y, z};
}

/// Three draws of one distribution, z first.
template <class D, class Rng>
Eigen::Vector3d Draw3(D& d, Rng& rng) {
  return Draw3(d, d, d, rng);
}

}  // namespace navspace::test
