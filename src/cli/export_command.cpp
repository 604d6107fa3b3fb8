// navspace export: a built map's free space in the formats navigation stacks and viewers load
// (output/export.h; the OctoMap through navspace::fcl).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/output_folder.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/ply.h"
#include "navspace/output/export.h"
#include "navspace/output/map_folder.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"
#ifdef NAVSPACE_WITH_OCTOMAP
#include "navspace/fcl/octomap_export.h"
#endif

namespace navspace::cli {

namespace {

constexpr const char* kMeshFolder = "region_meshes";

bool Has(const ExportArgs& a, const std::string& format) {
  for (const std::string& f : a.formats) {
    if (f == format) return true;
  }
  return false;
}

// "LO,HI" -> the band; "auto" -> neither set.
void ParseBand(const std::string& text, OccupancyGridOptions* o) {
  if (text == "auto") return;
  const size_t comma = text.find(',');
  const auto number = [&](const std::string& part) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) {
      throw OptionError("band", text, "LO,HI (two finite heights along up) or auto");
    }
    return v;
  };
  if (comma == std::string::npos) throw OptionError("band", text, "LO,HI or auto");
  o->band_min = number(text.substr(0, comma));
  o->band_max = number(text.substr(comma + 1));
}

}  // namespace

int RunExport(const ExportArgs& a) {
  // Options first: bad ones fail before anything is read.
  OccupancyGridOptions grid_options;
  grid_options.robot_radius = a.robot_radius;
  grid_options.resolution = ParseAutoLength("resolution", a.resolution);
  ParseBand(a.band, &grid_options);
  grid_options.Validate();
  if (a.name.empty() || a.name.find('/') != std::string::npos) {
    throw OptionError("name", a.name, "a file name without '/'");
  }
#ifndef NAVSPACE_WITH_OCTOMAP
  if (Has(a, "octomap")) {
    throw OptionError("format", "octomap",
                      "a build with navspace::fcl (OctoMap): this one has none");
  }
#endif
  const FreeSpaceMap map = LoadMap(a.map);
  if (map.regions.empty()) throw InputError(a.map + "/regions.json", 0, "the map has no regions");
  OutputFolder out(a.out.empty() ? a.map : a.out);
  std::vector<std::string> written;  // names in the output folder, the last one moved last

  if (Has(a, "occupancy-grid")) {
    const OccupancyGrid grid = ComputeOccupancyGrid(map, grid_options);
    for (const std::string& f : WriteOccupancyGrid(grid, out.staging_dir(), a.name)) {
      out.Stage(f);
      written.push_back(f);
    }
    std::printf(
        "occupancy grid: %d x %d cells of %.4g, heights %.4g to %.4g along up, robot radius "
        "%.4g: %d free, %d occupied, %ld unknown\n",
        grid.width, grid.height, grid.resolution, grid.band_min, grid.band_max, grid.robot_radius,
        grid.free_cells, grid.occupied_cells,
        static_cast<long>(grid.cells.size()) - grid.free_cells - grid.occupied_cells);
  }
#ifdef NAVSPACE_WITH_OCTOMAP
  if (Has(a, "octomap")) {
    fcl::FreeSpaceOctoMapOptions o;
    o.resolution = grid_options.resolution;
    const fcl::FreeSpaceOctoMapReport r =
        fcl::WriteFreeSpaceOctoMap(map, out.Stage("free_space.bt"), o);
    written.push_back("free_space.bt");
    std::printf(
        "octomap: free_space.bt, leaves of %.4g: %zu free, %zu occupied (%zu after pruning)\n",
        r.resolution, r.free_voxels, r.occupied_voxels, r.leaves);
  }
#endif
  if (Has(a, "obj")) {
    WriteTextFileAtomically(out.Stage("regions.obj"), RegionsToObj(map, "regions.mtl"));
    WriteTextFileAtomically(out.Stage("regions.mtl"), RegionsToMtl(map));
    written.insert(written.end(), {"regions.obj", "regions.mtl"});
    std::printf("obj: regions.obj, regions.mtl (%zu objects)\n", map.regions.size());
  }
  if (Has(a, "ply")) {
    const std::filesystem::path folder = std::filesystem::path(out.staging_dir()) / kMeshFolder;
    std::filesystem::create_directories(folder);
    for (const Region& r : map.regions) {
      const std::vector<std::array<std::uint8_t, 3>> colours(r.vertices.size(), RegionColour(r.id));
      WritePlyMesh((folder / ("region_" + std::to_string(r.id) + ".ply")).string(), r.vertices,
                   r.triangles, &colours);
    }
    out.Stage(kMeshFolder);
    written.push_back(kMeshFolder);
    // A folder of an earlier export gives way (renaming onto a non-empty folder fails).
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(out.dir()) / kMeshFolder, ec);
    std::printf("ply: %s/region_N.ply (%zu meshes)\n", kMeshFolder, map.regions.size());
  }
  if (Has(a, "graph")) {
    RegionIndexOptions io;
    io.robot_radius = a.robot_radius;
    const RegionGraph graph(map, std::make_shared<RegionIndex>(map.regions, io));
    WriteTextFileAtomically(out.Stage("graph.json"), RegionGraphToJson(map, graph));
    written.push_back("graph.json");
    std::printf("graph: graph.json (%d nodes, %d edges, robot radius %.4g)\n", graph.num_nodes(),
                graph.num_edges(), a.robot_radius);
  }
  out.Commit({}, written.back());
  std::printf("output: %s\n", out.dir().c_str());
  return 0;
}

}  // namespace navspace::cli
