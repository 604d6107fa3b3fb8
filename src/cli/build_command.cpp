#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/output_folder.h"
#include "cli/warm_up.h"
#include "core/clock_internal.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/ply.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/output/map_files.h"
#include "navspace/output/map_folder.h"
#include "navspace/render/top_view.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::cli {

std::optional<double> ParseAutoLength(const std::string& field, const std::string& text) {
  if (text == "auto") return std::nullopt;
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw OptionError(field, text, "a number in map units, or auto");
  }
}

Vec3 ParseXyz(const std::string& field, const std::string& text) {
  Vec3 v;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !in.eof() ||
      !v.allFinite()) {
    throw OptionError(field, text, "x,y,z (three finite numbers separated by commas)");
  }
  return v;
}

int RunBuild(const BuildArgs& a) {
  // The whole process in stages: start (program start to here, mostly loading the libraries),
  // read (the inputs, or making the built-in world), build, write (every output).
  const auto command_start = internal::Clock::now();
  double start_s = 0.0;
  if (a.program_started_ns > 0) {
    start_s = std::chrono::duration<double>(command_start.time_since_epoch() -
                                            std::chrono::nanoseconds(a.program_started_ns))
                  .count();
  }
  BuildOptions o = a.options;
  o.seed_spacing = ParseAutoLength("seed_spacing", a.seed_spacing);
  o.box_half_extent = ParseAutoLength("box_half_extent", a.box_half_extent);
  o.filters.swept_radius = ParseAutoLength("swept_radius", a.swept_radius);
  o.filters.trajectory_distance = ParseAutoLength("trajectory_distance", a.trajectory_distance);
  o.filters.statistical_outlier_removal = !a.no_sor;
  o.filters.trajectory_filter = !a.no_trajectory_filter;
  o.filters.clearance_filter = !a.no_clearance_filter;
  o.inflation.keep_seed_segment = !a.no_segment;
  o.unknown = ParseUnknownPolicy(a.unknown);
  o.body_frame = ParseBodyFrame(a.body_frame);
  o.observed_free.cell_size = ParseAutoLength("free_cell", a.free_cell);
  o.vertical.local_heights = !a.no_local_heights;
  o.vertical.tile_size = ParseAutoLength("tile_size", a.tile_size);
  o.vertical.floor_height = ParseAutoLength("floor", a.floor);
  o.vertical.ceiling_height = ParseAutoLength("ceiling", a.ceiling);
  if (a.up != "auto") o.vertical.up = ParseXyz("up", a.up);
  o.Validate();
  // TBB's set-up beside the output folder and the reading: with it in the pipeline's first
  // loop, the pipeline took 1 to 6 ms longer (2 ms of it TBB's own set-up). This machine's
  // second core slows the first while it works, so the whole process gained 0.7 to 3.5 ms.
  const ThreadWarmUp warm_up(o.num_threads);
  if (a.dense) ParseDense(a.dense_options);  // bad dense options fail before anything is built
  OutputFolder out(a.out);                   // so does an output folder that cannot be written

  MapPoints input;
  Trajectory trajectory;
  nlohmann::json inputs;
  std::optional<SyntheticWorld> world;
  if (a.points.empty()) {
    if (!a.trajectory.empty())
      throw OptionError("trajectory", a.trajectory, "--trajectory needs --points");
    world = MakeBuiltInWorld(a.world, a.world_seed);
    input = std::move(world->map);  // the world keeps its truth; the map is the input's
    trajectory = world->trajectory;
    inputs = {{"world", a.world}, {"world_seed", a.world_seed}};
  } else {
    const PointFormat pf = ParsePointFormat(a.points_format);
    // A pipe or a device gives its bytes once: it cannot be both the points and the trajectory
    // file (a BAL problem without --trajectory is one read, from a pipe too).
    std::error_code ec;
    const bool points_stream = std::filesystem::exists(a.points, ec) &&
                               !std::filesystem::is_regular_file(a.points, ec) &&
                               !std::filesystem::is_directory(a.points, ec);
    if (points_stream && a.trajectory == a.points) {
      throw OptionError("trajectory", a.trajectory,
                        "a file: " + a.points +
                            " is a pipe or device, which gives its bytes once (save it to a file)");
    }
    std::string traj_path = a.trajectory;
    const TrajectoryFormat tf = ParseTrajectoryFormat(a.trajectory_format);  // checked either way
    if (traj_path.empty()) {
      // The points' file must hold the poses too: a BAL problem, read once for both (reading it
      // for each took twice as long: 20 ms for the street map of ../shared/data). Said before
      // the file is read; a pipe's format is told from its bytes, by ReadMapWithPoses.
      const PointFormat used =
          pf == PointFormat::kAuto && !points_stream ? DetectPointFormat(a.points) : pf;
      if (used != PointFormat::kAuto && used != PointFormat::kBal) {
        throw OptionError("trajectory", "(none)",
                          "--trajectory is required unless --points is a BAL file");
      }
      MapWithPoses both = ReadMapWithPoses(a.points, used);
      input = std::move(both.map);
      trajectory = std::move(both.trajectory);
      traj_path = a.points;
    } else {
      input = ReadMapPoints(a.points, pf);
      if (input.dropped_nan > 0) {  // PCD's alone (a BAL value must be finite)
        std::fprintf(stderr,
                     "navspace: note: %s: %zu points with a NaN coordinate dropped (PCD's \"no "
                     "return\"), %zu read\n",
                     a.points.c_str(), input.dropped_nan, input.points.size());
      }
      trajectory = ReadTrajectory(traj_path, tf);
    }
    // Input paths relative to the map folder, so the map finds them from any working folder.
    inputs = {{"points", PathFromFolder(a.points, a.out)},
              {"trajectory", PathFromFolder(traj_path, a.out)},
              {"points_format", a.points_format},
              {"trajectory_format", a.trajectory_format},
              {"points_dropped_nan", input.dropped_nan}};
  }

  const double read_s = internal::Seconds(command_start);
  const auto build_start = internal::Clock::now();
  BuildReport report;
  std::string follow_json;
  bool follow_equal = true;
  const FreeSpaceMap map = a.follow ? FollowBuild(input, trajectory, o, a.follow_every, a.warmup,
                                                  &report, &follow_json, &follow_equal)
                                    : BuildFreeSpace(input, trajectory, o, &report);
  const Points& points = input.points;
  if (map.regions.empty()) {
    // Nothing navigable: a failure, with what blocked the seeds; nothing is written.
    std::cout << BuildSummary(report);
    std::string reasons;
    for (const auto& [reason, count] : report.blocked_reasons) {
      reasons += "\n  " + std::to_string(count) + " seed" + (count == 1 ? "" : "s") + ": " + reason;
    }
    std::fprintf(stderr,
                 "navspace: no region could be built: all %d seeds blocked (margin %g, box "
                 "half-extent %g)%s\n",
                 report.seeds, o.inflation.margin, report.options.box_half_extent.value_or(0.0),
                 reasons.c_str());
    return 3;
  }

  const double build_s = internal::Seconds(build_start);
  const auto write_start = internal::Clock::now();
  // Everything is computed (dense included) before the folder changes: the files are staged and
  // moved into place together, report.json last, and what an earlier build left is removed.
  TopViewOptions view;
  view.title = "navspace: " + std::to_string(map.regions.size()) + " regions, " +
               std::to_string(report.filters.kept_points) + " kept points";
  if (world) {
    for (const WallSegment& w : world->truth.walls) {
      const double z = world->truth.floor_z;
      view.reference_segments.push_back({Vec3(w.a.x(), w.a.y(), z), Vec3(w.b.x(), w.b.y(), z)});
    }
  }
  // One after the other: regions.json is written on every thread already, and drawing the top
  // view beside it made both slower (write stage 6.8 against 5.3 ms on the ORB-SLAM2 map).
  for (const std::string& name : SaveMap(map, out.staging_dir())) out.Stage(name);
  WriteTextFileAtomically(out.Stage("top_view.svg"), RenderTopViewSvg(map, points, view));
  if (world) WriteTextFileAtomically(out.Stage("truth.json"), GroundTruthToJson(world->truth));
  std::cout << BuildSummary(report);
  if (a.dense) RunDense(map, points, world ? &world->truth : nullptr, a.dense_options, out);
  std::string report_json = BuildReportToJson(report, o, map, inputs.dump());
  // The dense stage has its own report (dense_report.json); "write" counts it. The report
  // counts up to here; the commit (renaming the staged files into place) follows.
  const double write_s = internal::Seconds(write_start);
  const double total_s = start_s + internal::Seconds(command_start);
  {
    nlohmann::json j = nlohmann::json::parse(report_json);
    if (a.follow) j["follow"] = nlohmann::json::parse(follow_json);
    j["huge_page_heap_bytes"] = a.huge_page_heap_bytes;
    j["process_s"] = {{"start", start_s}, {"read", read_s},   {"build", build_s},
                      {"write", write_s}, {"total", total_s}, {"pipeline", report.total_s}};
    report_json = j.dump(1) + "\n";
  }
  WriteTextFileAtomically(out.Stage("report.json"), report_json);
  out.Commit(MapFolderFiles(), "report.json");
  const double done_s = start_s + internal::Seconds(command_start);
  std::printf(
      "process: %.1f ms (start %.1f, read %.1f, build %.1f, write %.1f), %.2f times the "
      "pipeline\n",
      1e3 * done_s, 1e3 * start_s, 1e3 * read_s, 1e3 * build_s,
      1e3 * (done_s - start_s - read_s - build_s), done_s / std::max(report.total_s, 1e-9));
  std::cout << "output: " << out.dir() << "\n";
  if (!follow_equal) {
    std::fprintf(stderr,
                 "navspace: the incremental map differs from the batch build with the same "
                 "options (a bug)\n");
    return 3;
  }
  if (report.certificate_violations > 0) {
    std::fprintf(
        stderr,
        "navspace: CERTIFICATE VIOLATED: %d kept points or frontier walls inside regions (a bug)\n",
        report.certificate_violations);
    return 3;
  }
  return 0;
}

}  // namespace navspace::cli
