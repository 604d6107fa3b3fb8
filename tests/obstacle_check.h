#pragma once
// Independent checks of how far obstacles stay outside a polytope (no library clipping code).

#include <algorithm>

#include "navspace/core/types.h"
#include "navspace/geometry/polytope.h"

namespace navspace::test {

/// min over the segment of SignedViolation: by ternary search, since the violation is convex
/// along a segment (a maximum of affine functions). Negative iff the segment enters P.
inline double SegmentClearance(const Polytope& P, const Segment& g) {
  auto f = [&](double t) { return P.SignedViolation(g.a + t * (g.b - g.a)); };
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (f(m1) < f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  return std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))});
}

}  // namespace navspace::test
