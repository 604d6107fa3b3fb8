#pragma once
// The options of the navspace tool's subcommands and their registration with CLI11. This part
// needs no navspace library: the tool parses its command line, prints its help and checks a
// --config file with it alone, and loads the commands library (commands.h) only to run one.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "navspace/pipeline/build.h"

namespace navspace::cli {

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
  std::string seed_spacing = "auto", box_half_extent = "auto", swept_radius = "auto",
              trajectory_distance = "auto";
  BuildOptions options;
  bool no_sor = false, no_trajectory_filter = false, no_clearance_filter = false,
       no_segment = false;
  /// --dense: also regulate and refine (see DenseArgs).
  bool dense = false;
  DenseArgs dense_options;
  /// --follow: replay the input keyframe by keyframe through the incremental builder.
  bool follow = false;
  int follow_every = 1;
  int warmup = 20;
  /// Not an option: when the program started (std::chrono::steady_clock, nanoseconds since its
  /// epoch), for the start-up time in report.json; 0 where unknown.
  std::int64_t program_started_ns = 0;
  /// Not an option: heap bytes the program advised onto transparent huge pages (main.cpp), for
  /// report.json; 0 for none.
  std::int64_t huge_page_heap_bytes = 0;
};

struct EvalArgs {
  std::vector<std::string> maps;
  std::string truth;
  int samples = 200000;
  std::uint64_t seed = 1;
  double cell = 0.25;
};

struct DemoDataArgs {
  std::string out;
  std::string world = "square_loop";
  std::uint64_t seed = 1;
  /// Body frame of the orientations in trajectory_tum.txt and trajectory_kitti.txt.
  std::string body_frame = "camera";
  /// Frame of every file: "z-up" (the world's) or "y-down" (as a visual SLAM system gives it).
  std::string map_frame = "z-up";
};

struct RegulateArgs {
  std::string map;
  std::string out;  // empty: the map folder
  DenseArgs dense;
};

struct PlanArgs {
  std::string map;
  std::string start, goal;  // empty: defaults
  std::string planner = "regiongraph";
  double robot_radius = 0.0;
  double time = 1.0;
  std::string out;  // empty: the map folder
  bool no_shortcut = false;
  /// --optimize: a smooth timed trajectory through the region graph's regions.
  bool optimize = false;
  std::string vmax = "auto", amax = "auto";
  int continuity = 2;
  double time_weight = 1.0;
};

struct ExportArgs {
  std::string map;
  std::string out;  // empty: the map folder
  /// occupancy-grid, octomap, obj, ply, graph (several allowed, comma separated or repeated).
  std::vector<std::string> formats;
  double robot_radius = 0.0;
  std::string resolution = "auto";
  std::string band = "auto";  // "LO,HI" heights along up, or auto
  std::string name = "map";   // the grid's file names: NAME.pgm, NAME.yaml, NAME.json
};

/// Every subcommand's options, filled by parsing.
/// Where options given by a --config file were set: subcommand -> "--name" -> "FILE:LINE".
using ConfigOrigins = std::map<std::string, std::map<std::string, std::string>>;

struct CommandArgs {
  BuildArgs build;
  EvalArgs eval;
  DemoDataArgs demo_data;
  RegulateArgs regulate;
  PlanArgs plan;
  ExportArgs export_;
  /// The parsed subcommand's options that came from the config file (not the command line),
  /// "--name" -> "FILE:LINE": errors about them name the line.
  std::map<std::string, std::string> config_origin;
};

/// Registers the subcommands build, eval, demo-data, regulate and (where the tool has the
/// planners) plan on `app`, bound to `args`.
void RegisterCommands(CLI::App& app, CommandArgs* args);
/// Whether this build of the tool has `navspace plan` (the planners/ integrations).
bool HasPlanCommand();

/// Checks a --config file against the options `app` registers: InputError naming the file and
/// line for an unknown section or option, a line that is not `name = value`, a byte order mark
/// or control characters, an option given twice; a folder, or a file over 1 MiB. Reads the file
/// once and returns its text (a pipe can be read only once). Records in *origins where each
/// option was set.
std::string CheckConfigFile(const CLI::App& app, const std::string& path,
                            ConfigOrigins* origins = nullptr);
/// The same check on the file's text (`path` names it in errors).
void CheckConfigText(const CLI::App& app, const std::string& text, const std::string& path,
                     ConfigOrigins* origins = nullptr);

}  // namespace navspace::cli
