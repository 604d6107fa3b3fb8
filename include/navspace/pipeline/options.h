#pragma once
/// @file
/// The options of a build, and the one place where their `auto` lengths become numbers
/// (ResolveOptions). Every auto length is a multiple of one of the map's length scales
/// (core/map_scale.h), so maps without metric scale (monocular SLAM) work.

#include <optional>
#include <string>
#include <vector>

#include "navspace/carving/observed_free.h"
#include "navspace/core/map_scale.h"
#include "navspace/filtering/filters.h"
#include "navspace/inflation/iris.h"
#include "navspace/structure/body_frame.h"
#include "navspace/structure/vertical.h"

namespace navspace {

/// What space the map has not seen counts as.
enum class UnknownPolicy {
  /// Unknown space is free: regions grow among the map points alone (the paper's behaviour).
  kFree,
  /// Unknown space is occupied: regions stay inside space seen free (carving/observed_free.h),
  /// between floor and ceiling; the frontier of unknown columns acts as obstacles.
  kOccupied,
};
const char* ToString(UnknownPolicy policy);
/// "free" or "occupied"; throws OptionError otherwise.
UnknownPolicy ParseUnknownPolicy(const std::string& name);

struct BuildOptions {
  FilterOptions filters;
  /// See UnknownPolicy. The safe kOccupied is the default; kFree is the paper's behaviour.
  /// Under kOccupied the auto lengths are finer: seed_spacing 0.35 x MapScale::local (regions
  /// stop at the frontier, so more of them are needed to fill seen space), the
  /// filters' swept_radius 0.5 x MapScale::local, the observed-free cell 0.25 x MapScale::local.
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// The body frame the trajectory's orientations are written in (structure/body_frame.h):
  /// camera (x right, y down, z forward), robot (x forward, y left, z up), or auto, detected
  /// from the direction of travel. The pipeline works in the camera convention, so the same
  /// poses in either frame give the same regions.
  BodyFrame body_frame = BodyFrame::kAuto;
  /// Up direction, floor and ceiling (used by the occupied policy: floor and ceiling bound
  /// every region).
  VerticalOptions vertical;
  /// Observed free space (occupied policy). Its swept_radius and num_threads are resolved from
  /// the filters' robot radius and num_threads (ResolveOptions).
  ObservedFreeOptions observed_free;
  /// Arc length between seeds (map units). nullopt: auto, 1 x MapScale::local (0.35 x under the
  /// occupied policy).
  std::optional<double> seed_spacing;
  /// Half side of the axis-aligned box about each seed that bounds its region (map units).
  /// nullopt: auto, max(3 x MapScale::local, MapScale::spread, 1.5 x seed_spacing), so the box
  /// holds the next seed and reaches the structure around the path; under the occupied policy
  /// also at least the floor-to-ceiling height; at most the extent of the map points (their
  /// bounding box's diagonal), which a given value may not exceed either (a seed is blocked by
  /// points within a fraction of the box, so a box far beyond the map blocks every seed).
  std::optional<double> box_half_extent;
  /// Nearest kept points each seed's inflation works with. The region is still certified
  /// against every kept point in its box. [1, 1000000].
  int k_nearest = 1000;
  /// At most this many seeds (so regions) along the path: a seed_spacing too fine for the
  /// path's length is an OptionError naming both, instead of a build that runs for minutes and
  /// gigabytes. [1, 10000000].
  int max_seeds = 20000;
  InflationOptions inflation;
  /// Worker threads; 0 = every core the process may use (its affinity mask). [0, 1024]; more
  /// than the cores split the work as for that many, run on the cores.
  int num_threads = 0;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

/// `options` with every auto length the build uses made a number for a map of `scale`, and
/// num_threads a count (0: the cores the process may use). What the build does
/// not use stays nullopt: the vertical and observed-free lengths under UnknownPolicy::kFree, a
/// filter's distance when that filter is off. Lengths given stay as given. The rules, each written
/// here only (the stages resolve their own options the same way when called alone):
/// - seed_spacing: 1 x local (0.35 x local under kOccupied: regions stop at the frontier, so more
///   of them are needed to fill seen space);
/// - box_half_extent: max(3 x local, spread, 1.5 x seed_spacing, height), at most the extent;
/// - filters (ResolveFilterOptions): trajectory_distance 3 x spread, swept_radius 0.25 x local
///   (0.5 x local under kOccupied, where it is also the observed-free sweep's radius);
/// - vertical (ResolveVerticalOptions): plane_tolerance 0.1 x spread, height_cap 1.5 x spread,
///   tile_size 16 x plane_tolerance;
/// - observed_free (ResolveObservedFreeOptions): cell_size 0.25 x local, min_ray_stop and
///   viewer_spacing 1 x cell_size, max_range 4 x spread; swept_radius and num_threads from the
///   filters' and the build's.
/// @throws OptionError for invalid options (Validate), or a box_half_extent beyond the extent.
BuildOptions ResolveOptions(const BuildOptions& options, const MapScale& scale);

/// The names (as in report.json: "seed_spacing", "filters.swept_radius", ...) of the auto
/// lengths that ResolveOptions would take from the data: the ones that depend on a map's
/// scale. Empty when every length the build uses is given.
std::vector<std::string> LengthsFromData(const BuildOptions& options);

}  // namespace navspace
