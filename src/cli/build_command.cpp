#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/output_folder.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"
#include "navspace/io/map_reader.h"
#include "navspace/io/ply.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/output/map_files.h"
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

void RegisterBuild(CLI::App& app, BuildArgs* a) {
  CLI::App* c = app.add_subcommand("build", "build certified free-space regions from map points "
                                            "and a trajectory (no inputs: the built-in world)");
  c->add_flag("--dense", a->dense, "also regulate the points onto the hulls and refine them into "
                                   "a dense cloud (as navspace regulate)");
  AddDenseOptions(c, &a->dense_options);
  c->add_option("--points", a->points, "map points file (PLY, PCD, xyz text, ORB-SLAM dump, BAL, COLMAP points3D.txt)");
  c->add_option("--trajectory", a->trajectory, "trajectory file (TUM, KITTI, xyz, COLMAP images.txt, BAL); defaults to --points for BAL");
  c->add_option("--points-format", a->points_format, "auto, ply, pcd, xyz, orbslam, bal, colmap")->capture_default_str();
  c->add_option("--trajectory-format", a->trajectory_format, "auto, tum, kitti, xyz, colmap, bal")->capture_default_str();
  c->add_option("--out", a->out, "output folder")->capture_default_str();
  c->add_option("--world", a->world, "built-in world used when no --points is given")->capture_default_str();
  c->add_option("--world-seed", a->world_seed, "random seed of the built-in world")->capture_default_str();
  c->add_option("--seed-spacing", a->seed_spacing, "arc length between seeds, map units, or auto")->capture_default_str();
  c->add_option("--box-half-extent", a->box_half_extent, "half side of each seed's bounding box, map units, or auto")->capture_default_str();
  c->add_option("--robot-radius", a->robot_radius, "clearance filter radius, map units, or auto")->capture_default_str();
  c->add_option("--trajectory-distance", a->trajectory_distance, "trajectory filter distance, map units, or auto")->capture_default_str();
  c->add_option("--unknown", a->unknown, "what unseen space counts as: occupied (regions stay inside space the map has seen free) or free (the paper's behaviour)")->capture_default_str();
  c->add_option("--body-frame", a->body_frame, "body frame of the trajectory's orientations: camera (x right, y down, z forward), robot (x forward, y left, z up), or auto (from the direction of travel)")->capture_default_str();
  c->add_option("--up", a->up, "up direction as x,y,z in the map frame, or auto (estimated)")->capture_default_str();
  c->add_option("--floor", a->floor, "floor height along up, map units, or auto (estimated)")->capture_default_str();
  c->add_option("--ceiling", a->ceiling, "ceiling height along up, map units, or auto (estimated)")->capture_default_str();
  c->add_flag("--no-local-heights", a->no_local_heights, "one floor and one ceiling for the whole map (no tiles with heights of their own)");
  c->add_option("--tile-size", a->tile_size, "side of the tiles with a floor and ceiling of their own, map units, or auto")->capture_default_str();
  c->add_option("--free-cell", a->free_cell, "cell of the observed-free grid (occupied policy), map units, or auto")->capture_default_str();
  c->add_option("--ray-noise-sigmas", a->options.observed_free.noise_sigmas, "viewing rays stop this many depth-noise sigmas short of their points")->capture_default_str();
  c->add_option("--depth-noise", a->options.observed_free.relative_depth_noise, "depth noise as a fraction of depth, for the viewing rays")->capture_default_str();
  c->add_option("--field-of-view", a->options.observed_free.field_of_view_deg, "cameras' full field of view in degrees, (0, 180], for viewers inferred by geometry (inputs without observations)")->capture_default_str();
  c->add_option("--max-viewers", a->options.observed_free.max_inferred_viewers, "inferred viewers per point at most, spread along the path")->capture_default_str();
  c->add_option("--max-blocked-share", a->options.observed_free.max_blocked_share, "a point whose viewing rays are blocked more often than this share carves nothing (it lies behind a surface)")->capture_default_str();
  c->add_option("--min-ray-points", a->options.observed_free.min_points_per_column, "a column is seen free where rays to at least this many points cross it")->capture_default_str();
  c->add_option("--margin", a->options.inflation.margin, "distance every kept point keeps outside every region, map units")->capture_default_str();
  c->add_option("--k", a->options.k_nearest, "nearest points per seed")->capture_default_str();
  c->add_option("--max-seeds", a->options.max_seeds, "at most this many seeds (regions) along the path; a finer seed spacing is an error")->capture_default_str();
  c->add_option("--max-iterations", a->options.inflation.max_iterations, "IRIS iterations per seed")->capture_default_str();
  c->add_option("--growth-tolerance", a->options.inflation.volume_growth_tolerance, "stop when the ellipsoid volume grows less than this fraction")->capture_default_str();
  c->add_option("--sor-k", a->options.filters.sor_mean_k, "statistical outlier removal: neighbours")->capture_default_str();
  c->add_option("--sor-stddev", a->options.filters.sor_stddev_mul, "statistical outlier removal: standard deviations")->capture_default_str();
  c->add_option("--threads", a->options.num_threads, "worker threads, 0 = all cores")->capture_default_str();
  c->add_flag("--no-sor", a->no_sor, "switch statistical outlier removal off");
  c->add_flag("--no-trajectory-filter", a->no_trajectory_filter, "switch the trajectory-aware filter off");
  c->add_flag("--no-clearance-filter", a->no_clearance_filter, "switch the clearance filter off");
  c->add_flag("--no-segment", a->no_segment, "do not keep the segment to the next seed inside (plain IRIS)");
}

int RunBuild(const BuildArgs& a) {
  BuildOptions o = a.options;
  o.seed_spacing = ParseAutoLength("seed_spacing", a.seed_spacing);
  o.box_half_extent = ParseAutoLength("box_half_extent", a.box_half_extent);
  o.filters.robot_radius = ParseAutoLength("robot_radius", a.robot_radius);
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
  if (a.dense) ParseDense(a.dense_options);  // bad dense options fail before anything is built
  OutputFolder out(a.out);                    // so does an output folder that cannot be written

  MapPoints input;
  Trajectory trajectory;
  nlohmann::json inputs;
  std::optional<SyntheticWorld> world;
  if (a.points.empty()) {
    if (!a.trajectory.empty()) throw OptionError("trajectory", a.trajectory, "--trajectory needs --points");
    world = MakeBuiltInWorld(a.world, a.world_seed);
    input = world->map;
    trajectory = world->trajectory;
    inputs = {{"world", a.world}, {"world_seed", a.world_seed}};
  } else {
    const PointFormat pf = ParsePointFormat(a.points_format);
    input = ReadMapPoints(a.points, pf);
    std::string traj_path = a.trajectory;
    TrajectoryFormat tf = ParseTrajectoryFormat(a.trajectory_format);
    if (traj_path.empty()) {
      const PointFormat used = pf == PointFormat::kAuto ? DetectPointFormat(a.points) : pf;
      if (used != PointFormat::kBal) {
        throw OptionError("trajectory", "(none)", "--trajectory is required unless --points is a BAL file");
      }
      traj_path = a.points;
      tf = TrajectoryFormat::kBal;
    }
    trajectory = ReadTrajectory(traj_path, tf);
    // Input paths relative to the map folder, so the map finds them from any working folder.
    inputs = {{"points", PathFromFolder(a.points, a.out)}, {"trajectory", PathFromFolder(traj_path, a.out)},
              {"points_format", a.points_format}, {"trajectory_format", a.trajectory_format}};
  }

  BuildReport report;
  const FreeSpaceMap map = BuildFreeSpace(input, trajectory, o, &report);
  const Points& points = input.points;
  if (map.regions.empty()) {
    // Nothing navigable: a failure, with what blocked the seeds; nothing is written.
    std::cout << BuildSummary(report);
    std::string reasons;
    for (const auto& [reason, count] : report.blocked_reasons) {
      reasons += "\n  " + std::to_string(count) + " seed" + (count == 1 ? "" : "s") + ": " + reason;
    }
    std::fprintf(stderr, "navspace: no region could be built: all %d seeds blocked (margin %g, box half-extent %g)%s\n",
                 report.seeds, o.inflation.margin, report.box_half_extent, reasons.c_str());
    return 3;
  }

  // Everything is computed (dense included) before the folder changes: the files are staged and
  // moved into place together, report.json last, and what an earlier build left is removed.
  TopViewOptions view;
  view.title = "navspace: " + std::to_string(map.regions.size()) + " regions, " +
               std::to_string(report.filters.kept_points) + " kept points";
  if (world) {
    for (const WallSegment& w : world->truth.walls) {
      view.reference_segments.push_back({w.a.x(), w.a.y(), w.b.x(), w.b.y()});
    }
  }
  const std::string svg = RenderTopViewSvg(map, points, view);
  Points hull_vertices;
  std::vector<std::array<int, 3>> hull_triangles;
  std::vector<std::array<uint8_t, 3>> hull_colors;
  for (const Region& r : map.regions) {
    const int base = static_cast<int>(hull_vertices.size());
    for (const Vec3& v : r.vertices) {
      hull_vertices.push_back(v);
      hull_colors.push_back(RegionColour(r.id));
    }
    for (const auto& t : r.triangles) hull_triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  WriteTextFileAtomically(out.Stage("regions.json"), RegionsToJson(map));
  WritePlyPoints(out.Stage("obstacles.ply"), map.obstacles);
  WritePlyMesh(out.Stage("hulls.ply"), hull_vertices, hull_triangles, &hull_colors);
  WriteTextFileAtomically(out.Stage("top_view.svg"), svg);
  if (world) WriteTextFileAtomically(out.Stage("truth.json"), GroundTruthToJson(world->truth));
  std::cout << BuildSummary(report);
  if (a.dense) RunDense(map, points, world ? &world->truth : nullptr, a.dense_options, out);
  WriteTextFileAtomically(out.Stage("report.json"),
                          BuildReportToJson(report, o, map, inputs.dump()));
  out.Commit(MapFolderFiles(), "report.json");
  std::cout << "output: " << out.dir() << "\n";
  if (report.certificate_violations > 0) {
    std::fprintf(stderr, "navspace: CERTIFICATE VIOLATED: %d kept points or frontier walls inside regions (a bug)\n",
                 report.certificate_violations);
    return 3;
  }
  return 0;
}

}  // namespace navspace::cli
