#pragma once
// The subcommands of the navspace tool: their execution, in the commands library the tool loads
// (see args.h for their options).

#include <array>
#include <utility>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cli/args.h"
#include "navspace/pipeline/build.h"
#include "navspace/regulation/regulation.h"
#include "navspace/world/ground_truth.h"

namespace navspace::cli {

class OutputFolder;

int RunBuild(const BuildArgs& args);

int RunEval(const EvalArgs& args);

int RunDemoData(const DemoDataArgs& args);

/// A colour per region, cycling through a qualitative palette (hulls.ply, regulated.ply).
inline std::array<uint8_t, 3> RegionColour(int region) {
  static const std::array<uint8_t, 3> kPalette[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return kPalette[static_cast<size_t>(region) % 10];
}

/// "auto" -> nullopt; a number -> that number; anything else throws OptionError for `field`.
std::optional<double> ParseAutoLength(const std::string& field, const std::string& text);

/// "x,y,z" -> the vector; anything else (or a non-finite number) throws OptionError for `field`.
Vec3 ParseXyz(const std::string& field, const std::string& text);

/// The library options DenseArgs stand for, validated (OptionError naming field, value, rule).
std::pair<RegulationOptions, RefinementOptions> ParseDense(const DenseArgs& args);
/// Regulates and refines `map`'s points into `out` (staged, see OutputFolder): regulated.ply,
/// refined.ply, refined_mesh.ply (and .pcd with --pcd), dense_panels.svg, dense_report.json; prints
/// a per-step table. `truth` (may be null) adds distances to the true walls.
void RunDense(const FreeSpaceMap& map, const Points& raw, const GroundTruth* truth,
              const DenseArgs& args, OutputFolder& out);

int RunRegulate(const RegulateArgs& args);

/// A folder written by navspace build: regions.json with obstacles.ply.
FreeSpaceMap ReadMapFolder(const std::string& dir);
/// `file` as a path relative to `folder` (what report.json stores), absolute where none exists.
std::string PathFromFolder(const std::string& file, const std::string& folder);
/// The raw points the map in `dir` was built from, as its report.json names them (a relative
/// path is relative to `dir`); `kept` where
/// they cannot be found. *source says which.
Points RawPointsOf(const std::string& dir, const Points& kept, std::string* source);

int RunPlan(const PlanArgs& args);

}  // namespace navspace::cli
