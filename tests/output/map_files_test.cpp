#include "navspace/output/map_files.h"
#include "navspace/pipeline/build.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <limits>

#include "corridor_scene.h"
#include "navspace/core/error.h"
#include "navspace/render/top_view.h"
#include "output/json_writer_internal.h"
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
  ASSERT_EQ(back.trajectory.size(), map.trajectory.size());
  for (size_t i = 0; i < map.trajectory.size(); ++i) {
    EXPECT_EQ(back.trajectory[i].position, map.trajectory[i].position);
  }
}

// The streaming writer regions.json is written with: valid JSON that reads back to the same
// values, doubles exactly (whole ones still floats), NaN and infinities as null (as nlohmann
// writes them), strings escaped.
TEST(MapFiles, JsonWriterWritesWhatReadsBackExactly) {
  using Layout = internal::JsonWriter::Layout;
  const std::vector<double> numbers = {
      0.0,         -0.0, 1.0,    -3.0, 0.1, 1.0 / 3.0, 1e-300, 5e-324, 1.7976931348623157e308,
      123456789.0, 1e21, -2.5e-7};
  internal::JsonWriter w;
  w.BeginObject();
  w.Key("numbers");
  w.BeginArray();
  for (const double v : numbers) w.Number(v);
  w.EndArray();
  w.Key("not finite");
  w.BeginArray();
  w.Number(std::nan(""));
  w.Number(std::numeric_limits<double>::infinity());
  w.EndArray();
  w.Key("nested");
  w.BeginArray(Layout::kLines);
  w.Vector3(Vec3(1.5, -2.0, 3.25));
  w.BeginObject();
  w.EndObject();
  w.BeginArray();
  w.EndArray();
  w.BeginObject();
  w.Key("int");
  w.Integer(-9007199254740993LL);
  w.Key("yes");
  w.Bool(true);
  w.Key("none");
  w.Null();
  w.EndObject();
  w.EndArray();
  w.Key("text \"quoted\"");
  w.String("back\\slash, tab\t, newline\n, \x01");
  w.Key("raw");
  w.Raw(R"({"a": [1, 2]})");
  w.EndObject();
  const std::string text = w.Finish();
  const nlohmann::json j = nlohmann::json::parse(text);
  ASSERT_EQ(j["numbers"].size(), numbers.size());
  for (size_t i = 0; i < numbers.size(); ++i) {
    EXPECT_TRUE(j["numbers"][i].is_number_float()) << i;
    EXPECT_EQ(j["numbers"][i].get<double>(), numbers[i]) << i;
  }
  EXPECT_TRUE(std::signbit(j["numbers"][1].get<double>()));
  EXPECT_TRUE(j["not finite"][0].is_null());
  EXPECT_TRUE(j["not finite"][1].is_null());
  EXPECT_EQ(j["nested"][0], nlohmann::json::parse("[1.5, -2.0, 3.25]"));
  EXPECT_TRUE(j["nested"][1].is_object() && j["nested"][1].empty());
  EXPECT_TRUE(j["nested"][2].is_array() && j["nested"][2].empty());
  EXPECT_EQ(j["nested"][3]["int"].get<long long>(), -9007199254740993LL);
  EXPECT_EQ(j["nested"][3]["yes"], true);
  EXPECT_TRUE(j["nested"][3]["none"].is_null());
  EXPECT_EQ(j["text \"quoted\""], "back\\slash, tab\t, newline\n, \x01");
  EXPECT_EQ(j["raw"]["a"][1], 2);
  EXPECT_EQ(text.back(), '\n');
}

TEST(MapFiles, MalformedRegionsRejected) {
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson("{", "r.json"), InputError,
                                "r.json: not valid JSON");
  // A number beyond the doubles is nlohmann's out_of_range, not a parse_error (found by fuzzing).
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson("{\"format\": 1e999}", "r.json"), InputError,
                                "r.json: not valid JSON: .*number overflow");
  // A field of the wrong kind is nlohmann's type_error from a typed read (found by fuzzing).
  NAVSPACE_EXPECT_THROW_MESSAGE(
      RegionsFromJson("{\"format\": \"navspace.regions/1\", \"margin\": \"0.1\", \"regions\": []}",
                      "r.json"),
      InputError, "r.json: malformed regions file: .*type must be number");
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson(R"({"format":"other/1","regions":[]})", "r.json"),
                                InputError, "expected 'navspace.regions/1'");
  NAVSPACE_EXPECT_THROW_MESSAGE(
      RegionsFromJson(R"({"format":"navspace.regions/1","regions":[{"seed":[0,0],"A":[],"b":[]}]})",
                      "r.json"),
      InputError, "region 0.seed");
  NAVSPACE_EXPECT_THROW_MESSAGE(ReadRegionsFile("/nonexistent/regions.json"), InputError,
                                "cannot open");
}

// A hand-edited or damaged regions.json is refused with the region and the reason: the planners
// and the certificate trust what it says.
TEST(MapFiles, InconsistentRegionsRejected) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  ASSERT_GE(map.regions.size(), 2u);
  const nlohmann::json good = nlohmann::json::parse(RegionsToJson(map));
  EXPECT_EQ(RegionsFromJson(good.dump(), "r.json").regions.size(), map.regions.size());
  auto expect_refused = [&](const std::function<void(nlohmann::json&)>& edit,
                            const std::string& message) {
    nlohmann::json j = good;
    edit(j);
    NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson(j.dump(), "r.json"), InputError, message);
  };
  // Unbounded: every face whose normal points up dropped.
  expect_refused(
      [](nlohmann::json& j) {
        nlohmann::json& r = j["regions"][1];
        nlohmann::json A = nlohmann::json::array(), b = nlohmann::json::array();
        for (size_t i = 0; i < r["A"].size(); ++i) {
          if (r["A"][i][2].get<double>() <= 0.0) {
            A.push_back(r["A"][i]);
            b.push_back(r["b"][i]);
          }
        }
        r["A"] = A;
        r["b"] = b;
      },
      "region 1: A and b do not bound a region");
  // Empty: a face moved behind its opposite.
  expect_refused(
      [](nlohmann::json& j) {
        nlohmann::json& r = j["regions"][0];
        r["A"].push_back({0.0, 0.0, 1.0});
        r["b"].push_back(-1e6);
      },
      "region 0: A and b leave no interior");
  // A face moved outwards: the listed vertices no longer match (the region grew unchecked).
  expect_refused(
      [](nlohmann::json& j) {
        nlohmann::json& r = j["regions"][0];
        for (auto& b : r["b"]) b = b.get<double>() + 0.5;
      },
      "region 0.vertices: A and b have a vertex at");
  // A face moved inwards: listed vertices outside.
  expect_refused(
      [](nlohmann::json& j) {
        nlohmann::json& r = j["regions"][1];
        r["b"][0] = r["b"][0].get<double>() - 0.01;
      },
      "region 1.vertices: \\(.* lies outside A x <= b");
  expect_refused([](nlohmann::json& j) { j["regions"][0]["b"][2] = 1e308; },
                 "region 0.b: entry 2 is not finite or beyond");
  expect_refused(
      [](nlohmann::json& j) {
        j["regions"][0]["seed"] = {1e6, 0, 0};
      },
      "region 0: its seed \\(1e\\+06, 0, 0\\) lies outside it");
  expect_refused(
      [](nlohmann::json& j) {
        j["regions"][0]["seed"] = {0, 0, nullptr};
      },
      "region 0.seed' must be an array of 3 numbers");
  expect_refused(
      [](nlohmann::json& j) {
        auto& C = j["regions"][0]["ellipsoid"]["C"];
        for (auto& row : C)
          for (auto& c : row) c = c.get<double>() * 3.0;
      },
      "region 0.ellipsoid: reaches");
  expect_refused(
      [](nlohmann::json& j) {
        j["regions"][0]["ellipsoid"]["C"][0] = {0, 0, 0};
      },
      "positive definite");
  expect_refused([](nlohmann::json& j) { j["margin"] = -1; }, "margin must be finite and >= 0");
  expect_refused(
      [](nlohmann::json& j) {
        j["adjacency"].push_back({1, 1});
      },
      "adjacency pairs region 1 with itself");
  // Without vertices and ellipsoid (optional), the rest is still checked.
  nlohmann::json bare = good;
  for (auto& r : bare["regions"]) {
    r.erase("vertices");
    r.erase("triangles");
    r.erase("ellipsoid");
  }
  const FreeSpaceMap filled = RegionsFromJson(bare.dump(), "r.json");
  ASSERT_EQ(filled.regions.size(), map.regions.size());
  for (size_t i = 0; i < map.regions.size(); ++i) {
    EXPECT_EQ(filled.regions[i].vertices.size(), map.regions[i].vertices.size());
    EXPECT_TRUE(filled.regions[i].polytope.Contains(filled.regions[i].ellipsoid.d));
    EXPECT_GT(filled.regions[i].ellipsoid.Volume(), 0.0);
  }
  // And what is filled in writes and reads back.
  EXPECT_EQ(RegionsFromJson(RegionsToJson(filled), "again.json").regions.size(),
            map.regions.size());
  bare["regions"][0]["seed"] = {1e6, 0, 0};
  NAVSPACE_EXPECT_THROW_MESSAGE(RegionsFromJson(bare.dump(), "r.json"), InputError,
                                "lies outside it");
}

// The checks are relative: the same map scaled far down, far up and moved far off still loads.
TEST(MapFiles, RegionChecksHoldAtEveryScale) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  for (const auto& [scale, offset] :
       {std::pair{1e-5, 0.0}, std::pair{1e9, 0.0}, std::pair{1.0, 1e7}}) {
    SCOPED_TRACE("scale " + std::to_string(scale) + ", offset " + std::to_string(offset));
    Points pts = s.points;
    Trajectory traj = s.trajectory;
    for (Vec3& p : pts) p = p * scale + Vec3::Constant(offset);
    for (Pose& p : traj) p.position = p.position * scale + Vec3::Constant(offset);
    const FreeSpaceMap map = BuildFreeSpace(pts, traj);
    ASSERT_FALSE(map.regions.empty()) << scale << " " << offset;
    FreeSpaceMap back;
    try {
      back = RegionsFromJson(RegionsToJson(map), "r.json");
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
    EXPECT_EQ(back.regions.size(), map.regions.size());
  }
}

TEST(MapFiles, ReportNamesEveryOption) {
  const test::CorridorScene s = test::MakeCorridor(10, 1500);
  BuildReport rep;
  const BuildOptions o;
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory, o, &rep);
  const std::string json = BuildReportToJson(rep, o, map, "{}");
  for (const char* key : {"\"seed_spacing\": \"auto\"", "\"k_nearest\"", "\"margin\"",
                          "\"all_certified\": true", "\"per_region\"", "\"swept_radius\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  // The per-seed work: every seed solved, at least one round and Newton step each.
  const nlohmann::json work = nlohmann::json::parse(json).at("seed_work");
  EXPECT_EQ(work.at("seeds").get<int>(), rep.seeds);
  EXPECT_GE(work.at("rounds").get<long>(), rep.seeds);
  EXPECT_GE(work.at("newton_iterations").get<long>(), work.at("rounds").get<long>());
  EXPECT_GT(work.at("obstacles_tested").get<long>(), 0);
  EXPECT_GT(work.at("inflate_s").get<double>(), 0.0);
}

TEST(TopView, HullOfSquareAndSvgHasEveryRegion) {
  const std::vector<Eigen::Vector2d> sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}};
  EXPECT_EQ(ConvexHull2d(sq).size(), 4u);
  const test::CorridorScene s = test::MakeCorridor(11, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  const std::string svg = RenderTopViewSvg(map, s.points);
  size_t polygons = 0;
  for (size_t at = svg.find("<polygon"); at != std::string::npos; at = svg.find("<polygon", at + 1))
    ++polygons;
  EXPECT_EQ(polygons, map.regions.size());
  EXPECT_EQ(svg.rfind("</svg>"), svg.size() - 7);
}

}  // namespace
}  // namespace navspace
