// Registration of the subcommands' options (args.h). Nothing here calls into the libraries, so
// the tool answers --help and checks its command line without loading them.
#include "cli/args.h"

namespace navspace::cli {
namespace {

// The dense options (build --dense and regulate share them).
void AddDenseOptions(CLI::App* c, DenseArgs* a) {
  c->add_option("--dense-k", a->k, "nearest kept points each seed projects onto its region")
      ->capture_default_str();
  c->add_option("--max-shift", a->max_shift,
                "drop a projection that moves its point farther than this, map units, inf, or auto "
                "(the median 4th-neighbour distance of the kept points)")
      ->capture_default_str();
  c->add_option("--leaf", a->leaf, "voxel grid leaf, map units, or auto")->capture_default_str();
  c->add_option("--gp3-radius", a->search_radius,
                "triangulation search radius, map units, or auto (3 x leaf)")
      ->capture_default_str();
  c->add_option("--edge-spacing", a->edge_spacing,
                "spacing of the points added on mesh edges, map units, or auto (leaf / 2)")
      ->capture_default_str();
  c->add_option("--mls-radius", a->mls_radius,
                "moving least squares radius, map units, or auto (2 x leaf)")
      ->capture_default_str();
  c->add_flag("--no-voxel-grid", a->no_voxel_grid, "skip the voxel grid down-sampling");
  c->add_flag("--no-triangulate", a->no_triangulate,
              "skip the triangulation (and the interpolation)");
  c->add_flag("--no-interpolate", a->no_interpolate, "skip the points on the mesh edges");
  c->add_flag("--no-smooth", a->no_smooth, "skip the moving least squares smoothing");
  c->add_flag("--pcd", a->pcd, "also write regulated.pcd and refined.pcd");
}

void RegisterBuild(CLI::App& app, BuildArgs* a) {
  CLI::App* c = app.add_subcommand("build",
                                   "build certified free-space regions from map points "
                                   "and a trajectory (no inputs: the built-in world)");
  c->add_flag("--dense", a->dense,
              "also regulate the points onto the hulls and refine them into "
              "a dense cloud (as navspace regulate)");
  AddDenseOptions(c, &a->dense_options);
  c->add_flag("--follow", a->follow,
              "replay the input keyframe by keyframe through the incremental builder, as a live "
              "SLAM system would feed it (points arrive with the keyframe that saw them first, "
              "or the first pose near them without observations), printing the update time per "
              "keyframe; the final map is checked against the batch build");
  c->add_option("--follow-every", a->follow_every,
                "--follow: keyframes per update (for trajectories at camera rate)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  c->add_option("--warmup", a->warmup,
                "--follow: keyframes gathered before the first build, from which the auto "
                "lengths are fixed")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  c->add_option("--points", a->points,
                "map points file (PLY, PCD, xyz text, ORB-SLAM dump, BAL, COLMAP points3D.txt)");
  c->add_option(
      "--trajectory", a->trajectory,
      "trajectory file (TUM, KITTI, xyz, COLMAP images.txt, BAL); defaults to --points for BAL");
  c->add_option("--points-format", a->points_format, "auto, ply, pcd, xyz, orbslam, bal, colmap")
      ->capture_default_str();
  c->add_option("--trajectory-format", a->trajectory_format, "auto, tum, kitti, xyz, colmap, bal")
      ->capture_default_str();
  c->add_option("--out", a->out, "output folder")->capture_default_str();
  c->add_option("--world", a->world, "built-in world used when no --points is given")
      ->capture_default_str();
  c->add_option("--world-seed", a->world_seed, "random seed of the built-in world")
      ->capture_default_str();
  c->add_option("--seed-spacing", a->seed_spacing, "arc length between seeds, map units, or auto")
      ->capture_default_str();
  c->add_option("--box-half-extent", a->box_half_extent,
                "half side of each seed's bounding box, map units, or auto")
      ->capture_default_str();
  c->add_option("--swept-radius", a->swept_radius,
                "radius of the body that drove the path, map units, or auto: no "
                "point within it of the path is an obstacle (clearance filter), and the space it "
                "swept counts as "
                "seen free")
      ->capture_default_str();
  // The old name, which `plan --robot-radius` (the planning robot) made ambiguous: a clear error.
  c->add_option_function<std::string>("--robot-radius", [](const std::string&) {
     throw CLI::ValidationError(
         "--robot-radius",
         "build's --robot-radius is now --swept-radius (the radius of the body that drove "
         "the path); plan --robot-radius is the planning robot");
   })->group("");
  c->add_option("--trajectory-distance", a->trajectory_distance,
                "trajectory filter distance, map units, or auto")
      ->capture_default_str();
  c->add_option("--unknown", a->unknown,
                "what unseen space counts as: occupied (regions stay inside space the map has seen "
                "free) or free (the paper's behaviour)")
      ->capture_default_str();
  c->add_option("--body-frame", a->body_frame,
                "body frame of the trajectory's orientations: camera (x right, y down, z forward), "
                "robot (x forward, y left, z up), or auto (from the direction of travel)")
      ->capture_default_str();
  c->add_option("--up", a->up, "up direction as x,y,z in the map frame, or auto (estimated)")
      ->capture_default_str();
  c->add_option("--floor", a->floor, "floor height along up, map units, or auto (estimated)")
      ->capture_default_str();
  c->add_option("--ceiling", a->ceiling, "ceiling height along up, map units, or auto (estimated)")
      ->capture_default_str();
  c->add_flag("--no-local-heights", a->no_local_heights,
              "one floor and one ceiling for the whole map (no tiles with heights of their own)");
  c->add_option("--tile-size", a->tile_size,
                "side of the tiles with a floor and ceiling of their own, map units, or auto")
      ->capture_default_str();
  c->add_option("--free-cell", a->free_cell,
                "cell of the observed-free grid (occupied policy), map units, or auto")
      ->capture_default_str();
  c->add_option("--ray-noise-sigmas", a->options.observed_free.noise_sigmas,
                "viewing rays stop this many depth-noise sigmas short of their points")
      ->capture_default_str();
  c->add_option("--depth-noise", a->options.observed_free.relative_depth_noise,
                "depth noise as a fraction of depth, for the viewing rays")
      ->capture_default_str();
  c->add_option("--field-of-view", a->options.observed_free.field_of_view_deg,
                "cameras' full field of view in degrees, (0, 180], for viewers inferred by "
                "geometry (inputs without observations)")
      ->capture_default_str();
  c->add_option("--max-viewers", a->options.observed_free.max_inferred_viewers,
                "inferred viewers per point at most, spread along the path")
      ->capture_default_str();
  c->add_option("--max-blocked-share", a->options.observed_free.max_blocked_share,
                "a point whose viewing rays are blocked more often than this share carves nothing "
                "(it lies behind a surface)")
      ->capture_default_str();
  c->add_option("--min-ray-points", a->options.observed_free.min_points_per_column,
                "a column is seen free where rays to at least this many points cross it")
      ->capture_default_str();
  c->add_option("--margin", a->options.inflation.margin,
                "distance every kept point keeps outside every region, map units")
      ->capture_default_str();
  c->add_option("--k", a->options.k_nearest, "nearest points per seed")->capture_default_str();
  c->add_option(
       "--max-seeds", a->options.max_seeds,
       "at most this many seeds (regions) along the path; a finer seed spacing is an error")
      ->capture_default_str();
  c->add_option("--max-iterations", a->options.inflation.max_iterations, "IRIS iterations per seed")
      ->capture_default_str();
  c->add_option("--growth-tolerance", a->options.inflation.volume_growth_tolerance,
                "stop when the ellipsoid volume grows less than this fraction")
      ->capture_default_str();
  c->add_option("--sor-k", a->options.filters.sor_mean_k, "statistical outlier removal: neighbours")
      ->capture_default_str();
  c->add_option("--sor-stddev", a->options.filters.sor_stddev_mul,
                "statistical outlier removal: standard deviations")
      ->capture_default_str();
  c->add_option("--threads", a->options.num_threads, "worker threads, 0 = all cores")
      ->capture_default_str();
  c->add_flag("--no-sor", a->no_sor, "switch statistical outlier removal off");
  c->add_flag("--no-trajectory-filter", a->no_trajectory_filter,
              "switch the trajectory-aware filter off");
  c->add_flag("--no-clearance-filter", a->no_clearance_filter, "switch the clearance filter off");
  c->add_flag("--no-segment", a->no_segment,
              "do not keep the segment to the next seed inside (plain IRIS)");
}

void RegisterEval(CLI::App& app, EvalArgs* a) {
  CLI::App* c = app.add_subcommand("eval",
                                   "metrics of a built map against ground truth: the "
                                   "paper's boundary error, coverage, unsafe volume");
  c->add_option("--map", a->maps,
                "folder written by navspace build; give several (e.g. one per "
                "--unknown policy) for a side-by-side table")
      ->required();
  c->add_option("--truth", a->truth, "ground truth JSON (default: MAP/truth.json)");
  c->add_option("--samples", a->samples, "Monte Carlo samples for the volume metrics")
      ->capture_default_str();
  c->add_option("--seed", a->seed, "random seed of the sampling")->capture_default_str();
  c->add_option("--cell", a->cell, "cell length of the boundary metric, map units")
      ->capture_default_str();
}

void RegisterDemoData(CLI::App& app, DemoDataArgs* a) {
  CLI::App* c = app.add_subcommand("demo-data",
                                   "write a built-in world as files in the formats "
                                   "navspace reads, with its ground truth");
  c->add_option("--out", a->out, "output folder")->required();
  c->add_option("--world", a->world, "world name")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed")->capture_default_str();
  c->add_option("--body-frame", a->body_frame,
                "body frame of the orientations in the TUM and KITTI "
                "files: camera (x right, y down, z forward) or robot "
                "(x forward, y left, z up, as ROS base_link)")
      ->capture_default_str();
  c->add_option("--map-frame", a->map_frame,
                "frame of the points and poses: z-up (the world's) or y-down (turned as a "
                "visual SLAM system gives it: y down, origin at the first camera; truth.json "
                "records the turn, so eval still compares with the truth)")
      ->capture_default_str();
}

void RegisterRegulate(CLI::App& app, RegulateArgs* a) {
  CLI::App* c = app.add_subcommand("regulate",
                                   "regulate a built map's points onto its hull "
                                   "surfaces and refine them into a dense cloud");
  c->add_option("--map", a->map, "folder written by navspace build")->required();
  c->add_option("--out", a->out, "output folder (default: --map)");
  AddDenseOptions(c, &a->dense);
}

void RegisterPlan(CLI::App& app, PlanArgs* a) {
  CLI::App* c = app.add_subcommand("plan",
                                   "plan a collision-free path through a built map's "
                                   "regions and check it against the raw points");
  c->add_option("--map", a->map, "folder written by navspace build")->required();
  c->add_option("--start", a->start, "start x,y,z (default: the first pose of the trajectory)");
  c->add_option("--goal", a->goal, "goal x,y,z (default: the pose farthest from the start)");
  c->add_option("--planner", a->planner,
                "regiongraph (A* over region overlaps), rrtconnect, "
                "rrtstar or prm (OMPL, with exact motion checking)")
      ->capture_default_str();
  c->add_option("--robot-radius", a->robot_radius,
                "radius of a sphere robot, map units: the "
                "regions are eroded by it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e15));
  // OMPL's deadline is a time point: beyond a day it can overflow and come before the start.
  c->add_option("--time", a->time,
                "planning time limit of the OMPL planners, seconds (up to a day)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 86400.0));
  c->add_option("--out", a->out, "folder for path.json and top_view_path.svg (default: --map)");
  c->add_flag("--no-shortcut", a->no_shortcut,
              "regiongraph: keep the path through the overlap "
              "points, no straight shortcuts");
  c->add_flag("--optimize", a->optimize,
              "regiongraph: a smooth timed trajectory (Bezier pieces held inside the regions) "
              "through the path's regions: trajectory.json, trajectory.csv, "
              "trajectory_profile.svg");
  c->add_option("--vmax", a->vmax,
                "--optimize: speed limit, map units/s, or auto (twice the median smallest "
                "semi-axis of the regions' inscribed ellipsoids, per second)")
      ->capture_default_str();
  c->add_option("--amax", a->amax,
                "--optimize: acceleration limit, map units/s^2, or auto (as --vmax, per "
                "second squared)")
      ->capture_default_str();
  c->add_option("--continuity", a->continuity,
                "--optimize: continuity at the junctions, 2 (quintic pieces), 3 or 4")
      ->capture_default_str();
  c->add_option("--time-weight", a->time_weight,
                "--optimize: weight of the total time against the integrated squared jerk")
      ->capture_default_str();
}

void RegisterExport(CLI::App& app, ExportArgs* a) {
  CLI::App* c = app.add_subcommand("export",
                                   "write a built map's free space in formats navigation "
                                   "stacks and viewers load");
  c->add_option("--map", a->map, "folder written by navspace build")->required();
  c->add_option("--format", a->formats,
                "occupancy-grid (ROS map_server PGM + YAML: NAME.pgm, NAME.yaml, NAME.json), "
                "octomap (free_space.bt), obj (regions.obj + regions.mtl, one object per "
                "region), ply (region_meshes/region_N.ply), graph (graph.json: regions and "
                "their overlaps); comma separated or repeated")
      ->required()
      ->delimiter(',')
      ->check(CLI::IsMember({"occupancy-grid", "octomap", "obj", "ply", "graph"}));
  c->add_option("--out", a->out, "output folder (default: --map)");
  c->add_option("--robot-radius", a->robot_radius,
                "occupancy-grid and graph: radius of a sphere robot, map units; a free cell "
                "holds it anywhere on the cell")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e15));
  c->add_option("--resolution", a->resolution,
                "occupancy-grid and octomap: cell side, map units, or auto (a quarter of the "
                "median smallest semi-axis of the regions' ellipsoids)")
      ->capture_default_str();
  c->add_option("--band", a->band,
                "occupancy-grid: LO,HI heights along the map's up the robot's centre moves in, "
                "or auto (the trajectory's, 5th to 95th percentile)")
      ->capture_default_str();
  c->add_option("--name", a->name, "occupancy-grid: the files' name")->capture_default_str();
}

}  // namespace

bool HasPlanCommand() {
#ifdef NAVSPACE_WITH_PLAN
  return true;
#else
  return false;
#endif
}

void RegisterCommands(CLI::App& app, CommandArgs* args) {
  RegisterBuild(app, &args->build);
  RegisterEval(app, &args->eval);
  RegisterDemoData(app, &args->demo_data);
  RegisterRegulate(app, &args->regulate);
  if (HasPlanCommand()) RegisterPlan(app, &args->plan);
  RegisterExport(app, &args->export_);
}

}  // namespace navspace::cli
