// ResolveOptions: the one place auto lengths become numbers, what a build reports as resolved,
// and which lengths LengthsFromData names as taken from the data.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "navspace/core/error.h"
#include "navspace/output/map_files.h"
#include "navspace/pipeline/build.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

MapScale Scale() {
  MapScale s;
  s.local = 2.0;
  s.spread = 3.0;
  s.extent = 100.0;
  s.height = 4.0;
  return s;
}

TEST(ResolveOptions, AutoLengthsFollowTheScaleUnderTheOccupiedPolicy) {
  const BuildOptions r = ResolveOptions(BuildOptions(), Scale());
  EXPECT_DOUBLE_EQ(*r.seed_spacing, 0.35 * 2.0);
  EXPECT_DOUBLE_EQ(*r.box_half_extent, 6.0);  // max(3 local, spread, 1.5 spacing, height)
  EXPECT_DOUBLE_EQ(*r.filters.trajectory_distance, 9.0);
  EXPECT_DOUBLE_EQ(*r.filters.swept_radius, 1.0);  // 0.5 local under the occupied policy
  EXPECT_DOUBLE_EQ(*r.vertical.plane_tolerance, 0.3);
  EXPECT_DOUBLE_EQ(*r.vertical.height_cap, 4.5);
  EXPECT_DOUBLE_EQ(*r.vertical.tile_size, 4.8);
  EXPECT_DOUBLE_EQ(*r.observed_free.cell_size, 0.5);
  EXPECT_DOUBLE_EQ(*r.observed_free.min_ray_stop, 0.5);
  EXPECT_DOUBLE_EQ(*r.observed_free.viewer_spacing, 0.5);
  EXPECT_DOUBLE_EQ(*r.observed_free.max_range, 12.0);
  EXPECT_DOUBLE_EQ(r.observed_free.swept_radius, 1.0);
  EXPECT_GE(r.num_threads, 1);
  EXPECT_EQ(r.observed_free.num_threads, r.num_threads);
  // The height of the map can set the box; the extent caps it.
  MapScale tall = Scale();
  tall.height = 40.0;
  EXPECT_DOUBLE_EQ(*ResolveOptions(BuildOptions(), tall).box_half_extent, 40.0);
  tall.extent = 25.0;
  EXPECT_DOUBLE_EQ(*ResolveOptions(BuildOptions(), tall).box_half_extent, 25.0);
}

TEST(ResolveOptions, WhatABuildDoesNotUseStaysUnset) {
  BuildOptions o;
  o.unknown = UnknownPolicy::kFree;
  const BuildOptions r = ResolveOptions(o, Scale());
  EXPECT_DOUBLE_EQ(*r.seed_spacing, 2.0);
  EXPECT_DOUBLE_EQ(*r.filters.swept_radius, 0.5);  // 0.25 local
  EXPECT_FALSE(r.vertical.plane_tolerance);
  EXPECT_FALSE(r.observed_free.cell_size);
  EXPECT_FALSE(r.observed_free.max_range);
  o.filters.trajectory_filter = o.filters.clearance_filter = false;
  const BuildOptions off = ResolveOptions(o, Scale());
  EXPECT_FALSE(off.filters.trajectory_distance);
  EXPECT_FALSE(off.filters.swept_radius);
  // Floor and ceiling given: nothing vertical is fitted, no vertical length used.
  BuildOptions heights;
  heights.vertical.floor_height = 0.0;
  heights.vertical.ceiling_height = 2.0;
  const BuildOptions h = ResolveOptions(heights, Scale());
  EXPECT_FALSE(h.vertical.plane_tolerance);
  EXPECT_FALSE(h.vertical.tile_size);
}

TEST(ResolveOptions, GivenLengthsStayAndResolvingTwiceChangesNothing) {
  BuildOptions o;
  o.seed_spacing = 0.25;
  o.filters.swept_radius = 0.125;
  o.observed_free.cell_size = 0.1;
  const BuildOptions r = ResolveOptions(o, Scale());
  EXPECT_EQ(*r.seed_spacing, 0.25);
  EXPECT_EQ(*r.filters.swept_radius, 0.125);
  EXPECT_EQ(r.observed_free.swept_radius, 0.125);
  EXPECT_EQ(*r.observed_free.cell_size, 0.1);
  EXPECT_EQ(*r.observed_free.min_ray_stop, 0.1);  // follows the given cell
  const BuildOptions again = ResolveOptions(r, Scale());
  EXPECT_EQ(again.box_half_extent, r.box_half_extent);
  EXPECT_EQ(again.vertical.tile_size, r.vertical.tile_size);
  EXPECT_EQ(again.observed_free.max_range, r.observed_free.max_range);
  EXPECT_TRUE(LengthsFromData(r).empty());
}

TEST(ResolveOptions, RefusesABoxBeyondTheMapAndInvalidOptions) {
  BuildOptions o;
  o.box_half_extent = 101.0;
  NAVSPACE_EXPECT_THROW_MESSAGE(ResolveOptions(o, Scale()), OptionError,
                                "box_half_extent = 101. .*at most the extent of the map points");
  BuildOptions bad;
  bad.seed_spacing = -1.0;
  EXPECT_THROW(ResolveOptions(bad, Scale()), OptionError);
}

TEST(LengthsFromData, NamesExactlyTheAutoLengthsABuildUses) {
  EXPECT_EQ(LengthsFromData(BuildOptions()),
            (std::vector<std::string>{
                "seed_spacing", "box_half_extent", "filters.trajectory_distance",
                "filters.swept_radius", "vertical.plane_tolerance", "vertical.height_cap",
                "vertical.tile_size", "observed_free.cell_size", "observed_free.min_ray_stop",
                "observed_free.viewer_spacing", "observed_free.max_range"}));
  BuildOptions free;
  free.unknown = UnknownPolicy::kFree;
  free.filters.trajectory_filter = free.filters.clearance_filter = false;
  EXPECT_EQ(LengthsFromData(free), (std::vector<std::string>{"seed_spacing", "box_half_extent"}));
  // A given cell carries min_ray_stop and viewer_spacing with it.
  BuildOptions cell;
  cell.observed_free.cell_size = 0.2;
  const std::vector<std::string> names = LengthsFromData(cell);
  EXPECT_EQ(std::count(names.begin(), names.end(), "observed_free.min_ray_stop"), 0);
  EXPECT_EQ(std::count(names.begin(), names.end(), "observed_free.max_range"), 1);
}

// A build reports the options it ran with: ResolveOptions of the given ones at the map's scale,
// and report.json holds them whole, every length a number.
TEST(ResolveOptions, ABuildReportsWhatItResolved) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  for (const UnknownPolicy policy : {UnknownPolicy::kOccupied, UnknownPolicy::kFree}) {
    BuildOptions o;
    o.unknown = policy;
    BuildReport report;
    const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, o, &report);
    const BuildOptions expected = ResolveOptions(o, report.scale);
    EXPECT_EQ(report.options.seed_spacing, expected.seed_spacing);
    EXPECT_EQ(report.options.box_half_extent, expected.box_half_extent);
    EXPECT_EQ(report.options.filters.swept_radius, expected.filters.swept_radius);
    EXPECT_EQ(report.options.observed_free.max_range, expected.observed_free.max_range);
    EXPECT_EQ(report.options.vertical.tile_size, expected.vertical.tile_size);
    EXPECT_EQ(policy == UnknownPolicy::kOccupied, report.scale.height > 0.0);
    const nlohmann::json j = nlohmann::json::parse(BuildReportToJson(report, o, map, "{}"));
    EXPECT_EQ(j["options"]["seed_spacing"], "auto");
    EXPECT_EQ(j["resolved"]["seed_spacing"].get<double>(), *report.options.seed_spacing);
    EXPECT_EQ(j["resolved"]["filters"]["swept_radius"].get<double>(),
              *report.options.filters.swept_radius);
    EXPECT_EQ(j["resolved"]["scale"]["local"].get<double>(), report.scale.local);
    EXPECT_EQ(j["resolved"].dump().find("\"auto\""), std::string::npos) << j["resolved"].dump();
    if (policy == UnknownPolicy::kOccupied) {
      EXPECT_EQ(j["resolved"]["observed_free"]["cell_size"].get<double>(),
                *report.options.observed_free.cell_size);
      EXPECT_EQ(j["resolved"]["vertical"]["plane_tolerance"].get<double>(),
                *report.options.vertical.plane_tolerance);
    } else {
      EXPECT_TRUE(j["resolved"]["observed_free"]["cell_size"].is_null());
    }
  }
}

}  // namespace
}  // namespace navspace
