#pragma once
// The subcommands of the navspace tool: option registration and execution.

#include <CLI/CLI.hpp>

#include <array>
#include <utility>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "navspace/builder.h"
#include "navspace/regulation/regulation.h"
#include "navspace/world/ground_truth.h"

namespace navspace::cli {

class OutputFolder;

/// Options of the dense reconstruction (navspace regulate, navspace build --dense).
struct DenseArgs {
  int k = 300;
  std::string leaf = "auto", mls_radius = "auto", search_radius = "auto", edge_spacing = "auto";
  std::string max_shift = "auto";
  bool no_voxel_grid = false, no_triangulate = false, no_interpolate = false, no_smooth = false;
  bool pcd = false;
};
struct BuildArgs {
  std::string points, trajectory;
  std::string points_format = "auto", trajectory_format = "auto";
  std::string out = "navspace-out";
  std::string world = "square_loop";
  std::uint64_t world_seed = 1;
  std::string unknown = "occupied";
  std::string body_frame = "auto";
  bool no_local_heights = false;
  std::string tile_size = "auto";
  std::string free_cell = "auto";
  std::string up = "auto", floor = "auto", ceiling = "auto";
  std::string seed_spacing = "auto", box_half_extent = "auto", robot_radius = "auto",
              trajectory_distance = "auto";
  BuildOptions options;
  bool no_sor = false, no_trajectory_filter = false, no_clearance_filter = false,
       no_segment = false;
  /// --dense: also regulate and refine (see DenseArgs).
  bool dense = false;
  DenseArgs dense_options;
};
void RegisterBuild(CLI::App& app, BuildArgs* args);
int RunBuild(const BuildArgs& args);

struct EvalArgs {
  std::vector<std::string> maps;
  std::string truth;
  int samples = 200000;
  std::uint64_t seed = 1;
  double cell = 0.25;
};
void RegisterEval(CLI::App& app, EvalArgs* args);
int RunEval(const EvalArgs& args);

struct DemoDataArgs {
  std::string out;
  std::string world = "square_loop";
  std::uint64_t seed = 1;
  /// Body frame of the orientations in trajectory_tum.txt and trajectory_kitti.txt.
  std::string body_frame = "camera";
};
void RegisterDemoData(CLI::App& app, DemoDataArgs* args);
int RunDemoData(const DemoDataArgs& args);

/// A colour per region, cycling through a qualitative palette (hulls.ply, regulated.ply).
inline std::array<uint8_t, 3> RegionColour(int region) {
  static const std::array<uint8_t, 3> kPalette[] = {
      {31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return kPalette[static_cast<size_t>(region) % 10];
}

/// "auto" -> nullopt; a number -> that number; anything else throws OptionError for `field`.
/// Checks a --config file against the options `app` registers: InputError naming the file and
/// line for an unknown section or option, a line that is not `name = value`, a byte order mark
/// or control characters.
void CheckConfigFile(const CLI::App& app, const std::string& path);
/// The same check on the file's text (`path` names it in errors).
void CheckConfigText(const CLI::App& app, const std::string& text, const std::string& path);

std::optional<double> ParseAutoLength(const std::string& field, const std::string& text);

/// "x,y,z" -> the vector; anything else (or a non-finite number) throws OptionError for `field`.
Vec3 ParseXyz(const std::string& field, const std::string& text);

/// The library options DenseArgs stand for, validated (OptionError naming field, value, rule).
std::pair<RegulationOptions, RefinementOptions> ParseDense(const DenseArgs& args);
/// Registers the dense options on `c` (shared by build --dense and regulate).
void AddDenseOptions(CLI::App* c, DenseArgs* args);
/// Regulates and refines `map`'s points into `out` (staged, see OutputFolder): regulated.ply, refined.ply,
/// refined_mesh.ply (and .pcd with --pcd), dense_panels.svg, dense_report.json; prints a
/// per-step table. `truth` (may be null) adds distances to the true walls.
void RunDense(const FreeSpaceMap& map, const Points& raw, const GroundTruth* truth,
              const DenseArgs& args, OutputFolder& out);

struct RegulateArgs {
  std::string map;
  std::string out;  // empty: the map folder
  DenseArgs dense;
};
void RegisterRegulate(CLI::App& app, RegulateArgs* args);
int RunRegulate(const RegulateArgs& args);

/// A folder written by navspace build: regions.json with obstacles.ply.
FreeSpaceMap ReadMapFolder(const std::string& dir);
/// `file` as a path relative to `folder` (what report.json stores), absolute where none exists.
std::string PathFromFolder(const std::string& file, const std::string& folder);
/// The raw points the map in `dir` was built from, as its report.json names them (a relative
/// path is relative to `dir`); `kept` where
/// they cannot be found. *source says which.
Points RawPointsOf(const std::string& dir, const Points& kept, std::string* source);

struct PlanArgs {
  std::string map;
  std::string start, goal;  // empty: defaults
  std::string planner = "regiongraph";
  double robot_radius = 0.0;
  double time = 1.0;
  std::string out;  // empty: the map folder
  bool no_shortcut = false;
};
void RegisterPlan(CLI::App& app, PlanArgs* args);
int RunPlan(const PlanArgs& args);

}  // namespace navspace::cli
