#include "navspace/evaluation/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

// The square loop (synthetic_world.h), seen from above; areas in brackets:
//
//   10.4 +-------------------[3]--------------------+
//        |    +--------------[7]---------------+    |
//       [4]  [8]            solid             [6]  [2]
//        |    +--------------[5]---------------+    |   block [1.6, 8.5] x [1.6, 8.7]
//        |  S                                       |   south corridor y in [0, 1.6]
//      0 +-------------------[1]--------------------+
//        0   1.6                              8.5   10.0
// Band depths: area 1 and 5 0.8 (half the south corridor). Ceiling 2.5.
const GroundTruth& Truth() {
  static const GroundTruth truth = MakeSquareLoopWorld().truth;
  return truth;
}

constexpr double kFreeVolume = (10.0 * 10.4 - 6.9 * 7.1) * 2.5;
constexpr int kArea1 = 0, kArea5 = 4, kArea6 = 5, kArea7 = 6, kArea8 = 7;  // wall indices

Region BoxRegion(const Vec3& lo, const Vec3& hi, bool with_vertices = true) {
  Region r;
  r.polytope = Polytope::Box(lo, hi);
  r.seed = 0.5 * (lo + hi);
  if (with_vertices) {
    for (int i = 0; i < 8; ++i) {
      r.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                              i & 4 ? hi.z() : lo.z());
    }
  }
  return r;
}

FreeSpaceMap MapOf(std::vector<Region> regions) {
  FreeSpaceMap map;
  map.regions = std::move(regions);
  for (size_t i = 0; i < map.regions.size(); ++i) map.regions[i].id = static_cast<int>(i);
  return map;
}

// |estimate - truth| within 3 standard errors of a binomial share p over n samples.
void ExpectShare(double estimate, double p, int n, const char* what) {
  const double sigma = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(estimate, p, 3 * sigma + 1e-12) << what << " (sigma " << sigma << ")";
}

TEST(EvaluationOptions, Validates) {
  EvaluationOptions o;
  o.Validate();
  o.samples = 10;
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError,
                                "^EvaluationOptions\\.samples = 10\\. Violated constraint: "
                                "1000 <= samples <= 1e7");
  o.samples = 2000000000;  // minutes of look-ups
  NAVSPACE_EXPECT_THROW_MESSAGE(o.Validate(), OptionError, "samples <= 1e7");
  o = {};
  o.cell_length = 0.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(Evaluate(FreeSpaceMap{}, Truth(), o), OptionError,
                                "cell_length = 0\\. Violated constraint: cell_length > 0");
}

TEST(Evaluation, EmptyMapCoversNothingAndEveryCellIsFalse) {
  const EvaluationReport r = Evaluate(FreeSpaceMap{}, Truth());
  EXPECT_EQ(r.regions, 0);
  EXPECT_EQ(r.volume.coverage, 0.0);
  EXPECT_EQ(r.volume.union_volume, 0.0);
  EXPECT_EQ(r.volume.unsafe_share, 0.0);
  EXPECT_NEAR(r.volume.free_volume, kFreeVolume, 1e-9);
  ASSERT_EQ(r.areas.size(), 8u);
  for (const AreaError& a : r.areas) {
    const WallSegment& w = Truth().walls[a.wall];
    EXPECT_EQ(a.cells, std::lround(w.Length() / 0.25));
    EXPECT_EQ(a.boundary_points, 0);
    EXPECT_EQ(a.false_points, a.cells);
    EXPECT_NEAR(a.ssd, a.cells * w.band_depth * w.band_depth, 1e-9);
    EXPECT_NEAR(a.mse, w.band_depth * w.band_depth, 1e-12);
  }
  EXPECT_EQ(r.outer.areas, 4);
  EXPECT_EQ(r.inner.areas, 4);
  EXPECT_EQ(r.outer.false_points + r.inner.false_points, r.all.false_points);
  // Outer walls: 40 + 42 + 40 + 42 cells; inner: 28 + 28 + 28 + 28 (6.9 / 0.25 and 7.1 / 0.25).
  EXPECT_EQ(r.outer.cells, 164);
  EXPECT_EQ(r.inner.cells, 112);
}

// A single box exactly filling the south corridor has vertices only at its ends, so every cell
// of area 1 between them gets a false point at the middle of its inner edge, y = 0.8.
TEST(Evaluation, FalsePointsAppearForEmptyCells) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(0, 0, 0), Vec3(10, 1.6, 2.5))});
  const std::vector<AreaError> areas = ComputeBoundaryErrors(map, Truth());
  const AreaError& a1 = areas[kArea1];
  ASSERT_EQ(a1.cells, 40);
  EXPECT_EQ(a1.boundary_points, 2);  // the cells at x = 0 and x = 10
  EXPECT_EQ(a1.false_points, 38);
  EXPECT_FALSE(a1.cell_details.front().false_point);
  EXPECT_FALSE(a1.cell_details.back().false_point);
  EXPECT_NEAR(a1.cell_details.front().error, 0.0, 1e-12);
  for (int c = 1; c < 39; ++c) {
    const BoundaryCell& cell = a1.cell_details[c];
    EXPECT_TRUE(cell.false_point) << c;
    EXPECT_NEAR(cell.point.x(), (c + 0.5) * 0.25, 1e-12) << c;
    EXPECT_NEAR(cell.point.y(), 0.8, 1e-12) << c;
    EXPECT_NEAR(cell.error, 0.8, 1e-12) << c;
  }
  EXPECT_NEAR(a1.ssd, 38 * 0.64, 1e-9);
  EXPECT_NEAR(a1.mse, 38 * 0.64 / 40, 1e-12);
}

// The same corridor filled by 80 boxes of 0.125 m: a vertex on the wall in every 0.25 m cell of
// areas 1 (outer south) and 5 (inner south), so their error is zero.
TEST(Evaluation, CorridorFilledExactlyHasZeroBoundaryErrorAndAnalyticCoverage) {
  std::vector<Region> regions;
  for (int k = 0; k < 80; ++k) {
    regions.push_back(BoxRegion(Vec3(0.125 * k, 0, 0), Vec3(0.125 * (k + 1), 1.6, 2.5)));
  }
  const EvaluationReport r = Evaluate(MapOf(regions), Truth());
  for (int w : {kArea1, kArea5}) {
    const AreaError& a = r.areas[w];
    EXPECT_EQ(a.false_points, 0) << "area " << a.area;
    EXPECT_EQ(a.boundary_points, a.cells) << "area " << a.area;
    EXPECT_NEAR(a.ssd, 0.0, 1e-20) << "area " << a.area;
  }
  // Nothing of the boxes reaches the north half: areas 3 and 7 are all false points.
  EXPECT_EQ(r.areas[2].boundary_points, 0);
  EXPECT_EQ(r.areas[kArea7].boundary_points, 0);

  const double share = 10 * 1.6 * 2.5 / kFreeVolume;  // 40 m^3 of 137.525
  ExpectShare(r.volume.coverage, share, r.volume.coverage_samples_in_free, "coverage");
  // About 200k * 137.525 / 260 samples land in the free space.
  EXPECT_NEAR(r.volume.coverage_samples_in_free, 200000 * kFreeVolume / 260.0, 1000);
  EXPECT_NEAR(r.volume.coverage_stderr,
              std::sqrt(share * (1 - share) / r.volume.coverage_samples_in_free), 1e-4);
  EXPECT_NEAR(r.volume.union_volume, 40.0, 1e-9);  // boxes are their own bounding boxes
  EXPECT_EQ(r.volume.unsafe_share, 0.0);
  EXPECT_EQ(r.volume.deep_unsafe_share, 0.0);
}

// A box poking 0.5 m through the south outer wall (y < 0):
//
//    y = 1.0  +--------+           vertices at y = 1.0 fall in area 5 (0.6 from the block)
//             |        |
//    y = 0  ==|========|== wall    area 1: cells at x = 3.1 and 4.9 see the vertices at y = -0.5
//    y = -0.5 +--------+
//           x=3.1    x=4.9
// Unsafe share 0.5 / 1.5, deeper than 0.25: 0.25 / 1.5.
TEST(Evaluation, RegionThroughAWallGivesAnalyticUnsafeShares) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(3.1, -0.5, 0), Vec3(4.9, 1.0, 2.5))});
  const EvaluationReport r = Evaluate(map, Truth());
  const VolumeMetrics& v = r.volume;
  EXPECT_NEAR(v.union_volume, 1.8 * 1.5 * 2.5, 1e-9);
  ExpectShare(v.unsafe_share, 1.0 / 3.0, v.union_samples, "unsafe");
  ExpectShare(v.deep_unsafe_share, 1.0 / 6.0, v.union_samples, "deep unsafe");
  EXPECT_NEAR(v.unsafe_share_stderr, std::sqrt((1.0 / 3) * (2.0 / 3) / v.union_samples), 1e-5);
  EXPECT_NEAR(v.unsafe_volume, v.unsafe_share * v.union_volume, 1e-12);
  ExpectShare(v.coverage, 1.8 * 1.0 * 2.5 / kFreeVolume, v.coverage_samples_in_free, "coverage");

  const AreaError& a1 = r.areas[kArea1];
  EXPECT_EQ(a1.boundary_points, 2);
  EXPECT_EQ(a1.outside_points, 2);
  EXPECT_EQ(a1.false_points, 38);
  for (int c : {12, 19}) {  // 3.1 in [3.0, 3.25), 4.9 in [4.75, 5.0)
    EXPECT_FALSE(a1.cell_details[c].false_point) << c;
    EXPECT_NEAR(a1.cell_details[c].offset, -0.5, 1e-12) << c;
    EXPECT_NEAR(a1.cell_details[c].error, 0.5, 1e-12) << c;
  }
  EXPECT_NEAR(a1.ssd, 2 * 0.25 + 38 * 0.64, 1e-9);
  EXPECT_NEAR(a1.max_error, 0.8, 1e-12);
  const AreaError& a5 = r.areas[kArea5];
  EXPECT_EQ(a5.boundary_points, 2);
  EXPECT_EQ(a5.outside_points, 0);
  // Wall 5 runs from x = 8.5 to x = 1.6: t = 8.5 - x, cells of 6.9 / 28.
  const double cell5 = 6.9 / 28;
  for (double x : {3.1, 4.9}) {
    const BoundaryCell& c = a5.cell_details[static_cast<int>((8.5 - x) / cell5)];
    EXPECT_FALSE(c.false_point) << x;
    EXPECT_NEAR(c.error, 0.6, 1e-12) << x;
  }
}

// A leak 0.1 m into the block through its south face counts for area 5 only, not for the other
// block faces it is also "beyond".
TEST(Evaluation, LeakIsChargedToTheNearestWall) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(5.0, 1.0, 0.5), Vec3(5.5, 1.7, 1.0))});
  const EvaluationReport r = Evaluate(map, Truth());
  const AreaError& a5 = r.areas[kArea5];
  EXPECT_EQ(a5.outside_points, 2);
  const double cell5 = 6.9 / 28;
  for (double x : {5.0, 5.5}) {
    const BoundaryCell& c = a5.cell_details[static_cast<int>((8.5 - x) / cell5)];
    EXPECT_NEAR(c.offset, -0.1, 1e-12) << x;
  }
  for (int w : {kArea6, kArea7, kArea8}) EXPECT_EQ(r.areas[w].boundary_points, 0) << w;
  ExpectShare(r.volume.unsafe_share, 0.1 / 0.7, r.volume.union_samples, "unsafe");
  EXPECT_EQ(r.volume.deep_unsafe_share, 0.0);  // 0.1 < 0.25 everywhere
}

// Under the floor: the exact distance to the free space decides "deep".
TEST(Evaluation, DeepUnsafeUsesTheDistanceToTheFreeSpace) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(4, 0.2, -1.0), Vec3(5, 1.2, 0.5))});
  const VolumeMetrics v = ComputeVolumeMetrics(map, Truth());
  ExpectShare(v.unsafe_share, 1.0 / 1.5, v.union_samples, "unsafe");
  ExpectShare(v.deep_unsafe_share, 0.75 / 1.5, v.union_samples, "deep unsafe");
}

// Overlapping regions are counted once: identical triplets, a half overlap, and a polytope given
// without vertices (an octahedron |x - c|_1 <= 0.5, volume 4/3 * 0.5^3).
TEST(Evaluation, UnionVolumeIsUnbiasedUnderOverlap) {
  const Vec3 o(3, 0.2, 0.5);
  std::vector<Region> regions;
  for (int i = 0; i < 3; ++i) regions.push_back(BoxRegion(o, o + Vec3(1, 1, 1)));
  regions.push_back(BoxRegion(o + Vec3(0.5, 0, 0), o + Vec3(1.5, 1, 1)));
  Region octa;
  octa.polytope = Polytope::Box(Vec3(-1, -1, -1), Vec3(1, 1, 1));  // replaced below
  {
    Polytope::MatrixX3 A(8, 3);
    Eigen::VectorXd b(8);
    const Vec3 c(6.5, 0.8, 1.2);
    for (int i = 0; i < 8; ++i) {
      const Vec3 n(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
      A.row(i) = n.transpose();
      b(i) = 0.5 + n.dot(c);
    }
    octa.polytope = Polytope(A, b);
  }
  regions.push_back(octa);
  EvaluationOptions opt;
  opt.samples = 100000;
  const VolumeMetrics v = ComputeVolumeMetrics(MapOf(regions), Truth(), opt);
  const double expected = 1.5 + 4.0 / 3.0 * 0.125;
  EXPECT_GT(v.union_volume_stderr, 0.0);
  EXPECT_LT(v.union_volume_stderr, 0.02);
  EXPECT_NEAR(v.union_volume, expected, 3 * v.union_volume_stderr);
  EXPECT_EQ(v.regions_skipped, 0);
  EXPECT_EQ(v.unsafe_share, 0.0);
  // Coverage agrees: the union lies in the free space.
  EXPECT_NEAR(v.coverage, expected / kFreeVolume, 3 * v.coverage_stderr + 1e-12);
}

TEST(Evaluation, DeterministicGivenSeed) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(3.1, -0.5, 0), Vec3(4.9, 1.0, 2.5)),
                                  BoxRegion(Vec3(4, 0.5, 0.5), Vec3(7, 1.5, 2.0))});
  EvaluationOptions o;
  o.samples = 20000;
  const EvaluationReport a = Evaluate(map, Truth(), o), b = Evaluate(map, Truth(), o);
  EXPECT_EQ(a.volume.coverage, b.volume.coverage);
  EXPECT_EQ(a.volume.union_volume, b.volume.union_volume);
  EXPECT_EQ(a.volume.unsafe_share, b.volume.unsafe_share);
  EXPECT_EQ(ToJson(a), ToJson(b));
  o.seed = 2;
  const EvaluationReport c = Evaluate(map, Truth(), o);
  // Every figure equal by chance is practically impossible.
  EXPECT_FALSE(a.volume.coverage == c.volume.coverage &&
               a.volume.union_volume == c.volume.union_volume &&
               a.volume.unsafe_share == c.volume.unsafe_share &&
               a.volume.deep_unsafe_share == c.volume.deep_unsafe_share);
  EXPECT_EQ(a.outer.ssd, c.outer.ssd);  // the boundary metric is not random
}

// A map in another frame (y down, origin elsewhere) evaluates as the same map in the world's
// frame, through GroundTruth::map_from_world.
TEST(Evaluation, MapInAnotherFrameIsBroughtIntoTheWorldFrame) {
  const FreeSpaceMap map = MapOf({BoxRegion(Vec3(3.1, -0.5, 0), Vec3(4.9, 1.0, 2.5)),
                                  BoxRegion(Vec3(4, 0.5, 0.5), Vec3(7, 1.5, 2.0))});
  const SyntheticWorld w = MakeSquareLoopWorld();
  const Eigen::Isometry3d T = YDownMapFrame(w);
  GroundTruth truth = Truth();
  truth.map_from_world = T;
  FreeSpaceMap turned = map;
  for (Region& r : turned.regions) {
    // x_map = R x_world + t: A x_world <= b becomes (A R^T) x_map <= b + A R^T t.
    const Polytope::MatrixX3 A = r.polytope.A() * T.linear().transpose();
    const Eigen::VectorXd b = r.polytope.b() + A * T.translation();
    r.polytope = Polytope(A, b);
    r.seed = T * r.seed;
    for (Vec3& v : r.vertices) v = T * v;
  }
  EvaluationOptions o;
  o.samples = 20000;
  const EvaluationReport a = Evaluate(map, Truth(), o), b = Evaluate(turned, truth, o);
  EXPECT_GT(a.volume.coverage, 0.01);
  EXPECT_NEAR(b.volume.coverage, a.volume.coverage, 1e-3);
  EXPECT_NEAR(b.volume.union_volume, a.volume.union_volume, 1e-3 * a.volume.union_volume);
  EXPECT_NEAR(b.volume.unsafe_share, a.volume.unsafe_share, 1e-3);
  EXPECT_NEAR(b.all.ssd, a.all.ssd, 1e-9);
  EXPECT_EQ(b.all.boundary_points, a.all.boundary_points);
  // Without the frame, the turned map lies mostly outside the world: nothing matches.
  EXPECT_LT(Evaluate(turned, Truth(), o).volume.coverage, 0.5 * a.volume.coverage);
}

TEST(Evaluation, ReportFormats) {
  const SyntheticWorld world = MakeSquareLoopWorld();
  // A crude map: a 0.6 m cube around every 10th pose of the drive.
  std::vector<Region> regions;
  for (size_t k = 0; k < world.trajectory.size(); k += 10) {
    const Vec3 p = world.trajectory[k].position;
    regions.push_back(BoxRegion(p - Vec3(0.3, 0.3, 0.3), p + Vec3(0.3, 0.3, 0.3)));
  }
  EvaluationOptions o;
  o.samples = 20000;
  const EvaluationReport r = Evaluate(MapOf(regions), world.truth, o);
  EXPECT_EQ(r.world, "square_loop");
  EXPECT_EQ(r.vertices, 8 * r.regions);
  const nlohmann::json j = nlohmann::json::parse(ToJson(r));
  EXPECT_EQ(j["format"], "navspace.evaluation/1");
  EXPECT_EQ(j["boundary"]["areas"].size(), 8u);
  EXPECT_EQ(j["boundary"]["outer"]["ssd"].get<double>(), r.outer.ssd);
  EXPECT_EQ(j["volume"]["coverage"].get<double>(), r.volume.coverage);
  EXPECT_EQ(j["boundary"]["areas"][0]["cell_details"].size(),
            static_cast<size_t>(r.areas[0].cells));
  EXPECT_EQ(j["options"]["samples"].get<int>(), 20000);
  const std::string table = ToTable(r);
  EXPECT_NE(table.find("outer total"), std::string::npos);
  EXPECT_NE(table.find("inner total"), std::string::npos);
  EXPECT_NE(table.find("coverage"), std::string::npos);
  EXPECT_GT(r.volume.coverage, 0.0);
  EXPECT_LT(r.volume.coverage, 0.2);
}

}  // namespace
}  // namespace navspace
