// The one error policy (core/error.h), function by function: a caller's mistake throws InputError,
// OptionError or OutputError naming it; queries answer a non-finite point as "in no region" and
// never throw; planning without a path is a result.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "navspace/core/error.h"
#include "navspace/geometry/polytope.h"
#include "navspace/geometry/vertices.h"
#include "navspace/inflation/iris.h"
#include "navspace/io/atomic_file.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"
#include "navspace/seeding/seeds.h"
#include "test_util.h"

namespace navspace {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

FreeSpaceMap TwoBoxes() {
  FreeSpaceMap map;
  for (double x0 : {0.0, 0.8}) {
    Region r;
    r.id = static_cast<int>(map.regions.size());
    r.polytope = Polytope::Box(Vec3(x0, 0, 0), Vec3(x0 + 1, 1, 1));
    r.ellipsoid.d = Vec3(x0 + 0.5, 0.5, 0.5);
    r.ellipsoid.C = 0.1 * Mat3::Identity();
    r.vertices = ComputePolytopeMesh(r.polytope, r.ellipsoid.d).vertices;
    map.regions.push_back(r);
  }
  map.adjacency = {{0, 1}};
  return map;
}

TEST(ErrorPolicy, QueriesOnANonFinitePointAnswerNoRegionAndNeverThrow) {
  const FreeSpaceMap map = TwoBoxes();
  const RegionIndex index(map.regions);
  ASSERT_TRUE(index.Contains(Vec3(0.5, 0.5, 0.5)));
  for (const Vec3& bad :
       {Vec3(kNaN, 0.5, 0.5), Vec3(0.5, std::numeric_limits<double>::infinity(), 0.5)}) {
    EXPECT_EQ(index.Find(bad), -1);
    EXPECT_FALSE(index.Contains(bad));
    EXPECT_EQ(index.Clearance(bad), -std::numeric_limits<double>::infinity());
    const NearestRegion n = index.Nearest(bad);
    EXPECT_EQ(n.region, -1);
    EXPECT_TRUE(std::isinf(n.distance));
    EXPECT_FALSE(index.SegmentInside(Vec3(0.5, 0.5, 0.5), bad));
    EXPECT_FALSE(index.SegmentInside(bad, Vec3(0.5, 0.5, 0.5)));
    EXPECT_FALSE(index.Cover(bad, Vec3(0.5, 0.5, 0.5)).whole());
  }
}

TEST(ErrorPolicy, PlanningWithoutAPathIsAResultAndNonFiniteEndsThrow) {
  const FreeSpaceMap map = TwoBoxes();
  auto index = std::make_shared<RegionIndex>(map.regions);
  const RegionGraph graph(map, index);
  EXPECT_TRUE(graph.Plan(Vec3(0.1, 0.5, 0.5), Vec3(1.7, 0.5, 0.5)).solved());
  EXPECT_EQ(graph.Plan(Vec3(0.1, 0.5, 0.5), Vec3(9, 9, 9)).status, PlanStatus::kGoalOutside);
  NAVSPACE_EXPECT_THROW_MESSAGE(graph.Plan(Vec3(kNaN, 0, 0), Vec3(0.5, 0.5, 0.5)), InputError,
                                "finite");
}

TEST(ErrorPolicy, ARegionGraphRefusesAMissingOrForeignIndex) {
  const FreeSpaceMap map = TwoBoxes();
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionGraph(map, nullptr), InputError, "index is null");
  FreeSpaceMap one = map;
  one.regions.pop_back();
  one.adjacency.clear();
  auto other = std::make_shared<RegionIndex>(one.regions);
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionGraph(map, other), InputError, "holds 1 regions, the map 2");
}

TEST(ErrorPolicy, GeometryOfBadInputThrowsInputError) {
  Polytope::MatrixX3 A(1, 3);
  A << 0, 0, 0;
  NAVSPACE_EXPECT_THROW_MESSAGE(Polytope(A, Eigen::VectorXd::Ones(1)), InputError, "row 0");
  Polytope P = Polytope::Box(Vec3::Zero(), Vec3::Ones());
  EXPECT_THROW(P.AddFace(Vec3(kNaN, 0, 0), 1.0), InputError);
  // A half space is unbounded; an interior point outside is not an interior point.
  Polytope half;
  half.AddFace(Vec3::UnitX(), 1.0);
  EXPECT_THROW(ComputePolytopeMesh(half, Vec3::Zero()), InputError);
  EXPECT_THROW(ComputePolytopeMesh(P, Vec3::Constant(2.0)), InputError);
  // Still catchable as std::invalid_argument, as before.
  EXPECT_THROW(ComputePolytopeMesh(P, Vec3::Constant(2.0)), std::invalid_argument);
}

TEST(ErrorPolicy, InflationAndSeedingRefuseWhatTheyCannotStartFrom) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const Points pts = {Vec3(0.5, 0, 0)};
  NAVSPACE_EXPECT_THROW_MESSAGE(InflateRegion(Vec3(2, 0, 0), nullptr, box, pts, pts), InputError,
                                "strictly inside its bounds");
  InflationOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(InflateRegion(Vec3::Zero(), nullptr, box, pts, pts, bad), OptionError);
  Trajectory t(2);
  t[1].position = Vec3(1, 0, 0);
  for (double spacing : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(PlaceSeeds(t, spacing), OptionError) << spacing;
  }
}

TEST(ErrorPolicy, WriteFailuresAreOutputErrors) {
  const std::string dir = test::ScratchDir("error_policy");
  try {
    WriteTextFileAtomically(dir + "/missing/folder/x.txt", "x");
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    EXPECT_EQ(e.path(), dir + "/missing/folder/x.txt");
  }
}

}  // namespace
}  // namespace navspace
