#include "navspace/output/map_folder.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "io/ply_internal.h"
#include "output/map_files_internal.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/ply.h"
#include "navspace/output/map_files.h"

namespace navspace {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "cannot read the file");
  return ss.str();
}

}  // namespace

const std::vector<std::string>& MapFiles() {
  static const std::vector<std::string> files = {"obstacles.ply", "hulls.ply", "regions.json"};
  return files;
}

std::array<std::uint8_t, 3> RegionColour(int region) {
  static const std::array<std::uint8_t, 3> kPalette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return kPalette[static_cast<size_t>(region < 0 ? 0 : region) % 10];
}

std::vector<std::string> SaveMap(const FreeSpaceMap& map, const std::string& dir) {
  if (dir.empty()) throw OutputError("", "the map folder's name is empty");
  const fs::path d(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d)) {
    throw OutputError(dir, "cannot create the map folder" +
                               (ec ? ": " + ec.message() : std::string(" (a file is there)")));
  }
  // The JSON first (it checks nothing can fail later), written last.
  const std::string regions = RegionsToJson(map);
  Points hull_vertices;
  std::vector<std::array<int, 3>> hull_triangles;
  std::vector<std::array<std::uint8_t, 3>> hull_colours;
  for (const Region& r : map.regions) {
    const int base = static_cast<int>(hull_vertices.size());
    for (const Vec3& v : r.vertices) {
      hull_vertices.push_back(v);
      hull_colours.push_back(RegionColour(r.id));
    }
    for (const auto& t : r.triangles)
      hull_triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  WritePlyPoints((d / "obstacles.ply").string(), map.obstacles);
  WritePlyMesh((d / "hulls.ply").string(), hull_vertices, hull_triangles, &hull_colours);
  WriteTextFileAtomically((d / "regions.json").string(), regions);
  return MapFiles();
}

FreeSpaceMap LoadMap(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::is_directory(d, ec)) {
    throw InputError(dir, 0,
                     fs::exists(d, ec) ? "not a folder (a map folder holds regions.json)"
                                       : "no such map folder");
  }
  const fs::path regions_path = d / "regions.json";
  if (!fs::exists(regions_path, ec)) {
    throw InputError(regions_path.string(), 0,
                     "missing: not a map folder (navspace build writes regions.json)");
  }
  // Parsed once: the map, then its obstacles' file and count.
  const nlohmann::json root =
      internal::ParseRegionsJson(Slurp(regions_path), regions_path.string());
  FreeSpaceMap map = internal::RegionsFromJsonDocument(root, regions_path.string());

  // How many obstacles regions.json says the map has (absent in hand-written files).
  long count = -1;
  std::string file = "obstacles.ply";
  try {
    if (root.contains("obstacles")) {
      const nlohmann::json& o = root.at("obstacles");
      count = o.at("count").get<long>();
      file = o.value("file", file);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(regions_path.string(), 0,
                     std::string("field 'obstacles' must be {\"file\", \"count\"}: ") + e.what());
  }
  if (count < -1 || file.empty() || fs::path(file).has_parent_path()) {
    throw InputError(regions_path.string(), 0,
                     "field 'obstacles' must name a file in the folder and a count >= 0");
  }
  const fs::path obstacles_path = d / file;
  const bool present = fs::exists(obstacles_path, ec);
  if (count > 0 && !present) {
    throw InputError(obstacles_path.string(), 0,
                     "missing: regions.json counts " + std::to_string(count) +
                         " obstacle points in it, and the certificate is against them");
  }
  if (present && count != 0) map.obstacles = internal::ReadPlyPoints(obstacles_path.string());
  if (count >= 0 && static_cast<long>(map.obstacles.size()) != count) {
    throw InputError(obstacles_path.string(), 0,
                     "holds " + std::to_string(map.obstacles.size()) +
                         " points, regions.json counts " + std::to_string(count) +
                         ": the files come from different builds");
  }
  return map;
}

}  // namespace navspace
