#include "navspace/output/map_files.h"

#include <gtest/gtest.h>

#include "inflation/corridor_scene.h"
#include "navspace/core/error.h"
#include "navspace/render/top_view.h"
#include "test_util.h"

namespace navspace {
namespace {

TEST(MapFiles, RegionsJsonRoundTripIsExact) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  const FreeSpaceMap back = RegionsFromJson(RegionsToJson(map), "mem");
  ASSERT_EQ(back.regions.size(), map.regions.size());
  for (size_t i = 0; i < map.regions.size(); ++i) {
    EXPECT_EQ(back.regions[i].polytope.A(), map.regions[i].polytope.A());
    EXPECT_EQ(back.regions[i].polytope.b(), map.regions[i].polytope.b());
    EXPECT_EQ(back.regions[i].ellipsoid.C, map.regions[i].ellipsoid.C);
    EXPECT_EQ(back.regions[i].vertices, map.regions[i].vertices);
    EXPECT_EQ(back.regions[i].triangles, map.regions[i].triangles);
  }
  EXPECT_EQ(back.adjacency, map.adjacency);
  EXPECT_EQ(back.trajectory.size(), map.trajectory.size());
}

TEST(MapFiles, MalformedRegionsRejected) {
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson("{", "r.json"), InputError, "r.json: not valid JSON");
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson(R"({"format":"other/1","regions":[]})", "r.json"),
                                InputError, "expected 'navspace.regions/1'");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      RegionsFromJson(R"({"format":"navspace.regions/1","regions":[{"seed":[0,0],"A":[],"b":[]}]})", "r.json"),
      InputError, "region 0.seed");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadRegionsFile("/nonexistent/regions.json"), InputError,
                                "cannot open");
}

TEST(MapFiles, ReportNamesEveryOption) {
  const test::CorridorScene s = test::MakeCorridor(10, 1500);
  BuildReport rep;
  const BuildOptions o;
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory, o, &rep);
  const std::string json = BuildReportToJson(rep, o, map, "{}");
  for (const char* key : {"\"seed_spacing\": \"auto\"", "\"k_nearest\"", "\"margin\"",
                          "\"all_certified\": true", "\"per_region\"", "\"robot_radius\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

TEST(TopView, HullOfSquareAndSvgHasEveryRegion) {
  const Points sq = {Vec3(0, 0, 0), Vec3(1, 0, 5), Vec3(1, 1, 0), Vec3(0, 1, 2), Vec3(0.5, 0.5, 0)};
  EXPECT_EQ(ConvexHull2d(sq).size(), 4u);
  const test::CorridorScene s = test::MakeCorridor(11, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  const std::string svg = RenderTopViewSvg(map, s.points);
  size_t polygons = 0;
  for (size_t at = svg.find("<polygon"); at != std::string::npos; at = svg.find("<polygon", at + 1)) ++polygons;
  EXPECT_EQ(polygons, map.regions.size());
  EXPECT_EQ(svg.rfind("</svg>"), svg.size() - 7);
}

}  // namespace
}  // namespace navspace
