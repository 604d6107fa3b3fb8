#include "navspace/pipeline/build.h"

#include <gtest/gtest.h>

#include <cmath>

#include "corridor_scene.h"
#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

// Every region holds its seed and no kept point (checked against all of them, brute force).
void ExpectCertified(const FreeSpaceMap& map, double tol = 1e-9) {
  for (const Region& r : map.regions) {
    EXPECT_TRUE(r.polytope.Contains(r.seed, 0.0)) << "region " << r.id;
    EXPECT_TRUE(r.certificate.certified()) << "region " << r.id;
    int inside = 0;
    for (const Vec3& p : map.obstacles) inside += r.polytope.SignedViolation(p) < map.margin - tol;
    EXPECT_EQ(inside, 0) << "region " << r.id;
  }
}

TEST(Builder, CorridorRegionsCertifiedAndChained) {
  const test::CorridorScene s = test::MakeCorridor(1);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory, {}, &rep);
  ASSERT_GE(map.regions.size(), 3u);
  ExpectCertified(map);
  EXPECT_EQ(rep.certificate_violations, 0);
  EXPECT_EQ(rep.consecutive_overlaps, rep.consecutive_pairs);
  for (size_t i = 0; i + 1 < map.regions.size(); ++i) {
    EXPECT_TRUE(map.regions[i].polytope.Contains(map.regions[i + 1].seed, 1e-9)) << i;
  }
  // The corridor is 2 x 2: regions grow to a good part of it.
  double mean_volume = 0.0;
  for (const Region& r : map.regions) mean_volume += r.ellipsoid.Volume();
  mean_volume /= map.regions.size();
  EXPECT_GT(mean_volume, 0.5);
}

// Bit for bit, meshes included (CGAL's hull orders its facets by memory: the mesh is made in an
// order of the input's own), on a corridor and on the built-in world under the occupied policy.
TEST(Builder, IdenticalForAnyThreadCount) {
  const test::CorridorScene s = test::MakeCorridor(2);
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  for (const bool world : {false, true}) {
    SCOPED_TRACE(world ? "built-in world" : "corridor");
    BuildOptions one, two;
    one.num_threads = 1;
    two.num_threads = 2;
    const FreeSpaceMap a = world ? BuildFreeSpace(w.map, w.trajectory, one)
                                 : BuildFreeSpace(s.points, s.trajectory, one);
    for (int run = 0; run < 2; ++run) {
      const FreeSpaceMap b = world ? BuildFreeSpace(w.map, w.trajectory, two)
                                   : BuildFreeSpace(s.points, s.trajectory, two);
      ASSERT_EQ(a.regions.size(), b.regions.size());
      for (size_t i = 0; i < a.regions.size(); ++i) {
        EXPECT_EQ(a.regions[i].polytope.A(), b.regions[i].polytope.A()) << i;
        EXPECT_EQ(a.regions[i].polytope.b(), b.regions[i].polytope.b()) << i;
        EXPECT_EQ(a.regions[i].ellipsoid.C, b.regions[i].ellipsoid.C) << i;
        EXPECT_EQ(a.regions[i].vertices, b.regions[i].vertices) << i;
        EXPECT_EQ(a.regions[i].triangles, b.regions[i].triangles) << i;
      }
      EXPECT_EQ(a.adjacency, b.adjacency);
    }
  }
}

// Coordinates offset by millions (UTM-like) give the same regions up to the offset, and the
// stored map-coordinate regions pass the certificate there.
TEST(Builder, LargeOffsetLosesNothing) {
  const Vec3 offset(5e6, -2e6, 1e6);
  const test::CorridorScene s0 = test::MakeCorridor(3);
  const test::CorridorScene s1 = test::MakeCorridor(3, 3000, 10.0, 0.03, offset);
  // The inflation itself (unknown = free): the same regions to well within the ellipsoid
  // step's own tolerance.
  BuildOptions o;
  o.num_threads = 1;
  o.unknown = UnknownPolicy::kFree;
  const FreeSpaceMap a = BuildFreeSpace(s0.points, s0.trajectory, o);
  const FreeSpaceMap b = BuildFreeSpace(s1.points, s1.trajectory, o);
  ASSERT_EQ(a.regions.size(), b.regions.size());
  ExpectCertified(b, 0.0);
  for (size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_NEAR(a.regions[i].ellipsoid.LogDet(), b.regions[i].ellipsoid.LogDet(), 1e-4);
  }
  // With carving (the default) the frontier is computed about the first pose, so regions agree
  // to the ellipsoid tolerance, and the certificate holds in map coordinates.
  o.unknown = UnknownPolicy::kOccupied;
  const FreeSpaceMap c = BuildFreeSpace(s0.points, s0.trajectory, o);
  const FreeSpaceMap d = BuildFreeSpace(s1.points, s1.trajectory, o);
  ASSERT_EQ(c.regions.size(), d.regions.size());
  ExpectCertified(d, 0.0);
  for (size_t i = 0; i < c.regions.size(); ++i) {
    EXPECT_NEAR(c.regions[i].ellipsoid.LogDet(), d.regions[i].ellipsoid.LogDet(), 1e-2);
  }
}

// The scale ladder: the same corridor in other units gives the same regions (scaled) within the
// supported range (the floor, ceiling and up estimates included: PCL's plane fits work in units
// of their tolerance), and a clear InputError beyond it (too small for the tolerances, too
// large for PCL's float filters, or too far from the origin for its detail).
TEST(Builder, ScaleLadder) {
  const test::CorridorScene s0 = test::MakeCorridor(3);
  auto scaled = [&](double k, const Vec3& offset, Points* points, Trajectory* trajectory) {
    *points = s0.points;
    for (Vec3& p : *points) p = k * p + offset;
    *trajectory = s0.trajectory;
    for (Pose& p : *trajectory) p.position = k * p.position + offset;
  };
  BuildOptions o;
  o.num_threads = 1;
  const FreeSpaceMap reference = BuildFreeSpace(s0.points, s0.trajectory, o);
  // Each region's box (its vertices' extremes), back in the reference's units: within
  // `tolerance` of the reference's, relative to the region's size. The ellipsoid alone missed
  // an absolute "unbounded" cut in the ellipsoid solver and floor columns laid on absolute
  // coordinates (scale 1e12: boxes moved by a median 1% of the map's detail; offset 1e3: 0.1%).
  auto expect_same = [&](const FreeSpaceMap& m, double k, double tolerance,
                         const std::string& what) {
    ASSERT_EQ(m.regions.size(), reference.regions.size()) << what;
    ExpectCertified(m, 0.0);
    for (size_t i = 0; i < m.regions.size(); ++i) {
      Eigen::AlignedBox3d got, want;
      for (const Vec3& v : m.regions[i].vertices) got.extend(v / k);
      for (const Vec3& v : reference.regions[i].vertices) want.extend(v);
      const double size = want.diagonal().norm();
      EXPECT_LT((got.min() - want.min()).cwiseAbs().maxCoeff(), tolerance * size)
          << what << " region " << i;
      EXPECT_LT((got.max() - want.max()).cwiseAbs().maxCoeff(), tolerance * size)
          << what << " region " << i;
    }
  };
  Points pts;
  Trajectory traj;
  for (double k : {1e-5, 1e-2, 1e3, 1e10, 1e12, 1e13}) {
    scaled(k, Vec3::Zero(), &pts, &traj);
    expect_same(BuildFreeSpace(pts, traj, o), k, 1e-8, "scale " + std::to_string(k));
  }
  // Offsets (UTM-like and beyond) up to kMaxCoordinateOverScale times the local scale, refused
  // beyond. Not bit for bit: the corridor's points lie on a lattice, and rounding of 1e-13
  // breaks its ties in distance otherwise, so an inflation may take other faces (region 0 at
  // offset 1e3: 0.1% of its size); the regions' volumes agree.
  for (double offset : {1e3, 1e6, 1e8}) {
    const Vec3 shift(offset, -0.5 * offset, 0.25 * offset);
    scaled(1.0, shift, &pts, &traj);
    const FreeSpaceMap m = BuildFreeSpace(pts, traj, o);
    ASSERT_EQ(m.regions.size(), reference.regions.size()) << offset;
    ExpectCertified(m, 0.0);
    for (size_t i = 0; i < m.regions.size(); ++i) {
      EXPECT_NEAR(m.regions[i].ellipsoid.LogDet(), reference.regions[i].ellipsoid.LogDet(), 1e-2)
          << offset << " region " << i;
    }
  }
  scaled(1e-9, Vec3::Zero(), &pts, &traj);
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError, "map too small");
  scaled(1e-12, Vec3::Zero(), &pts, &traj);
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError, "map too small");
  for (double k : {1e16, 1e100, 1e308}) {
    scaled(k, Vec3::Zero(), &pts, &traj);
    NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError,
                                  "beyond the 1e\\+15|not finite");
  }
  for (double offset : {1e11, 1e14, 1e20}) {
    scaled(1.0, Vec3(offset, 0.0, 0.0), &pts, &traj);
    NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError,
                                  "map too large for its detail|beyond the 1e\\+15");
  }
  scaled(1.0, Vec3::Zero(), &pts, &traj);
  traj[traj.size() / 2].position.x() += 1e4;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError, "a broken pose");
  // Within the extent, but far enough that sampling the path first would not fit in memory.
  traj[traj.size() / 2].position.x() += 1e14;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(pts, traj, o), InputError, "a broken pose");
  // Seeds far below the map's detail, and more seeds than the budget.
  o.seed_spacing = 1e-4;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s0.points, s0.trajectory, o), OptionError,
                                "seed_spacing = 0.0001.*1/50 of the map's local scale");
  o.seed_spacing.reset();
  o.max_seeds = 2;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s0.points, s0.trajectory, o), OptionError,
                                "max_seeds");
}

TEST(Builder, OnePoseTrajectoryGivesOneRegion) {
  test::CorridorScene s = test::MakeCorridor(4);
  s.trajectory.resize(1);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  ASSERT_EQ(map.regions.size(), 1u);
  ExpectCertified(map);
  EXPECT_TRUE(map.adjacency.empty());
}

TEST(Builder, MarginOptionIsKept) {
  const test::CorridorScene s = test::MakeCorridor(5);
  BuildOptions o;
  o.inflation.margin = 0.2;
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory, o);
  ASSERT_FALSE(map.regions.empty());
  ExpectCertified(map);
}

// A cluster of points right on the path (clearance filter off) blocks the seeds inside it: they
// are reported, get no region, and every other region is still certified.
TEST(Builder, SeedInsideClusterIsReportedNotGrown) {
  test::CorridorScene s = test::MakeCorridor(12);
  for (int i = 0; i < 30; ++i) s.points.emplace_back(5.0 + 0.001 * i, 0.001 * (i % 3), 1.0);
  BuildOptions o;
  o.filters.clearance_filter = false;
  o.filters.statistical_outlier_removal = false;
  o.seed_spacing = 0.5;
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory, o, &rep);
  EXPECT_GE(rep.blocked_seeds, 1);
  EXPECT_EQ(rep.blocked_seeds, static_cast<int>(rep.blocked.size()));
  EXPECT_EQ(rep.regions + rep.blocked_seeds, rep.seeds);
  ExpectCertified(map);
  for (const Region& r : map.regions) EXPECT_GT((r.seed - Vec3(5.0, 0.0, 1.0)).norm(), 1e-3);
}

TEST(Builder, BadInput) {
  const test::CorridorScene s = test::MakeCorridor(6, 500);
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(Points{}, s.trajectory), InputError,
                                "cloud is empty");
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s.points, {}), InputError, "no poses");
  Points with_nan = s.points;
  with_nan[7].y() = std::numeric_limits<double>::quiet_NaN();
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(with_nan, s.trajectory), InputError,
                                "map point 7 is not finite");
  // All points within the robot radius of the path: every point is filtered away.
  Points near_path;
  for (int i = 0; i < 50; ++i) near_path.emplace_back(0.1 * i, 0.01, 1.0);
  BuildOptions o;
  o.filters.swept_radius = 0.5;
  o.filters.statistical_outlier_removal = false;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(near_path, s.trajectory, o), InputError,
                                "every map point was filtered away");
  BuildOptions bad;
  bad.k_nearest = 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s.points, s.trajectory, bad), OptionError,
                                "k_nearest = 0");
  bad = BuildOptions();
  bad.seed_spacing = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s.points, s.trajectory, bad), OptionError,
                                "seed_spacing");
  // Observations naming missing poses or points, under either policy.
  for (UnknownPolicy policy : {UnknownPolicy::kFree, UnknownPolicy::kOccupied}) {
    BuildOptions p;
    p.unknown = policy;
    MapPoints m;
    m.points = s.points;
    m.observations = {{0, 0}, {static_cast<int>(s.trajectory.size()), 1}};
    NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(m, s.trajectory, p), InputError,
                                  "observation 1 names pose");
    m.observations = {{0, -1}};
    NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(m, s.trajectory, p), InputError,
                                  "observation 0 names point -1");
  }
  // A body frame asked for where the trajectory has no orientations.
  bad = BuildOptions();
  bad.body_frame = BodyFrame::kCamera;
  NAVSPACE_EXPECT_THROW_MESSAGE(BuildFreeSpace(s.points, s.trajectory, bad), InputError,
                                "no pose of the trajectory has an orientation");
}

}  // namespace
}  // namespace navspace
