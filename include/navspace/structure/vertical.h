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
/// (above) the path stands in, as outdoors on KITTI. Heights found from points (global and per
/// tile) are rounded to an eighth of the plane tolerance, so a growing map's floor and ceiling
/// stay put while new points move their fit by less than that.
///
/// ## Local floor and ceiling
/// One height is wrong where rooms differ (a hall higher than its corridors). The same column
/// extremes, grouped by square tiles across up, give a tile a ceiling (floor) of its own where
/// they show a surface there: a band, one plane tolerance wide, of at least `min_tile_support`
/// columns (and a fifth of the tile's), more than two tolerances beyond (or inside) the global
/// height, with at most two columns ending beyond the band. A band beyond the global height
/// must also outnumber the tile's columns near it, and one inside needs fewer than three there:
/// a tile straddling the step from a corridor into a hall keeps the corridor's height unless
/// the hall dominates it. Every other tile keeps the global estimate. Regions are bounded by
/// their seed's tile and kept under (over) the lower ceilings (higher floors) of the tiles they
/// reach (inflation: exact, with one face per tile).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/core/map_scale.h"

namespace navspace {

/// Two unit axes across `up` (unit length), right-handed with it (e1 x e2 = up): e1 is the map's
/// x axis projected across up (its y axis where x is nearly up), so both follow the map's axes
/// where up is close to one of them. Tiles are laid along them; top views draw e1 to the right
/// and e2 up the page, as seen from above.
std::pair<Vec3, Vec3> AxesAcross(const Vec3& up);

struct VerticalOptions {
  /// Up direction in the map frame (normalized). nullopt: estimate.
  std::optional<Vec3> up;
  /// Floor and ceiling heights along up (map units). nullopt: estimate.
  std::optional<double> floor_height;
  std::optional<double> ceiling_height;
  /// A floor (ceiling) plane found by an earlier estimate, to hold: where given and
  /// floor_height (ceiling_height) is not, the estimate keeps it as its floor from points (tiles
  /// with floors of their own are still estimated about it) unless the fit to these points finds
  /// a plane more than 2 x plane_tolerance from it, or the trajectory reaches it; the fit stands
  /// then. IncrementalBuilder holds its last build's planes so: a live map's floor and ceiling
  /// stay put while their fit wavers between nearby planes (ORB-SLAM2's floor between -0.66 and
  /// -0.77, its ceiling between a plane and none).
  std::optional<double> held_floor_height;
  std::optional<double> held_ceiling_height;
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
  /// Estimate floor and ceiling per tile as well (see the file comment). Heights given as
  /// options are global.
  bool local_heights = true;
  /// Side of the tiles (map units). nullopt: auto, 16 x the plane tolerance (4 x 4 columns of
  /// the grid the extremes come from).
  std::optional<double> tile_size;
  /// Columns a tile's own band needs, [3, 1000].
  int min_tile_support = 5;
  void Validate() const;
};

struct VerticalEstimate {
  Vec3 up = Vec3::UnitZ();
  /// "option", "motion plane", "camera axes", "dominant plane" or "default".
  std::string up_source;
  double floor_height = 0.0;
  double ceiling_height = 0.0;
  /// True where a plane of points gave the height, or a held height stood (then `support` is
  /// the fit's, which may have found no plane); false for a height cap or an option.
  bool floor_from_points = false;
  bool ceiling_from_points = false;
  /// True where the height is VerticalOptions::held_floor_height (held_ceiling_height) kept.
  bool floor_held = false;
  bool ceiling_held = false;
  int floor_support = 0;
  int ceiling_support = 0;
  /// Heights of the lowest and highest pose.
  double path_min_height = 0.0;
  double path_max_height = 0.0;

  /// Tiles with a floor or ceiling of their own: squares of `tile_size` across up, tile (i, j)
  /// covering e1 . (x - tile_origin) in [i, i + 1) x tile_size and likewise along e2, with e1
  /// the map's x axis projected across up (y where x is nearly up) and e2 = up x e1. Within a
  /// tile its own heights hold over the rectangle its band's columns span (`min`, `max`, in
  /// those coordinates): a tile straddling a hall's edge does not lend the hall's ceiling to
  /// the corridor beside it. Sorted by (i, j); everywhere else the global heights hold.
  struct Tile {
    long i = 0, j = 0;
    double floor_height = 0.0, ceiling_height = 0.0;
    /// Columns of the tile's own band; 0 where it has the global height.
    int floor_support = 0, ceiling_support = 0;
    Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();
  };
  double tile_size = 0.0;
  Vec3 tile_origin = Vec3::Zero();
  std::vector<Tile> tiles;

  /// Floor and ceiling over x.
  double FloorAt(const Vec3& x) const;
  double CeilingAt(const Vec3& x) const;
  /// Over all tiles.
  double LowestFloor() const;
  double HighestCeiling() const;
  /// A rectangle across up with one floor and one ceiling: corner (at height 0 along up) and
  /// sides, in the map frame.
  struct Patch {
    Vec3 corner = Vec3::Zero(), side1 = Vec3::Zero(), side2 = Vec3::Zero();
    double floor_height = 0.0, ceiling_height = 0.0;
  };
  /// Patches covering the tiles within `reach` of x across up (a tile's own rectangle, the rest
  /// of the tile around it, whole tiles with the global heights).
  std::vector<Patch> PatchesNear(const Vec3& x, double reach) const;
};

/// Up alone, by steps 1-4 of the file comment (what the free policy, which bounds regions by no
/// floor or ceiling, still needs for pictures and exports).
struct UpEstimate {
  Vec3 up = Vec3::UnitZ();
  /// "option", "motion plane", "camera axes", "dominant plane" or "default".
  std::string source;
};

/// @param given an up direction to take as it is (normalized): source "option".
/// @param plane_tolerance how far from the map's dominant plane a point still lies on it (for a
///   straight path without orientations), or 0.1 x MapScale::spread where not given (as
///   ResolveVerticalOptions makes VerticalOptions::plane_tolerance).
/// @throws InputError if there are no poses; OptionError if `given` is not finite or zero.
UpEstimate EstimateUp(const Points& points, const Trajectory& trajectory, const MapScale& scale,
                      const std::optional<Vec3>& given = std::nullopt,
                      const std::optional<double>& plane_tolerance = std::nullopt);

/// @throws InputError if there are no poses; OptionError on bad options.
/// `options` with the auto lengths as numbers for a map of `scale`, where a floor or ceiling is
/// fitted (not both given): plane_tolerance 0.1 x MapScale::spread, height_cap
/// 1.5 x MapScale::spread, and with local heights tile_size 16 x plane_tolerance.
VerticalOptions ResolveVerticalOptions(const VerticalOptions& options, const MapScale& scale);

/// Auto lengths are resolved as ResolveVerticalOptions does.
VerticalEstimate EstimateVertical(const Points& points, const Trajectory& trajectory,
                                  const MapScale& scale, const VerticalOptions& options = {});

}  // namespace navspace
