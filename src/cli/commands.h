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

/// `navspace build --follow`: `input` replayed keyframe by keyframe through the incremental
/// builder (points arrive with their first observer, or without observations with the first pose
/// within 1.5 times their distance to the path plus the local scale; `every` keyframes per
/// update), a line per update, then the final map compared with the batch build under the
/// options the stream fixed. Returns the final map and report; *follow gets the per-update
/// figures (report.json "follow"); *equal whether the batch build agreed.
FreeSpaceMap FollowBuild(const MapPoints& input, const Trajectory& trajectory,
                         const BuildOptions& options, int every, int warmup, BuildReport* report,
                         std::string* follow_json, bool* equal);

int RunEval(const EvalArgs& args);

int RunDemoData(const DemoDataArgs& args);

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

/// `file` as a path relative to `folder` (what report.json stores), absolute where none exists.
std::string PathFromFolder(const std::string& file, const std::string& folder);
/// The raw points the map in `dir` was built from, as its report.json names them (a relative
/// path is relative to `dir`); none where they cannot be found. *source says which, or why not
/// ("kept points (why)"). Reads no file of the map but report.json: a caller may read the map
/// beside it.
std::optional<Points> RawInputPoints(const std::string& dir, std::string* source);
/// RawInputPoints, or `kept` where there are none.
Points RawPointsOf(const std::string& dir, const Points& kept, std::string* source);

int RunPlan(const PlanArgs& args);

int RunExport(const ExportArgs& args);

}  // namespace navspace::cli
