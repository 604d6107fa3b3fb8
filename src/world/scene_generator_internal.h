#pragma once
// World-independent machinery of the synthetic worlds: a closed drive with rounded corners through
// a floor plan, and the visual-SLAM-like point model. A built-in world supplies a SceneSpec (its
// exact geometry, drive waypoints and texture) and the parameters; see synthetic_world.h for the
// model these implement.

#include <cstdint>
#include <vector>

#include "navspace/world/ground_truth.h"
#include "navspace/world/synthetic_world.h"

namespace navspace::internal {

struct SceneSpec {
  GroundTruth truth;
  /// Corners of the drive's centreline, a closed polyline driven in order (it may cross or revisit
  /// itself); the drive starts at waypoints[0], which must lie on a straight (no turn there). Every
  /// corner is rounded with the model's turn_radius: the tangent lengths r tan(|turn| / 2) of
  /// consecutive corners must fit in the segment between them.
  std::vector<Vec2> waypoints;
  std::vector<WallPatch> barren;
  std::vector<WallPatch> textured;
  /// Density multiplier of the ceiling over ceiling zones (a hall's ceiling with beams and
  /// lights), >= 1.
  double zone_ceiling_multiplier = 1.0;
};

/// The sensor and defect model, world-independent (same meaning as in SquareLoopOptions).
struct PointModel {
  std::uint64_t seed = 1;
  double pose_spacing = 0.15, speed = 0.5, camera_height = 0.35, turn_radius = 0.5;
  double wall_density = 30.0, floor_density = 10.0, ceiling_density = 3.0;
  double textured_multiplier = 4.0;
  double corner_density_factor = 0.35, corner_noise_factor = 2.5, corner_zone_radius = 1.2;
  double depth_noise_a = 0.01, depth_noise_b = 0.005, lateral_noise = 0.002;
  double min_depth = 0.3, max_depth = 7.0, tan_half_fov_x = 1.0, tan_half_fov_y = 0.75;
  double far_outlier_fraction = 0.10, misleading_fraction = 0.03;
  double misleading_min_distance = 0.1, misleading_max_distance = 0.6;
  double drift_max = 0.15;
  int observation_window = 12, max_observations_per_point = 8;
};

/// The model of validated options (every field copied; the world's geometry is not in it).
PointModel ToPointModel(const SquareLoopOptions& options);

/// Drift direction u of the model (unit vector).
Vec3 DriftDirection();

/// Generates the drive and the map points. Deterministic given spec and model.
SyntheticWorld GenerateWorld(const SceneSpec& spec, const PointModel& model);

}  // namespace navspace::internal
