// A map folder holds everything the map holds: SaveMap then LoadMap gives back every field bit for
// bit (regions, adjacency, kept points, frontier walls, poses with orientation and time, up,
// floor, ceiling and tiles), and a folder that is incomplete or mixed is refused.
#include "navspace/output/map_folder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "corridor_scene.h"
#include "navspace/core/error.h"
#include "navspace/io/ply.h"
#include "navspace/output/map_files.h"
#include "navspace/pipeline/build.h"
#include "navspace/render/top_view.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

namespace fs = std::filesystem;

// Equal doubles, NaN equal to NaN (time stamps of inputs without them).
bool Same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void ExpectSameVertical(const VerticalEstimate& a, const VerticalEstimate& b) {
  EXPECT_EQ(a.up, b.up);
  EXPECT_EQ(a.up_source, b.up_source);
  EXPECT_EQ(a.floor_height, b.floor_height);
  EXPECT_EQ(a.ceiling_height, b.ceiling_height);
  EXPECT_EQ(a.floor_from_points, b.floor_from_points);
  EXPECT_EQ(a.ceiling_from_points, b.ceiling_from_points);
  EXPECT_EQ(a.floor_held, b.floor_held);
  EXPECT_EQ(a.ceiling_held, b.ceiling_held);
  EXPECT_EQ(a.floor_support, b.floor_support);
  EXPECT_EQ(a.ceiling_support, b.ceiling_support);
  EXPECT_EQ(a.path_min_height, b.path_min_height);
  EXPECT_EQ(a.path_max_height, b.path_max_height);
  EXPECT_EQ(a.tile_size, b.tile_size);
  EXPECT_EQ(a.tile_origin, b.tile_origin);
  ASSERT_EQ(a.tiles.size(), b.tiles.size());
  for (size_t k = 0; k < a.tiles.size(); ++k) {
    const VerticalEstimate::Tile &s = a.tiles[k], &t = b.tiles[k];
    EXPECT_EQ(s.i, t.i);
    EXPECT_EQ(s.j, t.j);
    EXPECT_EQ(s.floor_height, t.floor_height);
    EXPECT_EQ(s.ceiling_height, t.ceiling_height);
    EXPECT_EQ(s.floor_support, t.floor_support);
    EXPECT_EQ(s.ceiling_support, t.ceiling_support);
    EXPECT_EQ(s.min, t.min);
    EXPECT_EQ(s.max, t.max);
  }
}

// Every field of FreeSpaceMap, Region and Pose.
void ExpectSameMap(const FreeSpaceMap& a, const FreeSpaceMap& b) {
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t i = 0; i < a.regions.size(); ++i) {
    SCOPED_TRACE("region " + std::to_string(i));
    const Region &r = a.regions[i], &s = b.regions[i];
    EXPECT_EQ(r.id, s.id);
    EXPECT_EQ(r.seed, s.seed);
    EXPECT_EQ(r.path_length, s.path_length);
    EXPECT_EQ(r.polytope.A(), s.polytope.A());
    EXPECT_EQ(r.polytope.b(), s.polytope.b());
    EXPECT_EQ(r.ellipsoid.C, s.ellipsoid.C);
    EXPECT_EQ(r.ellipsoid.d, s.ellipsoid.d);
    EXPECT_EQ(r.vertices, s.vertices);
    EXPECT_EQ(r.triangles, s.triangles);
    EXPECT_EQ(r.status, s.status);
    EXPECT_EQ(r.iterations, s.iterations);
    EXPECT_EQ(r.obstacle_points, s.obstacle_points);
    EXPECT_EQ(r.contains_next_seed, s.contains_next_seed);
    EXPECT_EQ(r.certificate.points_checked, s.certificate.points_checked);
    EXPECT_EQ(r.certificate.segments_checked, s.certificate.segments_checked);
    EXPECT_EQ(r.certificate.violations, s.certificate.violations);
    EXPECT_EQ(r.certificate.min_point_clearance, s.certificate.min_point_clearance);
    EXPECT_EQ(r.time_s, s.time_s);
  }
  EXPECT_EQ(a.adjacency, b.adjacency);
  EXPECT_EQ(a.obstacles, b.obstacles);
  EXPECT_EQ(a.frontier_walls, b.frontier_walls);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const Pose &p = a.trajectory[i], &q = b.trajectory[i];
    EXPECT_TRUE(Same(p.timestamp, q.timestamp)) << "pose " << i;
    EXPECT_EQ(p.position, q.position) << "pose " << i;
    EXPECT_EQ(p.has_orientation, q.has_orientation) << "pose " << i;
    if (p.has_orientation) EXPECT_EQ(p.orientation.coeffs(), q.orientation.coeffs()) << i;
  }
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.up, b.up);
  ASSERT_EQ(a.vertical.has_value(), b.vertical.has_value());
  if (a.vertical) ExpectSameVertical(*a.vertical, *b.vertical);
}

// The built-in worlds under the occupied policy: kept points, frontier walls, oriented and timed
// poses, floor and ceiling, and in the high hall ceiling tiles of its own.
TEST(MapFolder, SaveAndLoadKeepEveryFieldOfTheBuiltInWorlds) {
  for (const char* name : {"square_loop", "high_hall"}) {
    SCOPED_TRACE(name);
    const SyntheticWorld w = MakeBuiltInWorld(name);
    // The square loop's floor held as a live map holds it: the flag comes back too.
    BuildOptions options;
    if (std::string(name) == "square_loop") options.vertical.held_floor_height = -0.01;
    const FreeSpaceMap map = BuildFreeSpace(w.map, w.trajectory, options);
    if (std::string(name) == "square_loop") EXPECT_TRUE(map.vertical->floor_held);
    ASSERT_GT(map.obstacles.size(), 1000u);
    ASSERT_GT(map.frontier_walls.size(), 100u);
    ASSERT_TRUE(map.vertical.has_value());
    ASSERT_TRUE(map.trajectory.front().has_orientation);
    EXPECT_EQ(map.up, map.vertical->up);
    if (std::string(name) == "high_hall") EXPECT_FALSE(map.vertical->tiles.empty());
    const std::string dir = test::ScratchDir(std::string("folder_") + name);
    const std::vector<std::string> written = SaveMap(map, dir);
    EXPECT_EQ(written, MapFiles());
    for (const std::string& f : written) EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
    ExpectSameMap(map, LoadMap(dir));
  }
}

// The free policy has no floor or ceiling but still an up; a trajectory of positions alone
// (no orientations, no time stamps) comes back so.
TEST(MapFolder, FreePolicyAndPositionOnlyPosesComeBackAsTheyWere) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop");
  Trajectory positions;
  for (const Pose& p : w.trajectory) {
    Pose q;
    q.position = p.position;
    positions.push_back(q);
  }
  BuildOptions o;
  o.unknown = UnknownPolicy::kFree;
  const FreeSpaceMap map = BuildFreeSpace(w.map.points, positions, o);
  ASSERT_FALSE(map.vertical.has_value());
  EXPECT_TRUE(map.frontier_walls.empty());
  EXPECT_GT(map.up.z(), 0.999);  // driven in the x-y plane, the floor below
  const std::string dir = test::ScratchDir("folder_free");
  SaveMap(map, dir);
  const FreeSpaceMap back = LoadMap(dir);
  ExpectSameMap(map, back);
  EXPECT_FALSE(back.trajectory.front().has_orientation);
  EXPECT_TRUE(std::isnan(back.trajectory.front().timestamp));
}

TEST(MapFolder, IncompleteOrMixedFoldersAreRefused) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  const std::string dir = test::ScratchDir("folder_bad");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir + "/none"), InputError, "no such map folder");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError, "regions.json: missing: not a map");
  SaveMap(map, dir);
  // The kept points of another map beside these regions.
  const Points other(map.obstacles.begin(), map.obstacles.begin() + 10);
  WritePlyPoints(dir + "/obstacles.ply", other);
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError,
                                "obstacles.ply: holds 10 points, regions.json counts [0-9]+: the "
                                "files come from different builds");
  fs::remove(dir + "/obstacles.ply");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError,
                                "obstacles.ply: missing: regions.json counts [0-9]+ obstacle");
  // regions.json alone, as other tools (or hands) write it: no count, no obstacles.
  test::WriteFile(dir + "/regions.json",
                  "{\"format\": \"navspace.regions/1\", \"regions\": [{\"seed\": [0, 0, 0], "
                  "\"A\": [[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]], "
                  "\"b\": [1,1,1,1,1,1]}]}");
  const FreeSpaceMap hand = LoadMap(dir);
  EXPECT_EQ(hand.regions.size(), 1u);
  EXPECT_TRUE(hand.obstacles.empty());
  EXPECT_EQ(hand.up, Vec3::UnitZ());
  // A bad field of the new parts names itself.
  test::WriteFile(dir + "/regions.json",
                  "{\"format\": \"navspace.regions/1\", \"regions\": [], "
                  "\"frontier_walls\": [[0, 0, 0, 1, 1]]}");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError,
                                "frontier_walls\\[0\\] must be \\[ax, ay, az, bx, by, bz\\]");
  test::WriteFile(dir + "/regions.json",
                  "{\"format\": \"navspace.regions/1\", \"regions\": [], \"trajectory\": "
                  "[[0,0,0]], \"trajectory_orientations\": [[0, 0, 0, 2]]}");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError,
                                "trajectory_orientations\\[0\\] is not a unit quaternion");
  test::WriteFile(dir + "/regions.json",
                  "{\"format\": \"navspace.regions/1\", \"regions\": [], \"up\": [0, 0, 2]}");
  NAVSPACE_EXPECT_THROW_MESSAGE(LoadMap(dir), InputError, "'up' must be a unit vector");
}

// A map that cannot be saved loses nothing: the folder keeps the map it held.
TEST(MapFolder, SaveFailuresAreClearAndKeepTheOldMap) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  const std::string dir = test::ScratchDir("folder_save");
  SaveMap(map, dir);
  FreeSpaceMap broken = map;
  broken.obstacles.front().x() = std::nan("");
  EXPECT_THROW(SaveMap(broken, dir), InputError);
  ExpectSameMap(map, LoadMap(dir));
  test::WriteFile(dir + "/a_file", "x");
  NAVSPACE_EXPECT_THROW_MESSAGE(SaveMap(map, dir + "/a_file"), OutputError, "a_file");
  NAVSPACE_EXPECT_THROW_MESSAGE(SaveMap(map, ""), OutputError, "empty");
}

// The top view looks along the map's up: the same scene in a y-down frame (as KITTI and ORB-SLAM
// give it) draws the same picture, not a side view.
TEST(TopView, LooksAlongTheMapsUp) {
  const test::CorridorScene s = test::MakeCorridor(9, 1500);
  const FreeSpaceMap map = BuildFreeSpace(s.points, s.trajectory);
  // (x, y, z) -> (x, -z, y): z up becomes -y up, exactly (no rounding).
  auto turn = [](const Vec3& p) { return Vec3(p.x(), -p.z(), p.y()); };
  FreeSpaceMap turned = map;
  turned.up = Vec3(0.0, -1.0, 0.0);
  // Both drawn exactly along their axis.
  FreeSpaceMap upright = map;
  upright.up = Vec3::UnitZ();
  for (Region& r : turned.regions) {
    r.seed = turn(r.seed);
    for (Vec3& v : r.vertices) v = turn(v);
  }
  for (Vec3& p : turned.obstacles) p = turn(p);
  for (Segment& g : turned.frontier_walls) g = {turn(g.a), turn(g.b)};
  for (Pose& p : turned.trajectory) p.position = turn(p.position);
  Points raw_turned;
  for (const Vec3& p : s.points) raw_turned.push_back(turn(p));
  const std::regex legend_up("up = \\([^)]*\\)");
  const std::string a = std::regex_replace(RenderTopViewSvg(upright, s.points), legend_up, "");
  const std::string b = std::regex_replace(RenderTopViewSvg(turned, raw_turned), legend_up, "");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, b);
  // Looking down z at the turned map would see it edge-on: a different picture.
  FreeSpaceMap side = turned;
  side.up = Vec3::UnitZ();
  EXPECT_NE(std::regex_replace(RenderTopViewSvg(side, raw_turned), legend_up, ""), a);
}

}  // namespace
}  // namespace navspace
