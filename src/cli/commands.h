#pragma once
// The subcommands of the navspace tool: option registration and execution.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "navspace/builder.h"

namespace navspace::cli {

struct BuildArgs {
  std::string points, trajectory;
  std::string points_format = "auto", trajectory_format = "auto";
  std::string out = "navspace-out";
  std::string world = "square_loop";
  std::uint64_t world_seed = 1;
  std::string unknown = "occupied";
  std::string free_cell = "auto";
  std::string up = "auto", floor = "auto", ceiling = "auto";
  std::string seed_spacing = "auto", box_half_extent = "auto", robot_radius = "auto",
              trajectory_distance = "auto";
  BuildOptions options;
  bool no_sor = false, no_trajectory_filter = false, no_clearance_filter = false,
       no_segment = false;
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
};
void RegisterDemoData(CLI::App& app, DemoDataArgs* args);
int RunDemoData(const DemoDataArgs& args);

/// "auto" -> nullopt; a number -> that number; anything else throws OptionError for `field`.
std::optional<double> ParseAutoLength(const std::string& field, const std::string& text);

/// "x,y,z" -> the vector; anything else (or a non-finite number) throws OptionError for `field`.
Vec3 ParseXyz(const std::string& field, const std::string& text);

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
