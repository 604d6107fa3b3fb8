// The built-in "square_loop" world: exact geometry as documented in synthetic_world.h.
#include <cmath>
#include <cstdio>
#include <string>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "world/scene_generator_internal.h"

namespace navspace {
namespace {

std::string FormatValue(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

void Check(bool ok, const char* field, double value, const char* rule) {
  if (!ok) throw OptionError(std::string("SquareLoopOptions.") + field, FormatValue(value), rule);
}

// Floor plan (metres): outer square [0, 10.0] x [0, 10.4], block [1.6, 8.5] x [1.6, 8.7].
constexpr double kOuterX = 10.0, kOuterY = 10.4;
constexpr double kBlockX0 = 1.6, kBlockX1 = 8.5, kBlockY0 = 1.6, kBlockY1 = 8.7;
constexpr double kCeiling = 2.5;

internal::SceneSpec SquareLoopSpec(bool barren_stretches) {
  internal::SceneSpec spec;
  GroundTruth& t = spec.truth;
  t.name = "square_loop";
  t.floor_z = 0.0;
  t.ceiling_z = kCeiling;
  t.outer_boundaries = {{Vec2(0, 0), Vec2(kOuterX, 0), Vec2(kOuterX, kOuterY), Vec2(0, kOuterY)}};
  t.obstacles = {{Vec2(kBlockX0, kBlockY0), Vec2(kBlockX1, kBlockY0), Vec2(kBlockX1, kBlockY1),
                  Vec2(kBlockX0, kBlockY1)}};
  const double south = kBlockY0 / 2, east = (kOuterX - kBlockX1) / 2,
               north = (kOuterY - kBlockY1) / 2, west = kBlockX0 / 2;
  // Free space on the left of a -> b: outer walls counter-clockwise, block walls clockwise
  // (seen from above).
  t.walls = {
      {Vec2(0, 0), Vec2(kOuterX, 0), 1, true, south},
      {Vec2(kOuterX, 0), Vec2(kOuterX, kOuterY), 2, true, east},
      {Vec2(kOuterX, kOuterY), Vec2(0, kOuterY), 3, true, north},
      {Vec2(0, kOuterY), Vec2(0, 0), 4, true, west},
      {Vec2(kBlockX1, kBlockY0), Vec2(kBlockX0, kBlockY0), 5, false, south},
      {Vec2(kBlockX1, kBlockY1), Vec2(kBlockX1, kBlockY0), 6, false, east},
      {Vec2(kBlockX0, kBlockY1), Vec2(kBlockX1, kBlockY1), 7, false, north},
      {Vec2(kBlockX0, kBlockY0), Vec2(kBlockX0, kBlockY1), 8, false, west},
  };
  t.UpdateBounds();
  // Corridor centrelines; the drive starts at (2.5, 0.8) heading +x.
  const double ys = south, xe = kBlockX1 + east, yn = kBlockY1 + north, xw = west;
  spec.waypoints = {Vec2(2.5, ys), Vec2(xe, ys), Vec2(xe, yn), Vec2(xw, yn), Vec2(xw, ys)};
  if (barren_stretches) {
    // Full-height stretches without features, away from the corner zones.
    spec.barren = {{0, 3.5, 5.0, 0.0, kCeiling}, {1, 5.5, 6.9, 0.0, kCeiling},
                   {2, 4.0, 5.4, 0.0, kCeiling}, {5, 2.5, 4.0, 0.0, kCeiling},
                   {6, 3.0, 4.4, 0.0, kCeiling}, {7, 2.0, 3.4, 0.0, kCeiling}};
  }
  spec.textured = {{0, 6.0, 7.0, 0.3, 1.5},
                   {1, 3.4, 4.4, 0.4, 1.4},
                   {3, 4.0, 5.2, 0.2, 1.2},
                   {4, 2.0, 3.0, 0.0, 1.0},
                   {7, 4.0, 5.0, 0.5, 1.8}};
  return spec;
}

}  // namespace

void SquareLoopOptions::Validate() const {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  Check(pose_spacing > 0.0 && pose_spacing <= 0.5, "pose_spacing", pose_spacing,
        "0 < pose_spacing <= 0.5");
  Check(speed > 0.0 && std::isfinite(speed), "speed", speed, "speed > 0");
  Check(camera_height > 0.05 && camera_height < kCeiling - 0.05, "camera_height", camera_height,
        "0.05 < camera_height < 2.45");
  Check(turn_radius >= 0.0 && turn_radius <= 0.7, "turn_radius", turn_radius,
        "0 <= turn_radius <= 0.7");
  Check(finite_nonneg(wall_density), "wall_density", wall_density, "wall_density >= 0");
  Check(finite_nonneg(floor_density), "floor_density", floor_density, "floor_density >= 0");
  Check(finite_nonneg(ceiling_density), "ceiling_density", ceiling_density, "ceiling_density >= 0");
  Check(textured_multiplier >= 1.0 && std::isfinite(textured_multiplier), "textured_multiplier",
        textured_multiplier, "textured_multiplier >= 1");
  Check(corner_density_factor > 0.0 && corner_density_factor <= 1.0, "corner_density_factor",
        corner_density_factor, "0 < corner_density_factor <= 1");
  Check(corner_noise_factor >= 1.0 && std::isfinite(corner_noise_factor), "corner_noise_factor",
        corner_noise_factor, "corner_noise_factor >= 1");
  Check(corner_zone_radius > 0.0 && std::isfinite(corner_zone_radius), "corner_zone_radius",
        corner_zone_radius, "corner_zone_radius > 0");
  Check(finite_nonneg(depth_noise_a), "depth_noise_a", depth_noise_a, "depth_noise_a >= 0");
  Check(finite_nonneg(depth_noise_b), "depth_noise_b", depth_noise_b, "depth_noise_b >= 0");
  Check(finite_nonneg(lateral_noise), "lateral_noise", lateral_noise, "lateral_noise >= 0");
  Check(min_depth > 0.0, "min_depth", min_depth, "min_depth > 0");
  Check(max_depth > min_depth && std::isfinite(max_depth), "max_depth", max_depth,
        "max_depth > min_depth");
  Check(tan_half_fov_x > 0.0 && std::isfinite(tan_half_fov_x), "tan_half_fov_x", tan_half_fov_x,
        "tan_half_fov_x > 0");
  Check(tan_half_fov_y > 0.0 && std::isfinite(tan_half_fov_y), "tan_half_fov_y", tan_half_fov_y,
        "tan_half_fov_y > 0");
  Check(far_outlier_fraction >= 0.0 && far_outlier_fraction < 0.5, "far_outlier_fraction",
        far_outlier_fraction, "0 <= far_outlier_fraction < 0.5");
  Check(misleading_fraction >= 0.0 && misleading_fraction < 0.5, "misleading_fraction",
        misleading_fraction, "0 <= misleading_fraction < 0.5");
  Check(far_outlier_fraction + misleading_fraction < 0.9, "misleading_fraction",
        misleading_fraction, "far_outlier_fraction + misleading_fraction < 0.9");
  Check(misleading_min_distance > 0.0, "misleading_min_distance", misleading_min_distance,
        "misleading_min_distance > 0");
  Check(misleading_max_distance > misleading_min_distance && misleading_max_distance <= 0.75,
        "misleading_max_distance", misleading_max_distance,
        "misleading_min_distance < misleading_max_distance <= 0.75");
  Check(finite_nonneg(drift_max), "drift_max", drift_max, "drift_max >= 0");
  Check(observation_window >= 0, "observation_window", observation_window,
        "observation_window >= 0");
  Check(max_observations_per_point >= 1, "max_observations_per_point", max_observations_per_point,
        "max_observations_per_point >= 1");
}

namespace internal {

PointModel ToPointModel(const SquareLoopOptions& o) {
  PointModel m;
  m.seed = o.seed;
  m.pose_spacing = o.pose_spacing;
  m.speed = o.speed;
  m.camera_height = o.camera_height;
  m.turn_radius = o.turn_radius;
  m.wall_density = o.wall_density;
  m.floor_density = o.floor_density;
  m.ceiling_density = o.ceiling_density;
  m.textured_multiplier = o.textured_multiplier;
  m.corner_density_factor = o.corner_density_factor;
  m.corner_noise_factor = o.corner_noise_factor;
  m.corner_zone_radius = o.corner_zone_radius;
  m.depth_noise_a = o.depth_noise_a;
  m.depth_noise_b = o.depth_noise_b;
  m.lateral_noise = o.lateral_noise;
  m.min_depth = o.min_depth;
  m.max_depth = o.max_depth;
  m.tan_half_fov_x = o.tan_half_fov_x;
  m.tan_half_fov_y = o.tan_half_fov_y;
  m.far_outlier_fraction = o.far_outlier_fraction;
  m.misleading_fraction = o.misleading_fraction;
  m.misleading_min_distance = o.misleading_min_distance;
  m.misleading_max_distance = o.misleading_max_distance;
  m.drift_max = o.drift_max;
  m.observation_window = o.observation_window;
  m.max_observations_per_point = o.max_observations_per_point;
  return m;
}

}  // namespace internal

SyntheticWorld MakeSquareLoopWorld(const SquareLoopOptions& o) {
  o.Validate();
  return internal::GenerateWorld(SquareLoopSpec(o.barren_stretches), internal::ToPointModel(o));
}

}  // namespace navspace
