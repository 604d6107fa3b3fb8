// The safety and coverage targets of the occupied policy on both built-in worlds, measured as
// `navspace eval` measures them: a regression here is a regression of the product's main figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "navspace/pipeline/build.h"
#include "navspace/evaluation/metrics.h"
#include "navspace/regulation/regulation.h"
#include "navspace/world/synthetic_world.h"
#include "random_draws.h"

namespace navspace {
namespace {

class BuiltInWorldTargets : public ::testing::TestWithParam<const char*> {};

TEST_P(BuiltInWorldTargets, SafeCoveredCertifiedAndChained) {
  const SyntheticWorld w = MakeBuiltInWorld(GetParam(), 1);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, {}, &rep);  // unknown = occupied
  EXPECT_EQ(rep.certificate_violations, 0);
  EXPECT_EQ(rep.certified_regions, rep.regions);
  EXPECT_EQ(rep.blocked_seeds, 0);
  // Consecutive overlap at least 0.98 of the pairs.
  EXPECT_GE(rep.consecutive_overlaps, 0.98 * rep.consecutive_pairs);
  const VolumeMetrics v = ComputeVolumeMetrics(map, w.truth);
  EXPECT_LE(v.unsafe_share, 0.02);
  EXPECT_LE(v.deep_unsafe_share, 0.005);
  EXPECT_GE(v.coverage, 0.80);
  // The paper's behaviour on the same world is far less safe: the comparison the policy exists for.
  BuildOptions paper;
  paper.unknown = UnknownPolicy::kFree;
  const VolumeMetrics f = ComputeVolumeMetrics(BuildFreeSpace(w.map, w.trajectory, paper), w.truth);
  EXPECT_GT(f.unsafe_share, 5.0 * v.unsafe_share);
}

// What most users have: the points and the trajectory, no list of which pose saw which point.
// Viewers are then inferred by geometry; the figures must not hang on the observation lists,
// nor on how densely the trajectory is sampled, nor on the body frame it is written in.
Trajectory EveryFourth(const Trajectory& t) {
  Trajectory out;
  for (size_t i = 0; i < t.size(); i += 4) out.push_back(t[i]);
  if ((t.size() - 1) % 4 != 0) out.push_back(t.back());
  return out;
}

Trajectory FourTimesDenser(const Trajectory& t) {
  Trajectory out;
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const double s = 0.25 * k;
      Pose p = t[i];
      p.timestamp = (1 - s) * t[i].timestamp + s * t[i + 1].timestamp;
      p.position = (1 - s) * t[i].position + s * t[i + 1].position;
      p.orientation = t[i].orientation.slerp(s, t[i + 1].orientation);
      out.push_back(p);
    }
  }
  out.push_back(t.back());
  return out;
}

// Mean and 95th percentile distance of `pts` to the true walls.
std::pair<double, double> WallDistances(const GroundTruth& truth, const Points& pts) {
  std::vector<double> d;
  double sum = 0.0;
  for (const Vec3& p : pts) {
    d.push_back(truth.DistanceToWalls(p));
    sum += d.back();
  }
  const size_t k = static_cast<size_t>(0.95 * (d.size() - 1));
  std::nth_element(d.begin(), d.begin() + k, d.end());
  return {sum / d.size(), d[k]};
}

struct PlainCase {
  const char* world;
  double min_coverage;  // the high hall's upper part is seen from afar only: 75% there
};
// Printed by name in test logs (gtest would dump the bytes, a pointer among them).
void PrintTo(const PlainCase& c, std::ostream* os) {
  *os << c.world << " (coverage >= " << c.min_coverage << ")";
}

class PlainInputTargets : public ::testing::TestWithParam<PlainCase> {};

TEST_P(PlainInputTargets, PlainPointsAndTrajectory) {
  const SyntheticWorld w = MakeBuiltInWorld(GetParam().world, 1);
  const double with_observations =
      ComputeVolumeMetrics(BuildFreeSpace(w.map, w.trajectory), w.truth).coverage;
  FreeSpaceMap map;
  auto build = [&](const Trajectory& t, BuildReport* rep) {
    map = BuildFreeSpace(w.map.points, t, {}, rep);
    EXPECT_EQ(rep->certificate_violations, 0);
    EXPECT_EQ(rep->certified_regions, rep->regions);
    EXPECT_EQ(rep->consecutive_overlaps, rep->consecutive_pairs);
    EXPECT_GT(rep->observed_free.inferred_observations, 0);
    return ComputeVolumeMetrics(map, w.truth);
  };
  BuildReport rep;
  const VolumeMetrics plain = build(w.trajectory, &rep);
  std::printf(
      "%s plain: coverage %.2f%% (with observations %.2f%%), unsafe %.2f%%, deeper %.2f%%\n",
      GetParam().world, 100 * plain.coverage, 100 * with_observations, 100 * plain.unsafe_share,
      100 * plain.deep_unsafe_share);
  EXPECT_EQ(rep.body_frame.frame, BodyFrame::kCamera);
  EXPECT_GE(plain.coverage, GetParam().min_coverage);
  EXPECT_LE(std::abs(plain.coverage - with_observations), 0.03);
  EXPECT_LE(plain.unsafe_share, 0.02);
  EXPECT_LE(plain.deep_unsafe_share, 0.005);

  // The dense reconstruction: closer to the true walls than the kept points.
  const RefinedCloud refined = RefinePoints(RegulatePoints(map));
  const auto kept_d = WallDistances(w.truth, map.obstacles);
  const auto refined_d = WallDistances(w.truth, refined.points);
  std::printf(
      "  distance to the true walls, mean / 95th percentile: kept %.4f / %.4f, refined %.4f / "
      "%.4f\n",
      kept_d.first, kept_d.second, refined_d.first, refined_d.second);
  EXPECT_GT(refined.points.size(), map.obstacles.size());
  EXPECT_LT(refined_d.first, kept_d.first);
  EXPECT_LT(refined_d.second, kept_d.second);

  const VolumeMetrics thin = build(EveryFourth(w.trajectory), &rep);
  EXPECT_LE(std::abs(thin.coverage - plain.coverage), 0.02);
  EXPECT_LE(thin.unsafe_share, 0.02);
  EXPECT_LE(thin.deep_unsafe_share, 0.005);
  const VolumeMetrics dense = build(FourTimesDenser(w.trajectory), &rep);
  EXPECT_LE(std::abs(dense.coverage - plain.coverage), 0.02);
  EXPECT_LE(dense.unsafe_share, 0.02);
  EXPECT_LE(dense.deep_unsafe_share, 0.005);
  const VolumeMetrics robot = build(FromCameraFrame(w.trajectory, BodyFrame::kRobot), &rep);
  EXPECT_EQ(rep.body_frame.frame, BodyFrame::kRobot);
  EXPECT_LE(std::abs(robot.coverage - plain.coverage), 0.01);
  EXPECT_LE(robot.unsafe_share, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Worlds, BuiltInWorldTargets,
                         ::testing::Values("square_loop", "two_loops"));
INSTANTIATE_TEST_SUITE_P(Worlds, PlainInputTargets,
                         ::testing::Values(PlainCase{"square_loop", 0.78},
                                           PlainCase{"two_loops", 0.78},
                                           PlainCase{"high_hall", 0.75}),
                         [](const ::testing::TestParamInfo<PlainCase>& i) {
                           return std::string(i.param.world);
                         });

// How far a region may rise above a true ceiling: the ceiling is estimated from the points, so by
// their noise (the worlds' depth noise is 1 cm + 0.5 cm/m^2 of range, 3 cm at 2 m). Measured on
// the high hall from plain files, seeds 1 to 8: at most 1.7 cm above (the test once demanded
// 0 and held for seed 1 alone; the same world drawn in another order went 1 cm over).
constexpr double kCeilingSlack = 0.03;

// Points sampled inside each region (uniform in its vertices' box, kept where inside) that lie
// above the true ceiling of their column by more than the margin and the slack; and the share of
// the hall's volume above the corridors' ceiling (and its slack) that the regions cover.
struct CeilingCheck {
  int regions_above = 0;
  double hall_upper_covered = 0.0;
};
CeilingCheck CheckCeilings(const FreeSpaceMap& map, const GroundTruth& truth) {
  CeilingCheck c;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Region& r : map.regions) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : r.vertices) box.extend(v);
    bool above = false;
    for (int k = 0; k < 3000 && !above; ++k) {
      const Vec3 x = box.min() + (box.max() - box.min()).cwiseProduct(test::Draw3(u, rng));
      if (!r.polytope.Contains(x, 0.0)) continue;
      above = x.z() > truth.CeilingAt(x.head<2>()) + map.margin + kCeilingSlack;
    }
    c.regions_above += above;
  }
  int in_hall = 0, covered = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 x = Vec3(9.4, 11.1, truth.ceiling_z + kCeilingSlack) +
                   Vec3(4.0, 4.0, 1.25 - kCeilingSlack).cwiseProduct(test::Draw3(u, rng));
    ++in_hall;
    for (const Region& r : map.regions) {
      if (r.polytope.Contains(x, 0.0)) {
        ++covered;
        break;
      }
    }
  }
  c.hall_upper_covered = static_cast<double>(covered) / in_hall;
  return c;
}

// The world with a hall 1.5 times as high as its corridors: the hall's own ceiling lets regions
// up into it, no region rises above the true ceiling of any column it covers, and with one
// global ceiling the hall's upper part stays empty.
TEST(HighHallTargets, RegionsReachUpIntoTheHallAndNeverAboveATrueCeiling) {
  const SyntheticWorld w = MakeBuiltInWorld("high_hall", 1);
  BuildReport rep;
  const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, {}, &rep);
  EXPECT_EQ(rep.certificate_violations, 0);
  EXPECT_EQ(rep.certified_regions, rep.regions);
  EXPECT_EQ(rep.consecutive_overlaps, rep.consecutive_pairs);
  EXPECT_FALSE(rep.vertical.tiles.empty());
  EXPECT_GT(rep.height_limit_faces, 0);
  // Faces added under lower ceilings leave every ellipsoid inscribed and every seed inside.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const Region& r : map.regions) {
    EXPECT_TRUE(r.polytope.Contains(r.seed, 0.0)) << r.id;
    for (int k = 0; k < 50; ++k) {
      const Vec3 u = test::Draw3(normal, rng).normalized();
      EXPECT_LE(r.polytope.SignedViolation(r.ellipsoid.C * u + r.ellipsoid.d), 1e-6) << r.id;
    }
  }
  const VolumeMetrics v = ComputeVolumeMetrics(map, w.truth);
  EXPECT_GE(v.coverage, 0.75);
  EXPECT_LE(v.unsafe_share, 0.02);
  EXPECT_LE(v.deep_unsafe_share, 0.005);
  const CeilingCheck c = CheckCeilings(map, w.truth);
  EXPECT_EQ(c.regions_above, 0);
  EXPECT_GT(c.hall_upper_covered, 0.0);

  BuildOptions global;
  global.vertical.local_heights = false;
  const CeilingCheck g = CheckCeilings(BuildFreeSpace(w.map, w.trajectory, global), w.truth);
  EXPECT_EQ(g.hall_upper_covered, 0.0);
  EXPECT_EQ(g.regions_above, 0);

  // Plain files: the same checks of safety.
  BuildReport plain_rep;
  const FreeSpaceMap plain = BuildFreeSpace(w.map.points, w.trajectory, {}, &plain_rep);
  EXPECT_EQ(plain_rep.certified_regions, plain_rep.regions);
  EXPECT_EQ(CheckCeilings(plain, w.truth).regions_above, 0);
  EXPECT_LE(ComputeVolumeMetrics(plain, w.truth).unsafe_share, 0.02);
}

// Other draws of the same world, from plain points (the realisations that went highest with no
// slack): the ceilings hold to the noise there too.
TEST(HighHallTargets, OtherRealisationsStayUnderTheTrueCeilings) {
  for (const std::uint64_t seed : {2, 4}) {
    const SyntheticWorld w = MakeBuiltInWorld("high_hall", seed);
    BuildReport rep;
    const FreeSpaceMap map = BuildFreeSpace(w.map.points, w.trajectory, {}, &rep);
    EXPECT_EQ(rep.certified_regions, rep.regions) << seed;
    EXPECT_EQ(CheckCeilings(map, w.truth).regions_above, 0) << seed;
  }
}

}  // namespace
}  // namespace navspace
