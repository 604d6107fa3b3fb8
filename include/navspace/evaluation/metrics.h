#pragma once
/// @file
/// Metrics of a FreeSpaceMap against the exact ground truth of its world: the reference paper's
/// boundary error (Chen & Liu, Sec. V-B) and Monte Carlo volume metrics (coverage, unsafe volume).
/// Frame and units: the truth is in its world frame (z up), the map in its own; the map is brought
/// into the world frame by GroundTruth::map_from_world (the identity for the built-in worlds as
/// built, a turn for `demo-data --map-frame y-down`), so "the x-y plane" below is the world's
/// floor plan whichever way the map's axes point. Lengths in the map's units.
/// All functions are pure and thread-safe; they keep no reference to their arguments.
///
/// ## Boundary error (per wall / evaluation area)
/// Hull vertices (in the world frame) are projected onto the x-y plane (all of them, whatever
/// their z). Wall w with
/// length L, unit direction e and inward normal n has the area {a + t e + s n : 0 <= t <= L,
/// 0 <= s <= band_depth}, split along the wall into N = max(1, round(L / cell_length)) equal
/// cells. A projected vertex v with t = (v - a).e, s = (v - a).n is a candidate of w's cell at t if
///   - v lies in the floor plan and 0 <= s <= band_depth (inside the area), or
///   - v lies outside the floor plan (beyond a wall: a leak) and w is the wall nearest to v
///     (ties: the first in GroundTruth::walls). Such vertices count as errors of the wall they most
///     likely leaked through, at their full distance |s|, however far out they are.
/// Per cell the boundary point is the candidate with the smallest s (the outermost: nearest the
/// wall from the free side, farthest beyond it from the other side); its error is |s|. A cell
/// without candidates gets a false point at the middle of its inner edge (s = band_depth), with
/// error band_depth. Vertices whose t falls outside [0, L] are not counted by this metric.
/// SSD sums the squared errors of all cells, false points included; MSE = SSD / cells.
///
/// ## Volume metrics (Monte Carlo, deterministic given `seed`)
/// - Coverage: `samples` points uniform in the truth's bounds (recomputed from its polygons); of
///   those in the free space F, the share inside at least one region. Estimates vol(F n U) /
///   vol(F), U = union of regions.
/// - Unsafe shares: `samples` points drawn from the regions' bounding boxes, a box chosen with
///   probability proportional to its volume, a point uniform in it. A point x drawn for region i
///   gets weight 1[x in P_i] / c(x), c(x) = number of regions containing x, which makes the
///   estimator of vol(U) = sum_i vol(box_i) * mean(weight) unbiased however much regions overlap
///   (Karp-Luby). unsafe_share = weighted share of points outside F; deep_unsafe_share = of points
///   farther than `deep_unsafe_depth` from F (exact distance to F).
/// Shares are ratio estimators; the standard errors given are the usual binomial / delta-method
/// ones. With no region (or zero union volume) coverage and the unsafe shares are 0.
/// A region's bounding box is that of its `vertices`, or of the vertices computed from its
/// polytope where `vertices` is empty. @pre Regions are bounded (the builder guarantees it);
/// an unbounded or empty polytope without vertices is skipped and counted in `regions_skipped`.

#include <cstdint>
#include <string>
#include <vector>

#include "navspace/pipeline/free_space_map.h"
#include "navspace/world/ground_truth.h"

namespace navspace {

struct EvaluationOptions {
  /// Length of the boundary cells along each wall, map units, > 0 (at most 2e5 cells in all).
  double cell_length = 0.25;
  /// Monte Carlo samples for coverage, and again for the unsafe shares, 1000 to 1e7.
  int samples = 200000;
  /// Seed of the Monte Carlo sampler (std::mt19937_64, distributions implemented in navspace).
  std::uint64_t seed = 1;
  /// Depth beyond which region volume outside the free space counts as deeply unsafe, >= 0.
  double deep_unsafe_depth = 0.25;
  /// Throws OptionError ("EvaluationOptions.FIELD = VALUE. Violated constraint: RULE").
  void Validate() const;
};

/// One cell of an evaluation area.
struct BoundaryCell {
  /// Cell extent along the wall, [t0, t1], map units from the wall's `a`.
  double t0 = 0.0, t1 = 0.0;
  /// True where no vertex fell in the cell and `point` is the false point.
  bool false_point = false;
  /// The boundary point (x-y) and its signed offset s from the wall (positive on the free side).
  Vec2 point = Vec2::Zero();
  double offset = 0.0;
  /// |offset|.
  double error = 0.0;
};

/// Boundary error of one wall's area.
struct AreaError {
  int area = 0;
  bool outer = false;
  int wall = 0;  ///< Index into GroundTruth::walls.
  int cells = 0;
  int boundary_points = 0;  ///< Cells with a real vertex.
  int false_points = 0;     ///< Cells without: boundary_points + false_points = cells.
  int outside_points = 0;   ///< Cells whose boundary point lies beyond the wall (offset < 0).
  double ssd = 0.0;         ///< Sum of squared errors over all cells.
  double mse = 0.0;         ///< ssd / cells.
  double max_error = 0.0;
  std::vector<BoundaryCell> cell_details;
};

/// Sums over a group of areas (outer: 1-4, inner: 5-8 in the square loop).
struct AreaGroupError {
  int areas = 0, cells = 0, boundary_points = 0, false_points = 0, outside_points = 0;
  double ssd = 0.0;
  double mse = 0.0;  ///< ssd / cells (0 without cells).
};

struct VolumeMetrics {
  /// Exact volume of the true free space.
  double free_volume = 0.0;
  /// Estimated volume of the union of regions, and its standard error.
  double union_volume = 0.0;
  double union_volume_stderr = 0.0;
  /// vol(F n U) / vol(F), and its standard error.
  double coverage = 0.0;
  double coverage_stderr = 0.0;
  /// vol(U \ F) / vol(U), and its standard error.
  double unsafe_share = 0.0;
  double unsafe_share_stderr = 0.0;
  /// vol({x in U : dist(x, F) > deep_unsafe_depth}) / vol(U), and its standard error.
  double deep_unsafe_share = 0.0;
  double deep_unsafe_share_stderr = 0.0;
  /// Absolute volumes: unsafe_share * union_volume, deep_unsafe_share * union_volume.
  double unsafe_volume = 0.0;
  double deep_unsafe_volume = 0.0;
  /// Coverage samples that fell in F (the effective sample size of `coverage`).
  int coverage_samples_in_free = 0;
  int union_samples = 0;
  int regions_skipped = 0;
};

struct EvaluationReport {
  std::string world;  ///< GroundTruth::name.
  EvaluationOptions options;
  int regions = 0;
  int vertices = 0;              ///< Projected hull vertices considered.
  std::vector<AreaError> areas;  ///< One per wall, in GroundTruth::walls order.
  AreaGroupError outer, inner, all;
  VolumeMetrics volume;
};

/// The boundary error of every wall's area. Throws OptionError on invalid options.
std::vector<AreaError> ComputeBoundaryErrors(const FreeSpaceMap& map, const GroundTruth& truth,
                                             const EvaluationOptions& options = {});

/// Sums area errors over those with the given `outer` flag (or all of them).
AreaGroupError SumAreas(const std::vector<AreaError>& areas, bool outer);
AreaGroupError SumAllAreas(const std::vector<AreaError>& areas);

/// Coverage and unsafe volume. Throws OptionError on invalid options.
VolumeMetrics ComputeVolumeMetrics(const FreeSpaceMap& map, const GroundTruth& truth,
                                   const EvaluationOptions& options = {});

/// Everything above.
EvaluationReport Evaluate(const FreeSpaceMap& map, const GroundTruth& truth,
                          const EvaluationOptions& options = {});

/// JSON object, format "navspace.evaluation/1", with every figure, the options used and the cells
/// of each area (for plotting the approximate boundary as in the paper's Fig. 10).
std::string ToJson(const EvaluationReport& report);
/// A fixed-width table for people: one row per area, the outer/inner totals, the volume metrics.
std::string ToTable(const EvaluationReport& report);

}  // namespace navspace
