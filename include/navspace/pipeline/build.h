#pragma once
/// @file
/// The pipeline from map points and trajectory to certified free space:
/// filter -> seed -> per seed (k nearest + bounding box) inflate -> mesh -> adjacency.
///
/// Seeds are processed in parallel; the result is identical for any thread count (each seed's
/// computation depends only on the inputs). Each seed works in coordinates centred on itself, so
/// maps far from the origin (offsets of 1e6) lose no accuracy.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "navspace/carving/observed_free.h"
#include "navspace/filtering/filters.h"
#include "navspace/pipeline/free_space_map.h"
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
  /// filters' robot_radius 0.5 x MapScale::local, the observed-free cell 0.25 x MapScale::local.
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// The body frame the trajectory's orientations are written in (structure/body_frame.h):
  /// camera (x right, y down, z forward), robot (x forward, y left, z up), or auto, detected
  /// from the direction of travel. The pipeline works in the camera convention, so the same
  /// poses in either frame give the same regions.
  BodyFrame body_frame = BodyFrame::kAuto;
  /// Up direction, floor and ceiling (used by the occupied policy: floor and ceiling bound
  /// every region).
  VerticalOptions vertical;
  /// Observed free space (occupied policy). Its robot_radius is taken from the filters' one.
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
  /// Worker threads; 0 = all hardware threads. [0, 1024].
  int num_threads = 0;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

/// The coordinates a build supports (InputError beyond, before any work):
/// - the points and the trajectory span at most kMaxMapExtent map units (PCL's filters work
///   in float and square distances);
/// - the local scale (MapScale::local) is at least kMinLocalScale map units (the geometric
///   tolerances are absolute below it: give the coordinates in smaller units);
/// - no coordinate exceeds kMaxCoordinateOverScale times the local scale (double precision
///   would blur the map's detail: subtract an offset);
/// - the trajectory is near the points (its typical distance to them within the points'
///   extent) and has no step longer than the points' extent that is also 100 times its median
///   step (a broken pose).
inline constexpr double kMaxMapExtent = 1e15;
inline constexpr double kMinLocalScale = 1e-6;
inline constexpr double kMaxCoordinateOverScale = 1e12;

struct BuildReport {
  /// The map's length scales; auto lengths are multiples of them, so unscaled (monocular) maps
  /// work.
  MapScale scale;
  double seed_spacing = 0.0;
  double box_half_extent = 0.0;
  int num_threads = 0;
  FilterReport filters;
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// The body frame the trajectory was read in, and why.
  BodyFrameEstimate body_frame;
  /// Filled for the occupied policy.
  VerticalEstimate vertical;
  ObservedFreeReport observed_free;
  /// Frontier walls (segments, floor to ceiling) the regions are certified against besides the
  /// kept points.
  int frontier_walls = 0;
  int seeds = 0;
  int regions = 0;
  /// Seeds with a kept point within `margin`: no region for them (listed in `blocked`), and
  /// how many seeds each reason blocked.
  int blocked_seeds = 0;
  std::vector<int> blocked;
  std::map<std::string, int> blocked_reasons;
  int certified_regions = 0;
  /// Kept points inside some region (each one a bug; reported, never silent).
  int certificate_violations = 0;
  /// Faces that keep regions under the lower ceilings (over the higher floors) of nearby tiles.
  int height_limit_faces = 0;
  int adjacency_pairs = 0;
  /// Consecutive region pairs (i, i+1) that intersect, and how many consecutive pairs there are.
  int consecutive_overlaps = 0;
  int consecutive_pairs = 0;
  /// Wall times, seconds. `carve_s` is the occupied policy's up, floor, ceiling and observed
  /// free space; `inflation_s` covers the per-seed work in parallel (inflation,
  /// certificate, vertices and facets); `assemble_s` the numbering of regions after it.
  double filter_s = 0.0, carve_s = 0.0, seeding_s = 0.0, inflation_s = 0.0, assemble_s = 0.0,
         adjacency_s = 0.0, total_s = 0.0;
};

/// Runs the pipeline. @throws InputError on empty or non-finite input, observations naming
/// missing poses or points, or when every point is filtered away; OptionError on bad options.
/// A trajectory of one pose gives one seed. Observations (which pose saw which point) serve the
/// occupied policy; without them viewers are inferred.
FreeSpaceMap BuildFreeSpace(const MapPoints& map, const Trajectory& trajectory,
                            const BuildOptions& options = {}, BuildReport* report = nullptr);
/// The same without observations.
FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options = {}, BuildReport* report = nullptr);

/// The length scales used by the auto options (see MapScale).
/// @throws InputError if there are no points or no poses.
MapScale EstimateScale(const Points& points, const Trajectory& trajectory);

/// The limits above (kMaxMapExtent; kMinLocalScale, kMaxCoordinateOverScale and the
/// trajectory's sanity, given the map's scale): InputError naming the value, the limit and what
/// to do. BuildFreeSpace checks both; EstimateScale checks the extent first.
void CheckMapExtent(const Points& points, const Trajectory& trajectory);
void CheckMapScale(const Points& points, const Trajectory& trajectory, const MapScale& scale);

}  // namespace navspace
