// Regions under local ceilings: the exact highest point of a region over a tile, and the face
// that keeps it under the tile's limit, against dense sampling.
#include <gtest/gtest.h>

#include <random>

#include "geometry/random_polytopes.h"
#include "pipeline/pipeline_internal.h"
#include "navspace/geometry/vertices.h"
#include "random_draws.h"

namespace navspace {
namespace {

using internal::HeightLimit;

HeightLimit RandomTile(std::mt19937_64* rng, const Vec3& direction) {
  std::uniform_real_distribution<double> c(-3.0, 2.0), s(0.3, 2.0), l(-1.0, 2.0);
  HeightLimit t;
  const double y = c(*rng);
  t.corner = Vec3(c(*rng), y, 0.0);
  t.side1 = Vec3(s(*rng), 0.0, 0.0);
  t.side2 = Vec3(0.0, s(*rng), 0.0);
  t.direction = direction;
  t.limit = l(*rng);
  return t;
}

// Independent reference: the region clipped by the tile's prism, its vertices by the dual hull.
double ClippedHighest(Polytope P, const HeightLimit& t, bool* empty) {
  const Vec3 u1 = t.side1.normalized(), u2 = t.side2.normalized();
  P.AddFace(-u1, -u1.dot(t.corner));
  P.AddFace(u1, u1.dot(t.corner + t.side1));
  P.AddFace(-u2, -u2.dot(t.corner));
  P.AddFace(u2, u2.dot(t.corner + t.side2));
  // An interior point of the clipped set, if any: the best of a few candidates.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.95), h(-4.0, 4.0);
  for (int i = 0; i < 200000; ++i) {
    const Vec3 r = test::Draw3(u, u, h, rng);
    const Vec3 x = t.corner + r.x() * t.side1 + r.y() * t.side2 + r.z() * t.direction;
    if (P.SignedViolation(x) < -1e-6) {
      const PolytopeMesh m = ComputePolytopeMesh(P, x);
      double best = -std::numeric_limits<double>::infinity();
      for (const Vec3& v : m.vertices) best = std::max(best, t.direction.dot(v));
      *empty = false;
      return best;
    }
  }
  *empty = true;
  return 0.0;
}

TEST(HeightLimits, HighestOverTileIsExact) {
  std::mt19937_64 rng(5);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Polytope P = test::RandomPolytope(&rng, 12);
    const PolytopeMesh mesh = ComputePolytopeMesh(P, Vec3::Zero());
    const HeightLimit t = RandomTile(&rng, trial % 2 ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ()));
    const double exact = internal::HighestOverTile(P, mesh, internal::MeshEdges(mesh), t);
    bool empty = true;
    const double reference = ClippedHighest(P, t, &empty);
    if (empty) continue;  // the region misses the tile, or only a sliver the samples miss
    ++compared;
    EXPECT_NEAR(exact, reference, 1e-7) << trial;
  }
  EXPECT_GT(compared, 120);
}

//   seed o         tile (limit)
//          \___________
//   next x  |  slab    |     the face through the tile's near edge keeps the seed and the next
//           |__________|     seed inside and the whole slab out
TEST(HeightLimits, FaceKeepsTheSeedsAndShutsTheSlabOut) {
  std::mt19937_64 rng(9);
  int tilted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    HeightLimit t = RandomTile(&rng, trial % 2 ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ()));
    // Seed (the origin) outside the tile, below the limit.
    if (t.corner.x() <= 0.0 && t.corner.x() + t.side1.x() >= 0.0 && t.corner.y() <= 0.0 &&
        t.corner.y() + t.side2.y() >= 0.0) {
      continue;
    }
    t.limit = std::abs(t.limit) + 0.2;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Vec3 r = test::Draw3(u, rng);
    const Vec3 next =
        t.corner + r.x() * t.side1 + r.y() * t.side2 + 0.1 * (r.z() - 1.0) * t.direction;
    const auto [n, b] = internal::HeightLimitFace(t, &next, 1e-6);
    EXPECT_LE(n.dot(Vec3::Zero()), b) << trial;
    if (n.dot(next) <= b) ++tilted;
    // Every point of the slab over the tile, beyond the limit, is beyond the face.
    for (int k = 0; k < 200; ++k) {
      const Vec3 r = test::Draw3(u, rng);
      const Vec3 x =
          t.corner + r.x() * t.side1 + r.y() * t.side2 + (t.limit + 3.0 * r.z()) * t.direction;
      EXPECT_GE(n.dot(x), b - 1e-12) << trial;
    }
  }
  EXPECT_GT(tilted, 100);  // the next seed, under the limit, is kept
}

}  // namespace
}  // namespace navspace
