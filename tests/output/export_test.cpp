// The exports for navigation stacks: the occupancy grid read back by a reader written to the ROS
// map_server spec (YAML keys, PGM, thresholds, the bottom row first), with every free cell inside
// the regions and every kept point's cell occupied; the per-region OBJ; the overlap graph JSON.
#include "navspace/output/export.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "navspace/core/error.h"
#include "navspace/pipeline/build.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What map_server (ROS 1 map_server's image_loader, Nav2's map_io) does with a map YAML and its
// image, written from the spec: keys image, resolution, origin [x, y, yaw], negate,
// occupied_thresh, free_thresh, mode; p = (255 - value) / 255 (negate 0); trinary: p >
// occupied_thresh occupied (100), p < free_thresh free (0), otherwise unknown (-1); the image's
// top row is the map's last row.
struct MapServerMap {
  int width = 0, height = 0;
  double resolution = 0.0, origin_x = 0.0, origin_y = 0.0, yaw = 0.0;
  std::vector<int> data;  // row-major from the bottom-left cell
};

MapServerMap LoadAsMapServer(const fs::path& yaml_path) {
  std::map<std::string, std::string> keys;
  std::istringstream yaml(Slurp(yaml_path));
  for (std::string line; std::getline(yaml, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) throw std::runtime_error("yaml line without ':': " + line);
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    keys[line.substr(0, colon)] = value;
  }
  for (const char* k :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}) {
    if (!keys.count(k)) throw std::runtime_error(std::string("yaml without ") + k);
  }
  MapServerMap m;
  m.resolution = std::stod(keys["resolution"]);
  {
    std::string o = keys["origin"];
    for (char& c : o) {
      if (c == '[' || c == ']' || c == ',') c = ' ';
    }
    std::istringstream in(o);
    in >> m.origin_x >> m.origin_y >> m.yaw;
  }
  const bool negate = std::stoi(keys["negate"]) != 0;
  const double occ = std::stod(keys["occupied_thresh"]), fre = std::stod(keys["free_thresh"]);
  EXPECT_EQ(keys["mode"], "trinary");

  const std::string pgm = Slurp(yaml_path.parent_path() / keys["image"]);
  std::istringstream in(pgm);
  auto token = [&]() {
    std::string t;
    while (in >> t) {
      if (t[0] != '#') return t;
      std::string rest;
      std::getline(in, rest);
    }
    throw std::runtime_error("pgm header cut short");
  };
  if (token() != "P5") throw std::runtime_error("not a binary PGM");
  m.width = std::stoi(token());
  m.height = std::stoi(token());
  const int maxval = std::stoi(token());
  EXPECT_EQ(maxval, 255);
  in.get();  // the one whitespace byte before the raster
  std::vector<unsigned char> raster(static_cast<size_t>(m.width) * m.height);
  in.read(reinterpret_cast<char*>(raster.data()), static_cast<std::streamsize>(raster.size()));
  if (in.gcount() != static_cast<std::streamsize>(raster.size())) {
    throw std::runtime_error("pgm raster cut short");
  }
  m.data.resize(raster.size());
  for (int j = 0; j < m.height; ++j) {
    for (int i = 0; i < m.width; ++i) {
      const double v = raster[static_cast<size_t>(j) * m.width + i];
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      m.data[static_cast<size_t>(m.height - 1 - j) * m.width + i] = p > occ   ? 100
                                                                    : p < fre ? 0
                                                                              : -1;
    }
  }
  return m;
}

// True iff a ball of radius r about x lies in one region (exact, by the unit face normals).
bool BallInRegion(const FreeSpaceMap& map, const Vec3& x, double r) {
  for (const Region& reg : map.regions) {
    if (reg.polytope.SignedViolation(x) <= -r + 1e-9) return true;
  }
  return false;
}

FreeSpaceMap BuiltInMap(bool y_down) {
  SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  if (y_down) w = InMapFrame(std::move(w), YDownMapFrame(w));
  return BuildFreeSpace(w.map, w.trajectory);
}

// Checks the grid's promises against the map and returns the map_server reading of its files.
void CheckGrid(const FreeSpaceMap& map, const OccupancyGrid& grid, const std::string& dir) {
  WriteOccupancyGrid(grid, dir, "grid");
  const MapServerMap read = LoadAsMapServer(fs::path(dir) / "grid.yaml");
  ASSERT_EQ(read.width, grid.width);
  ASSERT_EQ(read.height, grid.height);
  EXPECT_EQ(read.resolution, grid.resolution);
  EXPECT_EQ(read.origin_x, grid.origin_x);
  EXPECT_EQ(read.origin_y, grid.origin_y);
  EXPECT_EQ(read.yaw, 0.0);
  for (size_t k = 0; k < grid.cells.size(); ++k) ASSERT_EQ(read.data[k], grid.cells[k]) << k;
  const nlohmann::json side = nlohmann::json::parse(Slurp(fs::path(dir) / "grid.json"));
  EXPECT_EQ(side["format"], "navspace.grid/1");
  EXPECT_EQ(side["free_cells"].get<int>(), grid.free_cells);

  // Every free cell: the robot anywhere on it, at any height of the band, inside one region.
  const double h = 0.5 * grid.resolution;
  int checked = 0;
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      if (grid.at(col, row) != OccupancyGrid::kFree) continue;
      for (const double z : {grid.band_min, 0.5 * (grid.band_min + grid.band_max), grid.band_max}) {
        const Vec3 c = grid.CellCentre(col, row, z);
        const Vec3 ex = grid.rotation.row(0).transpose(), ey = grid.rotation.row(1).transpose();
        for (const Vec3& x : Points{c, c + h * (ex + ey), c + h * (ex - ey), c - h * (ex + ey),
                                    c - h * (ex - ey)}) {
          ASSERT_TRUE(BallInRegion(map, x, grid.robot_radius))
              << "cell " << col << "," << row << " at height " << z;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(grid.free_cells, 1000);
  EXPECT_EQ(checked, 15 * grid.free_cells);
  // Every kept point within the obstacle heights marks its cell occupied.
  const Vec3 up = grid.rotation.row(2).transpose();
  int marked = 0;
  for (const Vec3& p : map.obstacles) {
    const double z = up.dot(p);
    int col = 0, row = 0;
    if (z < grid.obstacle_min || z > grid.obstacle_max || !grid.CellOf(p, &col, &row)) continue;
    ASSERT_EQ(grid.at(col, row), OccupancyGrid::kOccupied);
    ++marked;
  }
  EXPECT_GT(marked, 300);
  EXPECT_GT(grid.occupied_cells, 200);
  // The floor points are no obstacles: the band starts above the floor.
  EXPECT_GT(grid.obstacle_min, map.vertical->floor_height + 0.1);
}

TEST(OccupancyGrid, ReadBackAsMapServerFreeCellsInsideRegionsPointsOccupied) {
  const FreeSpaceMap map = BuiltInMap(false);
  OccupancyGridOptions o;
  o.robot_radius = 0.1;
  const OccupancyGrid grid = ComputeOccupancyGrid(map, o);
  EXPECT_TRUE(grid.rotation.isApprox(Mat3::Identity(), 1e-2));
  // The default band: the camera's height as it drove (0.35 m above the floor).
  EXPECT_NEAR(grid.band_min, 0.35, 0.05);
  EXPECT_NEAR(grid.band_max, 0.35, 0.05);
  CheckGrid(map, grid, test::ScratchDir("grid_z_up"));

  // A thicker band given by hand: fewer free cells, each still free at every height.
  o.band_min = 0.3;
  o.band_max = 1.2;
  const OccupancyGrid tall = ComputeOccupancyGrid(map, o);
  EXPECT_LT(tall.free_cells, grid.free_cells);
  CheckGrid(map, tall, test::ScratchDir("grid_tall"));
}

TEST(OccupancyGrid, LooksAlongTheEstimatedUpOfAYDownMap) {
  const FreeSpaceMap map = BuiltInMap(true);
  ASSERT_LT(map.up.y(), -0.99);  // y down: up is -y
  const OccupancyGrid grid = ComputeOccupancyGrid(map, {});
  EXPECT_LT(grid.rotation.row(2).y(), -0.99);
  CheckGrid(map, grid, test::ScratchDir("grid_y_down"));
}

TEST(OccupancyGrid, BadOptionsAreOptionErrors) {
  const FreeSpaceMap map = BuiltInMap(false);
  OccupancyGridOptions o;
  o.resolution = 0.0;
  EXPECT_THROW(ComputeOccupancyGrid(map, o), OptionError);
  o.resolution = 1e-6;
  try {
    ComputeOccupancyGrid(map, o);
    ADD_FAILURE() << "a grid of 1e14 cells was computed";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("cells"), std::string::npos) << e.what();
  }
  o = {};
  o.band_min = 2.0;
  o.band_max = 1.0;
  EXPECT_THROW(ComputeOccupancyGrid(map, o), OptionError);
  o = {};
  o.robot_radius = -1.0;
  EXPECT_THROW(ComputeOccupancyGrid(map, o), OptionError);
  EXPECT_THROW(ComputeOccupancyGrid(FreeSpaceMap{}, {}), InputError);
  EXPECT_THROW(WriteOccupancyGrid(ComputeOccupancyGrid(map, {}), "/nonexistent/folder"),
               OutputError);
}

TEST(Export, ObjHoldsEveryRegionAsItsOwnObject) {
  const FreeSpaceMap map = BuiltInMap(false);
  std::istringstream in(RegionsToObj(map, "regions.mtl"));
  std::vector<std::string> objects;
  Points vertices;
  std::vector<std::vector<std::array<long, 3>>> faces;
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "o") {
      objects.emplace_back();
      l >> objects.back();
      faces.emplace_back();
    } else if (tag == "v") {
      Vec3 v;
      l >> v.x() >> v.y() >> v.z();
      vertices.push_back(v);
    } else if (tag == "f") {
      std::array<long, 3> f;
      l >> f[0] >> f[1] >> f[2];
      faces.back().push_back(f);
    }
  }
  ASSERT_EQ(objects.size(), map.regions.size());
  size_t base = 0;
  for (size_t i = 0; i < map.regions.size(); ++i) {
    const Region& r = map.regions[i];
    EXPECT_EQ(objects[i], "region_" + std::to_string(r.id));
    ASSERT_EQ(faces[i].size(), r.triangles.size());
    for (size_t k = 0; k < r.vertices.size(); ++k) {
      ASSERT_EQ(vertices[base + k], r.vertices[k]);  // 17 digits: the same doubles
    }
    for (const auto& f : faces[i]) {
      for (const long v : f) {
        ASSERT_GT(v, static_cast<long>(base));
        ASSERT_LE(v, static_cast<long>(base + r.vertices.size()));
      }
    }
    base += r.vertices.size();
  }
  const std::string mtl = RegionsToMtl(map);
  EXPECT_NE(mtl.find("newmtl region_" + std::to_string(map.regions.back().id)), std::string::npos);
}

TEST(Export, GraphJsonIsTheRegionGraph) {
  const FreeSpaceMap map = BuiltInMap(false);
  RegionIndexOptions io;
  io.robot_radius = 0.05;
  const RegionGraph graph(map, std::make_shared<RegionIndex>(map.regions, io));
  const nlohmann::json j = nlohmann::json::parse(RegionGraphToJson(map, graph));
  EXPECT_EQ(j["format"], "navspace.graph/1");
  EXPECT_EQ(j["robot_radius"].get<double>(), 0.05);
  ASSERT_EQ(j["nodes"].size(), map.regions.size());
  ASSERT_EQ(j["edges"].size(), graph.overlaps().size());
  ASSERT_GT(graph.overlaps().size(), 100u);
  for (size_t i = 0; i < graph.overlaps().size(); ++i) {
    const RegionOverlap& o = graph.overlaps()[i];
    const nlohmann::json& e = j["edges"][i];
    EXPECT_EQ(e["a"].get<int>(), o.a);
    EXPECT_EQ(e["b"].get<int>(), o.b);
    const Vec3 p(e["point"][0].get<double>(), e["point"][1].get<double>(),
                 e["point"][2].get<double>());
    EXPECT_EQ(p, o.point);
    EXPECT_LE(graph.index().eroded(o.a).SignedViolation(p), 1e-9);
    EXPECT_LE(graph.index().eroded(o.b).SignedViolation(p), 1e-9);
  }
  for (size_t i = 0; i < map.regions.size(); ++i) {
    const nlohmann::json& n = j["nodes"][i];
    EXPECT_EQ(n["component"].get<int>(), graph.components()[i]);
    const Vec3 lo(n["box"][0][0].get<double>(), n["box"][0][1].get<double>(),
                  n["box"][0][2].get<double>());
    EXPECT_TRUE(map.regions[i].polytope.Contains(map.regions[i].seed));
    EXPECT_LE(lo.x(), map.regions[i].seed.x());
  }
}

}  // namespace
}  // namespace navspace
