#pragma once
/// @file
/// Which way is up, and where the floor and ceiling are. Never assumes z is up: KITTI and
/// ORB-SLAM maps have y down, and monocular maps any orientation.
///
/// Up is estimated, in order of preference:
///  1. the normal of the trajectory's plane of motion (ground robots and cars drive in a plane),
///     where the path spans a plane (second principal extent > 10 x the smallest) and agrees with
///     the camera estimate (2.) within 25 degrees, or no camera estimate exists; its sign from
///     the cameras or else from the points (the floor is the nearer side: the median distance
///     of the points below the path is the smaller one);
///  2. the cameras' mean "up" axis (-y of the shared camera body frame: x right, y down,
///     z forward), where poses have orientations that agree (mean resultant length > 0.7);
///  3. the normal of the map's dominant plane (PCL RANSAC; at least a fifth of the points on it),
///     turned so the path lies on its upper side: for a straight path without orientations;
///  4. +z, reported as a default.
/// Heights are coordinates along up. The floor (ceiling) is the dominant plane perpendicular to
/// up, found with PCL's RANSAC, among the lowest (highest) points of the columns of a grid
/// across up, taken from the points below (above) the path: walls end at floor and ceiling, so
/// their columns agree with them. Where too few columns support a plane, a height cap below
/// (above) the path stands in, as outdoors on KITTI.

#include <optional>
#include <string>

#include "navspace/core/types.h"
#include "navspace/filtering/filters.h"

namespace navspace {

struct VerticalOptions {
  /// Up direction in the map frame (normalized). nullopt: estimate.
  std::optional<Vec3> up;
  /// Floor and ceiling heights along up (map units). nullopt: estimate.
  std::optional<double> floor_height;
  std::optional<double> ceiling_height;
  /// Points within this distance of a plane support it (map units). nullopt: auto,
  /// 0.1 x MapScale::spread.
  std::optional<double> plane_tolerance;
  /// Where no plane is found: the floor this far below the lowest pose, the ceiling this far
  /// above the highest (map units). nullopt: auto, 1.5 x MapScale::spread.
  std::optional<double> height_cap;
  /// Planes may tilt this much from perpendicular to up (degrees). (0, 45].
  double max_plane_tilt_deg = 10.0;
  /// A plane needs at least this share of the columns on its side of the path, and 20 of them.
  /// (0, 1].
  double min_plane_support = 0.1;
  void Validate() const;
};

struct VerticalEstimate {
  Vec3 up = Vec3::UnitZ();
  /// "option", "motion plane", "camera axes", "dominant plane" or "default".
  std::string up_source;
  double floor_height = 0.0;
  double ceiling_height = 0.0;
  /// True where a plane of points gave the height; false for a height cap or an option.
  bool floor_from_points = false;
  bool ceiling_from_points = false;
  int floor_support = 0;
  int ceiling_support = 0;
  /// Heights of the lowest and highest pose.
  double path_min_height = 0.0;
  double path_max_height = 0.0;
};

/// @throws InputError if there are no poses; OptionError on bad options.
VerticalEstimate EstimateVertical(const Points& points, const Trajectory& trajectory,
                                  const MapScale& scale, const VerticalOptions& options = {});

}  // namespace navspace
