#pragma once
/// @file
/// The pipeline from map points and trajectory to certified free space:
/// filter -> seed -> per seed (k nearest + bounding box) inflate -> mesh -> adjacency.
///
/// Seeds are processed in parallel; the result is identical for any thread count (each seed's
/// computation depends only on the inputs). Each seed works in coordinates centred on itself, so
/// maps far from the origin (offsets of 1e6) lose no accuracy.

#include <optional>
#include <string>
#include <vector>

#include "navspace/filtering/filters.h"
#include "navspace/free_space_map.h"
#include "navspace/inflation/iris.h"

namespace navspace {

struct BuildOptions {
  FilterOptions filters;
  /// Arc length between seeds (map units). nullopt: auto, 1 x MapScale::local.
  std::optional<double> seed_spacing;
  /// Half side of the axis-aligned box about each seed that bounds its region (map units).
  /// nullopt: auto, max(3 x MapScale::local, MapScale::spread, 1.5 x seed_spacing), so the box
  /// holds the next seed and reaches the structure around the path.
  std::optional<double> box_half_extent;
  /// Nearest kept points each seed's inflation works with. The region is still certified
  /// against every kept point in its box. [1, 1000000].
  int k_nearest = 1000;
  InflationOptions inflation;
  /// Worker threads; 0 = all hardware threads. [0, 1024].
  int num_threads = 0;
  /// Throws OptionError naming field, value and rule.
  void Validate() const;
};

struct BuildReport {
  /// The map's length scales; auto lengths are multiples of them, so unscaled (monocular) maps
  /// work.
  MapScale scale;
  double seed_spacing = 0.0;
  double box_half_extent = 0.0;
  int num_threads = 0;
  FilterReport filters;
  int seeds = 0;
  int regions = 0;
  /// Seeds with a kept point within `margin`: no region for them (listed in `blocked`).
  int blocked_seeds = 0;
  std::vector<int> blocked;
  int certified_regions = 0;
  /// Kept points inside some region (each one a bug; reported, never silent).
  int certificate_violations = 0;
  int adjacency_pairs = 0;
  /// Consecutive region pairs (i, i+1) that intersect, and how many consecutive pairs there are.
  int consecutive_overlaps = 0;
  int consecutive_pairs = 0;
  /// Wall times, seconds. `inflation_s` covers the per-seed work in parallel (inflation,
  /// certificate, vertices and facets); `assemble_s` the numbering of regions after it.
  double filter_s = 0.0, seeding_s = 0.0, inflation_s = 0.0, assemble_s = 0.0, adjacency_s = 0.0,
         total_s = 0.0;
};

/// Runs the pipeline. @throws InputError on empty or non-finite input, or when every point is
/// filtered away; OptionError on bad options. A trajectory of one pose gives one seed.
FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options = {}, BuildReport* report = nullptr);

/// The length scales used by the auto options (see MapScale).
/// @throws InputError if there are no points or no poses.
MapScale EstimateScale(const Points& points, const Trajectory& trajectory);

}  // namespace navspace
