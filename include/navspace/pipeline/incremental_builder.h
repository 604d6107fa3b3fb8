#pragma once
/// @file
/// Incremental free space, as the paper describes for a robot that is still mapping: add
/// keyframes and the points they brought as they arrive, and get regions for the new seeds.
///
/// The result after any sequence of Add() calls equals BuildFreeSpace() on all points and poses
/// so far (points in the order added) with the same options: each region is a function of its
/// seed, the next seed and the kept points that can reach its box, and a region is recomputed
/// exactly when one of those changed (new seeds, the moved last seed, new or newly filtered
/// points near it). The filters run again over all points on each Add() (statistical outlier
/// removal is a global statistic), so an Add() costs a filter pass plus the changed regions.
///
/// Lengths cannot be `auto` here: an auto length would depend on data that has not arrived yet.
/// Not thread safe; one writer at a time.

#include <memory>
#include <vector>

#include "navspace/pipeline/build.h"

namespace navspace {

class IncrementalBuilder {
 public:
  /// @throws OptionError if options are invalid or a length the build uses is auto: those
  ///         LengthsFromData names (seed_spacing, box_half_extent, the filter lengths where a
  ///         filter is on, and under the occupied policy the filters' robot radius and the
  ///         vertical and observed-free lengths), all named in one message. The points carry no
  ///         observations here: viewers are inferred.
  explicit IncrementalBuilder(BuildOptions options);

  /// What one Add() changed. Region ids refer to map() after the call.
  struct Update {
    /// Regions of seeds that did not exist before.
    std::vector<int> new_regions;
    /// Regions of earlier seeds that were recomputed because their inputs changed.
    std::vector<int> changed_regions;
    /// Seeds whose regions were reused unchanged.
    int reused = 0;
  };

  /// Appends poses (in driving order, after those already added) and map points.
  /// @throws InputError on non-finite values, or if no pose has been added yet after this call,
  ///         or if every point so far is filtered away (the builder then keeps its last state).
  Update Add(const Trajectory& new_poses, const Points& new_points);

  const FreeSpaceMap& map() const;
  const BuildReport& report() const;
  /// All points added so far, in order.
  const Points& points() const;

  ~IncrementalBuilder();
  IncrementalBuilder(IncrementalBuilder&&) noexcept;
  IncrementalBuilder& operator=(IncrementalBuilder&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navspace
