// navspace regulate (and build --dense): regulated and refined clouds, their mesh, the four
// panels, a per-step table.
#include <nlohmann/json.hpp>
#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "cli/commands.h"
#include "navspace/output/map_folder.h"
#include "cli/output_folder.h"
#include "core/clock_internal.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/pcd.h"
#include "navspace/io/ply.h"
#include "navspace/regulation/regulation.h"
#include "navspace/render/dense_panels.h"

namespace navspace::cli {

namespace {

using internal::Clock;
using internal::Seconds;

// Colours by height along the map's up.
std::vector<std::array<uint8_t, 3>> ByHeight(const Points& pts, const Vec3& up) {
  double lo = 1e300, hi = -1e300;
  for (const Vec3& p : pts) {
    lo = std::min(lo, up.dot(p));
    hi = std::max(hi, up.dot(p));
  }
  std::vector<std::array<uint8_t, 3>> c;
  c.reserve(pts.size());
  for (const Vec3& p : pts) {
    c.push_back(HeightRgb(hi > lo ? (up.dot(p) - lo) / (hi - lo) : 0.5));
  }
  return c;
}

// Mean and 95th percentile distance to the true walls.
std::pair<double, double> WallDistances(const GroundTruth& truth, const Points& pts) {
  if (pts.empty()) return {0.0, 0.0};
  std::vector<double> d;
  d.reserve(pts.size());
  double sum = 0.0;
  for (const Vec3& p : pts) {
    d.push_back(truth.DistanceToWalls(p));
    sum += d.back();
  }
  const size_t k = std::min(d.size() - 1, static_cast<size_t>(0.95 * d.size()));
  std::nth_element(d.begin(), d.begin() + k, d.end());
  return {sum / pts.size(), d[k]};
}

}  // namespace

std::pair<RegulationOptions, RefinementOptions> ParseDense(const DenseArgs& a) {
  RegulationOptions ro;
  ro.k_nearest = a.k;
  ro.max_shift = ParseAutoLength("max-shift", a.max_shift);
  RefinementOptions fo;
  fo.leaf_size = ParseAutoLength("leaf", a.leaf);
  fo.search_radius = ParseAutoLength("gp3-radius", a.search_radius);
  fo.edge_spacing = ParseAutoLength("edge-spacing", a.edge_spacing);
  fo.mls_radius = ParseAutoLength("mls-radius", a.mls_radius);
  fo.voxel_grid = !a.no_voxel_grid;
  fo.triangulate = !a.no_triangulate;
  fo.interpolate = !a.no_interpolate && !a.no_triangulate;
  fo.smooth = !a.no_smooth;
  ro.Validate();
  fo.Validate();
  return {ro, fo};
}

void RunDense(const FreeSpaceMap& map, const Points& raw, const GroundTruth* truth,
              const DenseArgs& a, OutputFolder& out) {
  const auto [ro, fo] = ParseDense(a);
  // PCL's errors only: its surface methods warn of what the dense report already counts (the
  // triangulation's neighbourhood growth). The program's choice, not the libraries'.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const auto t0 = Clock::now();
  const RegulatedCloud regulated = RegulatePoints(map, ro);
  const double regulate_s = Seconds(t0);
  const RefinedCloud refined = RefinePoints(regulated, fo);
  const double total_s = Seconds(t0);

  std::vector<std::array<uint8_t, 3>> region_colours;
  for (int r : regulated.region) region_colours.push_back(RegionColour(r));
  WritePlyPoints(out.Stage("regulated.ply"), regulated.points, &region_colours);
  const auto height_colours = ByHeight(refined.points, map.up);
  WritePlyPoints(out.Stage("refined.ply"), refined.points, &height_colours);
  const auto mesh_colours = ByHeight(refined.mesh_vertices, map.up);
  WritePlyMesh(out.Stage("refined_mesh.ply"), refined.mesh_vertices, refined.triangles,
               &mesh_colours);
  if (a.pcd) {
    WritePcdPoints(out.Stage("regulated.pcd"), regulated.points);
    WritePcdPoints(out.Stage("refined.pcd"), refined.points);
  }
  DensePanelsOptions po;
  po.title = "navspace: raw, regions, regulated and refined points";
  WriteTextFileAtomically(out.Stage("dense_panels.svg"),
                          RenderDensePanelsSvg(map, raw, regulated.points, refined.points, po));

  nlohmann::json j;
  j["format"] = "navspace.dense/1";
  j["counts"] = {{"raw", raw.size()},
                 {"kept", map.obstacles.size()},
                 {"projected", regulated.projected},
                 {"culled", regulated.culled},
                 {"unsupported", regulated.unsupported},
                 {"regulated", regulated.points.size()},
                 {"after_voxel_grid", refined.after_voxel_grid},
                 {"mesh_triangles", refined.triangles.size()},
                 {"after_interpolation", refined.after_interpolation},
                 {"refined", refined.points.size()}};
  j["resolved"] = {{"max_shift", regulated.max_shift},
                   {"leaf_size", refined.leaf_size},
                   {"gp3_search_radius", refined.search_radius},
                   {"edge_spacing", refined.edge_spacing},
                   {"mls_radius", refined.mls_radius}};
  j["timings_s"] = {{"projection_and_culling", regulate_s},
                    {"voxel_grid", refined.times.voxel_grid_s},
                    {"triangulation", refined.times.triangulate_s},
                    {"interpolation", refined.times.interpolate_s},
                    {"smoothing", refined.times.smooth_s},
                    {"total", total_s}};
  std::printf(
      "dense reconstruction: %zu raw -> %zu kept -> %d projected, %d culled, %d moved over %.4g -> "
      "%zu regulated\n",
      raw.size(), map.obstacles.size(), regulated.projected, regulated.culled,
      regulated.unsupported, regulated.max_shift, regulated.points.size());
  std::printf(
      "  -> %d after voxel grid (leaf %.4g) -> %zu triangles -> %d with edge points -> %zu "
      "refined\n",
      refined.after_voxel_grid, refined.leaf_size, refined.triangles.size(),
      refined.after_interpolation, refined.points.size());
  std::printf("%-24s %10s\n", "step", "ms");
  std::printf("%-24s %10.1f\n", "projection and culling", 1e3 * regulate_s);
  std::printf("%-24s %10.1f\n", "voxel grid", 1e3 * refined.times.voxel_grid_s);
  std::printf("%-24s %10.1f\n", "triangulation", 1e3 * refined.times.triangulate_s);
  std::printf("%-24s %10.1f\n", "interpolation", 1e3 * refined.times.interpolate_s);
  std::printf("%-24s %10.1f\n", "smoothing (MLS)", 1e3 * refined.times.smooth_s);
  std::printf("%-24s %10.1f\n", "total", 1e3 * total_s);
  if (truth != nullptr) {
    nlohmann::json d;
    std::printf("%-12s %12s %12s   (distance to the true walls)\n", "cloud", "mean", "95th pct");
    const std::pair<const char*, const Points*> sets[] = {{"raw", &raw},
                                                          {"filtered", &map.obstacles},
                                                          {"regulated", &regulated.points},
                                                          {"refined", &refined.points}};
    for (const auto& [name, pts] : sets) {
      const auto [mean, p95] = WallDistances(*truth, *pts);
      d[name] = {{"mean", mean}, {"p95", p95}, {"points", pts->size()}};
      std::printf("%-12s %12.4f %12.4f\n", name, mean, p95);
    }
    j["distance_to_true_walls"] = d;
  }
  WriteTextFileAtomically(out.Stage("dense_report.json"), j.dump(2) + "\n");
}

int RunRegulate(const RegulateArgs& a) {
  ParseDense(a.dense);  // bad options fail before anything is read
  const FreeSpaceMap map = LoadMap(a.map);
  OutputFolder out(a.out.empty() ? a.map : a.out);
  std::string source;
  const Points raw = RawPointsOf(a.map, map.obstacles, &source);
  std::optional<GroundTruth> truth;
  const std::filesystem::path truth_path = std::filesystem::path(a.map) / "truth.json";
  if (std::filesystem::exists(truth_path)) {
    std::ifstream in(truth_path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    truth = GroundTruthFromJson(text.str(), truth_path.string());
  }
  RunDense(map, raw, truth ? &*truth : nullptr, a.dense, out);
  out.Commit(DenseFiles(), "dense_report.json");
  std::printf("output: %s\n", out.dir().c_str());
  return 0;
}

}  // namespace navspace::cli
