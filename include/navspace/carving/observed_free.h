#pragma once
/// @file
/// Observed free space (2.5-D): which columns of a grid across "up" the map has actually seen
/// free. Space swept by the robot along its path, and space crossed by viewing rays (camera
/// centre to map point, stopped short of the point by its depth noise), is observed free; the
/// rest is unknown. A column is free where any of its cells between floor and ceiling is: cameras
/// near the floor rarely see the ceiling, so a full 3-D map would leave most of the corridor
/// unknown. Rays are traversed cell by cell (a 3-D digital differential analyser, as OctoMap's
/// computeRayKeys, without its 2^16-cell limit) in a frame whose z is up. A ray that passes
/// through a cell holding another kept point before its end is not trusted and marks nothing.
///
/// Unknown columns that border free ones are the frontier: the inflation treats vertical walls,
/// floor to ceiling, on the edges they share with free columns as obstacle segments, so regions
/// stay inside seen space.

#include <cstdint>
#include <optional>
#include <unordered_set>
#include <utility>
#include <vector>

#include "navspace/core/types.h"
#include "navspace/core/map_scale.h"
#include "navspace/structure/vertical.h"

namespace navspace {

struct ObservedFreeOptions {
  /// Grid cell size (map units). nullopt: auto, 0.25 x MapScale::local (0.15 m on the built-in
  /// world; the builder resolves it). Finer cells leave holes between sparse rays, coarser ones
  /// let regions reach further past the surfaces.
  std::optional<double> cell_size;
  /// Depth noise as a fraction of the depth (monocular maps have no scale, so it is relative).
  /// [0, 1).
  double relative_depth_noise = 0.03;
  /// Rays stop this many noise sigmas short of their point. >= 0.
  double noise_sigmas = 2.0;
  /// ... and at least this short (map units). nullopt: auto, one cell.
  std::optional<double> min_ray_stop;
  /// Radius of the robot's swept volume (map units), observed free along the path. >= 0.
  double swept_radius = 0.0;
  /// Where the input names no viewers of a point (plain point clouds), its viewers are inferred
  /// by geometry over the whole trajectory: the poses within `max_range` that have it in front
  /// of the camera inside a cone of this full angle about the optical axis (body z; any
  /// direction where a pose has no orientation), degrees, (0, 180]. 90 is about a common
  /// camera's horizontal field of view; wider credits the point to poses that did not see it,
  /// and their rays through walls without features carve space that was never seen.
  double field_of_view_deg = 90.0;
  /// ... at most this many per point, spread evenly along the path length over which the point
  /// is in view, [1, 64]. The candidates are viewpoints every `viewer_spacing` of path length,
  /// interpolated between the poses (and every pose that turned 15 degrees on the spot), so the
  /// carve does not depend on how densely the trajectory is sampled (keyframes or 30 Hz). 24
  /// judges `max_blocked_share` on enough rays: with 8, outliers behind a featureless stretch of
  /// wall pass it by chance and carve a wedge into the solid behind (high_hall, 4x denser poses:
  /// 2.4% unsafe against 1.8%). The rays of a point already decided distrusted are not traced.
  int max_inferred_viewers = 24;
  /// Path length between candidate viewpoints (map units). nullopt: auto, one cell.
  std::optional<double> viewer_spacing;
  /// Longest trusted ray (map units). nullopt: auto, 4 x MapScale::spread.
  std::optional<double> max_range;
  /// Two rules for inferred viewers only (rays of observations the input gives are trusted as
  /// they are, unless blocked). A point whose inferred rays are blocked by other kept points more
  /// often than this share lies behind a surface, seen through a gap or a stretch without
  /// features (a far outlier beyond a wall, typically): none of its rays is trusted. [0, 1];
  /// 1 trusts every unblocked ray.
  double max_blocked_share = 1.0 / 3.0;
  /// ... and a column is seen free where trusted rays to at least this many different points,
  /// from at least two different viewpoints (one where this is 1), cross it (or the robot drove
  /// through it), [1, 16]. With 1, rays to a lone outlier beyond a wall without features carve a
  /// fan of free columns through the wall, and rays from one viewpoint to outliers in a line a
  /// thin wedge; rays to the points of a real surface cross each other in front of it.
  int min_points_per_column = 2;
  /// Worker threads for the rays; 0 = every core the process may use. The result does not depend on
  /// it.
  int num_threads = 0;
  void Validate() const;
};

/// The grid and its columns. Coordinates (i, j) index cells across up in the frame
/// (e1, e2, up) about `origin`.
class ObservedFreeMap {
 public:
  enum class Column : std::uint8_t { kUnknown = 0, kFree = 1 };

  ObservedFreeMap() = default;
  ObservedFreeMap(const Vec3& origin, const Vec3& up, double cell, double floor_height,
                  double ceiling_height);

  double cell_size() const { return cell_; }
  const Vec3& up() const { return up_; }
  double floor_height() const { return floor_; }
  double ceiling_height() const { return ceiling_; }

  /// The column holding x (its coordinates across up).
  std::pair<long, long> ColumnOf(const Vec3& x) const;
  Column state(long i, long j) const;
  void MarkFree(long i, long j);
  /// The same for a column given by its Key.
  void MarkFreeKey(long long key);
  /// A column's key: (i, j) packed into one integer.
  static long long Key(long i, long j) {
    // Shifted as unsigned: a negative i shifted as signed is undefined before C++20.
    return static_cast<long long>((static_cast<unsigned long long>(i) << 32) ^
                                  (static_cast<unsigned long long>(j) & 0xffffffffULL));
  }
  bool IsFree(const Vec3& x) const {
    const auto c = ColumnOf(x);
    return state(c.first, c.second) == Column::kFree;
  }

  int free_columns() const { return static_cast<int>(free_.size()); }
  /// The free columns, in the order they were first marked.
  const std::vector<std::pair<long, long>>& free_list() const { return free_cells_; }
  /// Unknown columns with a free 8-neighbour.
  std::vector<std::pair<long, long>> FrontierColumns() const;
  /// Vertical walls from floor to ceiling on the edges frontier columns share with free
  /// 4-neighbours (at the corners and midpoints), or at the centre of a frontier column that
  /// touches seen space only diagonally: the obstacle segments that keep regions out of unknown
  /// space.
  Segments FrontierWalls() const;
  /// Centre of column (i, j) at height h.
  Vec3 ColumnCentre(long i, long j, double h) const;

 private:
  Vec3 origin_ = Vec3::Zero(), up_ = Vec3::UnitZ(), e1_ = Vec3::UnitX(), e2_ = Vec3::UnitY();
  double cell_ = 1.0, floor_ = 0.0, ceiling_ = 1.0;
  std::unordered_set<long long> free_;
  std::vector<std::pair<long, long>> free_cells_;
};

struct ObservedFreeReport {
  double cell_size = 0.0;
  int rays = 0;
  int rays_blocked = 0;
  int rays_too_short = 0;
  /// Points whose rays were mostly blocked (see max_blocked_share), and their unblocked rays,
  /// which marked nothing.
  int distrusted_points = 0;
  int rays_distrusted = 0;
  /// Inferred rays of a point left untraced once enough of its others were blocked to distrust
  /// it whatever they showed (not counted in `rays`).
  int rays_skipped = 0;
  /// Viewers inferred by geometry (points without observations), the points that got at least
  /// one, and the candidate viewpoints along the path they were chosen among.
  int inferred_observations = 0;
  int points_with_inferred_viewers = 0;
  int candidate_viewers = 0;
  /// Columns crossed by trusted rays too few to see them free (fewer than
  /// `min_points_per_column` points, or one viewpoint): left unknown.
  int columns_unsupported = 0;
  int free_columns = 0;
  int frontier_columns = 0;
  /// Area seen free (map units^2), and the area of the grid's bounding rectangle around it that
  /// stays unknown.
  double free_area = 0.0;
  double unknown_area = 0.0;
};

/// @throws InputError naming the first observation whose pose or point index is out of range.
void CheckObservations(const MapPoints& map, size_t num_poses);

/// Builds the observed-free map. `observations` may be empty: viewers are then inferred.
/// @throws InputError if an observation names a pose or point that does not exist.
/// `options` with the auto lengths as numbers for a map of `scale`: cell_size
/// 0.25 x MapScale::local, min_ray_stop and viewer_spacing 1 x cell_size, max_range
/// 4 x MapScale::spread.
ObservedFreeOptions ResolveObservedFreeOptions(const ObservedFreeOptions& options,
                                               const MapScale& scale);

/// Auto lengths are resolved as ResolveObservedFreeOptions does.
ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report = nullptr);

}  // namespace navspace
