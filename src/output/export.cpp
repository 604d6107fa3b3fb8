// Exports of a map for navigation stacks and viewers: the map_server occupancy grid, per-region
// OBJ meshes, the overlap graph as JSON.
#include "navspace/output/export.h"

#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/format_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "navspace/io/atomic_file.h"
#include "navspace/output/map_folder.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"

namespace navspace {

namespace {

// Rows: the grid frame's x, y, z in the map frame, z = up. x is the map's x made perpendicular
// to up (its y where up is near x), so a z-up map's grid frame is the map frame itself.
Mat3 GridRotation(const Vec3& up_in) {
  const Vec3 up = up_in.normalized();
  if ((up - Vec3::UnitZ()).norm() < 1e-12) return Mat3::Identity();
  const Vec3 helper = std::abs(up.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 ex = (helper - helper.dot(up) * up).normalized();
  Mat3 R;
  R.row(0) = ex.transpose();
  R.row(1) = up.cross(ex).transpose();
  R.row(2) = up.transpose();
  return R;
}

// The value at quantile q of `values` (nearest rank).
double Quantile(std::vector<double> values, double q) {
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(q * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

double SmallestSemiAxis(const Ellipsoid& e) {
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(e.C, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().cwiseAbs().minCoeff();
}

using internal::ExactNumber;
using internal::ShortNumber;

}  // namespace

void OccupancyGridOptions::Validate() const {
  if (!(robot_radius >= 0.0) || !std::isfinite(robot_radius)) {
    throw OptionError("robot_radius", ShortNumber(robot_radius), ">= 0 and finite");
  }
  if (resolution && !(*resolution > 0.0 && std::isfinite(*resolution))) {
    throw OptionError("resolution", ShortNumber(*resolution), "> 0 and finite, or auto");
  }
  for (const auto& [name, v] : {std::pair{"band_min", band_min}, std::pair{"band_max", band_max}}) {
    if (v && !std::isfinite(*v)) throw OptionError(name, ShortNumber(*v), "finite, or auto");
  }
  if (band_min && band_max && *band_min > *band_max) {
    throw OptionError("band_min", ShortNumber(*band_min),
                      "at most band_max (" + ShortNumber(*band_max) + ")");
  }
  if (max_cells < 1 || max_cells > 1000000000L) {
    throw OptionError("max_cells", std::to_string(max_cells), "in [1, 1e9]");
  }
}

Vec3 OccupancyGrid::CellCentre(int col, int row, double h) const {
  const Vec3 g(origin_x + (col + 0.5) * resolution, origin_y + (row + 0.5) * resolution, h);
  return rotation.transpose() * g;
}

bool OccupancyGrid::CellOf(const Vec3& x, int* col, int* row) const {
  const Vec3 g = rotation * x;
  const double c = std::floor((g.x() - origin_x) / resolution);
  const double r = std::floor((g.y() - origin_y) / resolution);
  if (!(c >= 0 && c < width && r >= 0 && r < height)) return false;
  *col = static_cast<int>(c);
  *row = static_cast<int>(r);
  return true;
}

double AutoExportResolution(const FreeSpaceMap& map) {
  if (map.regions.empty()) throw InputError("export: the map has no regions");
  std::vector<double> axes;
  for (const Region& r : map.regions) axes.push_back(SmallestSemiAxis(r.ellipsoid));
  return 0.125 * Median(axes);
}

OccupancyGrid ComputeOccupancyGrid(const FreeSpaceMap& map, const OccupancyGridOptions& options) {
  options.Validate();
  if (map.regions.empty()) throw InputError("occupancy grid: the map has no regions");
  OccupancyGrid grid;
  grid.rotation = GridRotation(map.up);
  grid.robot_radius = options.robot_radius;
  const Vec3 up = grid.rotation.row(2).transpose();

  grid.resolution = options.resolution ? *options.resolution : AutoExportResolution(map);
  std::vector<double> heights;
  for (const Pose& p : map.trajectory) heights.push_back(up.dot(p.position));
  if (heights.empty()) {
    for (const Region& r : map.regions) heights.push_back(up.dot(r.seed));
  }
  grid.band_min = options.band_min ? *options.band_min : Quantile(heights, 0.05);
  grid.band_max = options.band_max ? *options.band_max : Quantile(heights, 0.95);
  if (grid.band_min > grid.band_max) std::swap(grid.band_min, grid.band_max);
  double floor = 0.0;
  if (map.vertical) {
    floor = map.vertical->floor_height;
  } else {
    std::vector<double> point_heights;
    for (const Vec3& p : map.obstacles) point_heights.push_back(up.dot(p));
    floor = point_heights.empty() ? grid.band_min : Quantile(point_heights, 0.02);
  }
  // Down to halfway between the floor and the band (the robot stands on the floor: floor
  // points are no obstacles), up by as much or the robot radius.
  const double below = 0.5 * std::max(0.0, grid.band_min - floor);
  grid.obstacle_min = options.obstacle_min ? *options.obstacle_min : grid.band_min - below;
  grid.obstacle_max = options.obstacle_max ? *options.obstacle_max
                                           : grid.band_max + std::max(below, options.robot_radius);

  // The grid covers the regions' footprint, one cell of margin about it.
  Eigen::AlignedBox2d box;
  for (const Region& r : map.regions) {
    for (const Vec3& v : r.vertices) box.extend((grid.rotation * v).head<2>());
  }
  if (box.isEmpty()) throw InputError("occupancy grid: the regions have no vertices");
  const double res = grid.resolution;
  const Eigen::Array2d cells = ((box.max() - box.min()).array() / res).ceil() + 2.0;
  if (!(cells.prod() <= static_cast<double>(options.max_cells))) {
    char size[96];
    std::snprintf(size, sizeof(size), "at most %ld cells (a %.0f x %.0f grid asked)",
                  options.max_cells, cells.x(), cells.y());
    throw OptionError("resolution", ShortNumber(res), size);
  }
  grid.width = static_cast<int>(cells.x());
  grid.height = static_cast<int>(cells.y());
  grid.origin_x = box.min().x() - res;
  grid.origin_y = box.min().y() - res;
  grid.cells.assign(static_cast<size_t>(grid.width) * grid.height, OccupancyGrid::kUnknown);

  // Free: the segment over the cell centre through the band inside the regions eroded by the
  // robot radius and the cell's half diagonal, so any robot centre on the cell is covered.
  RegionIndexOptions io;
  io.robot_radius = options.robot_radius + res * std::sqrt(0.5);
  const RegionIndex index(map.regions, io);
  internal::ParallelFor(static_cast<size_t>(grid.height), 0, [&](size_t row) {
    for (int col = 0; col < grid.width; ++col) {
      const int r = static_cast<int>(row);
      const Vec3 low = grid.CellCentre(col, r, grid.band_min);
      const Vec3 high = grid.CellCentre(col, r, grid.band_max);
      const bool free =
          grid.band_max > grid.band_min ? index.SegmentInside(low, high) : index.Contains(low);
      if (free) grid.cells[row * grid.width + col] = OccupancyGrid::kFree;
    }
  });
  // Occupied: a kept point within the obstacle heights, whatever else holds.
  for (const Vec3& p : map.obstacles) {
    const double h = up.dot(p);
    if (h < grid.obstacle_min || h > grid.obstacle_max) continue;
    int col = 0, row = 0;
    if (grid.CellOf(p, &col, &row)) {
      grid.cells[static_cast<size_t>(row) * grid.width + col] = OccupancyGrid::kOccupied;
    }
  }
  for (const std::int8_t c : grid.cells) {
    grid.free_cells += c == OccupancyGrid::kFree;
    grid.occupied_cells += c == OccupancyGrid::kOccupied;
  }
  return grid;
}

std::vector<std::string> WriteOccupancyGrid(const OccupancyGrid& grid, const std::string& dir,
                                            const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d(dir);
  {
    AtomicFile pgm((d / (name + ".pgm")).string());
    std::ostream& out = pgm.stream();
    out << "P5\n# navspace occupancy grid: free 254, occupied 0, unknown 205\n"
        << grid.width << ' ' << grid.height << "\n255\n";
    std::vector<char> line(static_cast<size_t>(grid.width));
    // PGM's first row is the image's top: the grid's highest row.
    for (int row = grid.height - 1; row >= 0; --row) {
      for (int col = 0; col < grid.width; ++col) {
        const std::int8_t c = grid.at(col, row);
        line[col] = static_cast<char>(c == OccupancyGrid::kFree       ? 254
                                      : c == OccupancyGrid::kOccupied ? 0
                                                                      : 205);
      }
      out.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
    pgm.Commit();
  }
  std::ostringstream yaml;
  yaml << "# ROS map_server / Nav2 map written by navspace export. Grid frame, height band and\n"
       << "# robot radius: " << name << ".json (the grid frame is the map frame where up is z).\n"
       << "image: " << name << ".pgm\n"
       << "mode: trinary\n"
       << "resolution: " << ExactNumber(grid.resolution) << "\n"
       << "origin: [" << ExactNumber(grid.origin_x) << ", " << ExactNumber(grid.origin_y)
       << ", 0.0]\n"
       << "negate: 0\n"
       << "occupied_thresh: 0.65\n"
       << "free_thresh: 0.196\n";
  WriteTextFileAtomically((d / (name + ".yaml")).string(), yaml.str());
  nlohmann::json j;
  j["format"] = "navspace.grid/1";
  j["image"] = name + ".pgm";
  j["width"] = grid.width;
  j["height"] = grid.height;
  j["resolution"] = grid.resolution;
  j["origin"] = {grid.origin_x, grid.origin_y};
  j["rotation"] = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    j["rotation"].push_back({grid.rotation(i, 0), grid.rotation(i, 1), grid.rotation(i, 2)});
  }
  j["band"] = {grid.band_min, grid.band_max};
  j["obstacle_heights"] = {grid.obstacle_min, grid.obstacle_max};
  j["robot_radius"] = grid.robot_radius;
  j["free_cells"] = grid.free_cells;
  j["occupied_cells"] = grid.occupied_cells;
  j["unknown_cells"] = static_cast<long>(grid.cells.size()) - grid.free_cells - grid.occupied_cells;
  WriteTextFileAtomically((d / (name + ".json")).string(), j.dump(1) + "\n");
  return {name + ".pgm", name + ".yaml", name + ".json"};
}

std::string RegionsToObj(const FreeSpaceMap& map, const std::string& mtl_name) {
  std::ostringstream out;
  out << "# navspace regions: one object per region, certified free of every kept point\n"
      << "mtllib " << mtl_name << "\n";
  long base = 1;  // OBJ indices are 1-based and global
  for (const Region& r : map.regions) {
    out << "o region_" << r.id << "\nusemtl region_" << r.id << "\n";
    for (const Vec3& v : r.vertices) {
      out << "v " << ExactNumber(v.x()) << ' ' << ExactNumber(v.y()) << ' ' << ExactNumber(v.z())
          << "\n";
    }
    for (const auto& t : r.triangles) {
      out << "f " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << "\n";
    }
    base += static_cast<long>(r.vertices.size());
  }
  return out.str();
}

std::string RegionsToMtl(const FreeSpaceMap& map) {
  std::ostringstream out;
  out << "# navspace region colours (as in hulls.ply)\n";
  for (const Region& r : map.regions) {
    const auto c = RegionColour(r.id);
    out << "newmtl region_" << r.id << "\nKd " << ExactNumber(c[0] / 255.0) << ' '
        << ExactNumber(c[1] / 255.0) << ' ' << ExactNumber(c[2] / 255.0) << "\nd 0.5\n";
  }
  return out.str();
}

std::string RegionGraphToJson(const FreeSpaceMap& map, const RegionGraph& graph) {
  auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["format"] = "navspace.graph/1";
  j["robot_radius"] = graph.index().robot_radius();
  j["nodes"] = nlohmann::json::array();
  for (size_t i = 0; i < map.regions.size(); ++i) {
    const Region& r = map.regions[i];
    Eigen::AlignedBox3d box;
    for (const Vec3& v : r.vertices) box.extend(v);
    nlohmann::json node = {{"id", r.id},
                           {"seed", vec(r.seed)},
                           {"centre", vec(r.ellipsoid.d)},
                           {"volume", r.ellipsoid.Volume()},
                           {"component", graph.components()[i]},
                           {"status", ToString(r.status)}};
    node["box"] = box.isEmpty() ? nlohmann::json(nullptr)
                                : nlohmann::json::array({vec(box.min()), vec(box.max())});
    j["nodes"].push_back(node);
  }
  j["edges"] = nlohmann::json::array();
  for (const RegionOverlap& o : graph.overlaps()) {
    j["edges"].push_back(
        {{"a", o.a}, {"b", o.b}, {"point", vec(o.point)}, {"radius", o.radius}, {"cost", o.cost}});
  }
  return j.dump(1) + "\n";
}

}  // namespace navspace
