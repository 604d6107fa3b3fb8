#include "navspace/core/primitives.h"
#include "navspace/fcl/point_cloud_checker.h"

#include <gtest/gtest.h>

#include <random>

#include "navspace/core/error.h"
#include "test_util.h"
#include "random_draws.h"

namespace navspace::fcl {
namespace {

double SegmentDistance(const Vec3& x, const Vec3& p, const Vec3& q) {
  return DistanceToSegment(x, p, q);
}

Points RandomCloud(int n, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Points pts;
  for (int i = 0; i < n; ++i) pts.push_back(test::Draw3(u, *rng));
  return pts;
}

// Against brute force over the points: a sphere is free iff every point is farther than its
// radius (the points as they are, blurred by 1e-6 of the extent: exact away from a thin shell).
TEST(PointCloudChecker, SphereAgreesWithBruteForce) {
  std::mt19937_64 rng(1);
  const Points cloud = RandomCloud(300, &rng);
  const PointCloudChecker checker(cloud);
  std::uniform_real_distribution<double> u(-2.0, 2.0), ur(0.05, 0.6);
  int free = 0, hit = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 c = test::Draw3(u, rng);
    const double r = ur(rng);
    double nearest = 1e300;
    for (const Vec3& p : cloud) nearest = std::min(nearest, (p - c).norm());
    if (std::abs(nearest - r) < 1e-4) continue;  // the shell the cubes blur
    const bool expected = nearest > r;
    ASSERT_EQ(checker.SphereFree(c, r), expected) << "nearest " << nearest << " r " << r;
    (expected ? free : hit)++;
  }
  EXPECT_GT(free, 200);
  EXPECT_GT(hit, 200);
}

TEST(PointCloudChecker, SweptSphereAndClearanceAgreeWithBruteForce) {
  std::mt19937_64 rng(2);
  const Points cloud = RandomCloud(200, &rng);
  const PointCloudChecker checker(cloud);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  int free = 0, hit = 0;
  for (int k = 0; k < 500; ++k) {
    const Points path{test::Draw3(u, rng), test::Draw3(u, rng), test::Draw3(u, rng)};
    double nearest = 1e300;
    for (const Vec3& p : cloud) {
      nearest = std::min(
          {nearest, SegmentDistance(p, path[0], path[1]), SegmentDistance(p, path[1], path[2])});
    }
    ASSERT_NEAR(checker.PathClearance(path), nearest, 1e-5);
    const double r = 0.1;
    if (std::abs(nearest - r) < 1e-4) continue;
    ASSERT_EQ(checker.PathFree(path, r), nearest > r);
    (nearest > r ? free : hit)++;
  }
  EXPECT_GT(free, 20);
  EXPECT_GT(hit, 20);
}

// OctoMap leaves: a point occupies its whole leaf, so a sphere clear of the point by less than
// a leaf may collide, one clear by more than a leaf diagonal never does.
TEST(PointCloudChecker, OcTreeLeavesBlurByTheirSize) {
  PointCloudCheckerOptions o;
  o.representation = PointCloudCheckerOptions::Representation::kOcTree;
  o.resolution = 0.05;
  const PointCloudChecker checker({Vec3(0.0, 0.0, 0.0)}, o);
  EXPECT_FALSE(checker.SphereFree(Vec3(0.02, 0.0, 0.0), 0.05));
  EXPECT_TRUE(checker.SphereFree(Vec3(0.5, 0.0, 0.0), 0.5 - 0.05 * std::sqrt(3.0) - 1e-3));
  EXPECT_FALSE(checker.PathFree({Vec3(-1, 0.0, 0.0), Vec3(1, 0.0, 0.0)}, 0.01));
  EXPECT_TRUE(checker.PathFree({Vec3(-1, 0.3, 0.0), Vec3(1, 0.3, 0.0)}, 0.1));
}

// A resolution given makes each point a cube of that side: a sphere reaching the cube's face
// collides, one short of its corner stays free.
TEST(PointCloudChecker, BoxesOfAGivenSideAreCubes) {
  PointCloudCheckerOptions o;
  o.resolution = 0.1;
  const PointCloudChecker checker({Vec3(0.0, 0.0, 0.0)}, o);
  EXPECT_DOUBLE_EQ(checker.resolution(), 0.1);
  EXPECT_FALSE(checker.SphereFree(Vec3(0.5, 0.0, 0.0), 0.5 - 0.05 + 1e-3));  // the face
  EXPECT_TRUE(checker.SphereFree(Vec3(0.5, 0.0, 0.0), 0.5 - 0.05 - 1e-3));
  EXPECT_FALSE(checker.SphereFree(Vec3(0.5, 0.5, 0.5),
                                  std::sqrt(0.75) - 0.05 * std::sqrt(3.0) + 1e-3));  // the corner
  EXPECT_TRUE(
      checker.SphereFree(Vec3(0.5, 0.5, 0.5), std::sqrt(0.75) - 0.05 * std::sqrt(3.0) - 1e-3));
  // The points as they are (no resolution): a sphere within 1e-6 of the extent of the point.
  const PointCloudChecker exact({Vec3(0.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0)});
  EXPECT_FALSE(exact.SphereFree(Vec3(0.0, 0.0, 0.5), 0.5 + 1e-5));
  EXPECT_TRUE(exact.SphereFree(Vec3(0.0, 0.0, 0.5), 0.5 - 1e-5));
  EXPECT_NEAR(exact.PathClearance({Vec3(0.5, 0.3, -1.0), Vec3(0.5, 0.3, 1.0)}), std::sqrt(0.34),
              1e-5);
}

// The points as they are: a box whose face passes through a point touches it, whichever axis
// the face is normal to (a point's triangle lying in the face's plane would only graze it), and
// one just short of it does not.
TEST(PointCloudChecker, AFaceThroughAPointTouchesIt) {
  const PointCloudChecker checker({Vec3(0.0, 0.0, 0.0), Vec3(3.0, 2.0, 1.0)});
  const Vec3 half(0.3, 0.2, 0.1);
  const RobotShape box = RobotShape::Box(half);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-1.0, 1.0}) {
      const Vec3 touching = side * half(axis) * Vec3::Unit(axis);  // a face through the origin
      EXPECT_FALSE(checker.Free(box, touching)) << "axis " << axis << " side " << side;
      EXPECT_TRUE(checker.Free(box, touching * (1.0 + 1e-4))) << "axis " << axis;
    }
  }
}

TEST(PointCloudChecker, BoxRobotRespectsOrientation) {
  const PointCloudChecker checker({Vec3(0.0, 0.45, 0.0)});
  const RobotShape box = RobotShape::Box(Vec3(1.0, 0.1, 0.1));
  EXPECT_TRUE(checker.Free(box, Vec3::Zero()));
  // Turned a quarter about z, the long side reaches the point.
  const Eigen::Quaterniond turned(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  EXPECT_FALSE(checker.Free(box, Vec3::Zero(), turned));
}

TEST(PointCloudChecker, CapsuleAlongItsAxis) {
  const PointCloudChecker checker({Vec3(0.0, 0.0, 0.45)});
  const RobotShape capsule = RobotShape::Capsule(0.05, 0.3);  // axis: body z, reaches 0.35
  EXPECT_TRUE(checker.Free(capsule, Vec3::Zero()));
  EXPECT_FALSE(checker.Free(capsule, Vec3(0.0, 0.0, 0.1)));
  // Lying along x, it keeps clear of the point above it.
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  EXPECT_TRUE(checker.Free(capsule, Vec3(0.0, 0.0, 0.3), lying));
  NAVSPACE_EXPECT_THROW_MESSAGE(checker.Free(RobotShape::Capsule(0.1, -1.0), Vec3::Zero()),
                                OptionError, "half_length");
}

TEST(PointCloudChecker, BadInput) {
  NAVSPACE_EXPECT_THROW_MESSAGE(PointCloudChecker(Points{}), InputError, "empty");
  NAVSPACE_EXPECT_THROW_MESSAGE(PointCloudChecker({Vec3(0, std::nan(""), 0)}), InputError,
                                "point 0");
  PointCloudCheckerOptions o;
  o.resolution = -1.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(PointCloudChecker({Vec3::Zero()}, o), OptionError, "resolution");
  const PointCloudChecker ok({Vec3::Zero()});
  NAVSPACE_EXPECT_THROW_MESSAGE(ok.Free(RobotShape::Sphere(-1.0), Vec3::Ones()), OptionError,
                                "radius");
  NAVSPACE_EXPECT_THROW_MESSAGE(ok.PathFree({Vec3::Ones()}, std::nan("")), OptionError, "radius");
}

}  // namespace
}  // namespace navspace::fcl
