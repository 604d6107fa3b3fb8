#pragma once
/// @file
/// Incremental free space, as the paper describes for a robot that is still mapping: add
/// keyframes and the points they brought as they arrive (with which keyframe saw which point,
/// where the SLAM system says so), and get regions for the new seeds.
///
/// The lengths the build takes from the map's scale (`auto`) are fixed once, at the first build:
/// the first `warmup_keyframes` keyframes are buffered, then the auto lengths are resolved from
/// the data so far and kept for every later build (options() gives them). Given lengths stay as
/// given. The body frame is not fixed: it is detected again on every build from the whole
/// trajectory (a hand-held camera's first keyframes can travel sideways
/// like a robot, and the wrong frame turns up upside down). Up is estimated on every build too,
/// but the up of the last build is held while the estimate stays near it (it moves a little
/// with every keyframe, and every region's floor and ceiling faces follow it): within twice the
/// median of its last 16 steps, from 0.25 degrees for a ground robot's steady plane of motion
/// to 2 for a hand-held camera's (a median 0.6 degrees a keyframe on ORB-SLAM2). options() then
/// carries it as given. Under a held or given up, the floor and ceiling planes of the last
/// build are held too (VerticalOptions::held_floor_height, which options() carries) while
/// their fit stays within two plane tolerances of them or finds no plane, and the path does not
/// reach them: ORB-SLAM2's floor fit wavers between planes 0.1 apart, its ceiling between a
/// plane and none. Update::structure_changed says where the structure moved all the same.
///
/// From then on the result after any sequence of Add() calls equals BuildFreeSpace() on all
/// points, poses and observations so far (points in the order added) with options(): each region
/// is a function of its seed, the next seed and the kept points (and frontier walls, floor and
/// ceiling) that can reach its box, and a region is recomputed exactly when one of those changed
/// (new seeds, the moved last seed, new or newly filtered points near it, new seen space next to
/// it). The filters, the vertical structure and the observed free space are computed again over
/// everything on each Add() (statistical outlier removal is a global statistic, and so are up,
/// floor and ceiling), so an Add() costs those passes plus the changed regions. Floor and
/// ceiling fitted to points are rounded (see structure/vertical.h), so far regions are reused
/// under the occupied policy while the fits stay within a rounding step.
/// Not thread safe; one writer at a time.

#include <memory>
#include <vector>

#include "navspace/pipeline/build.h"

namespace navspace {

class IncrementalBuilder {
 public:
  /// Keyframes buffered before the first build (when the auto lengths are fixed), by default.
  static constexpr int kDefaultWarmupKeyframes = 20;

  /// @param warmup_keyframes keyframes to gather before the first build, [1, 1e6]; where every
  ///        length is given, the first Add() builds whatever this says.
  /// @throws OptionError if options are invalid.
  explicit IncrementalBuilder(BuildOptions options = {},
                              int warmup_keyframes = kDefaultWarmupKeyframes);

  /// What one Add() changed. Region ids refer to map() after the call.
  struct Update {
    /// False while the first keyframes are buffered (no map yet).
    bool built = false;
    /// Regions of seeds that did not exist before.
    std::vector<int> new_regions;
    /// Regions of earlier seeds that were recomputed because their inputs changed.
    std::vector<int> changed_regions;
    /// Seeds whose regions were reused: the same polytope (a replayed region's certificate
    /// counts the points now in reach).
    int reused = 0;
    /// Of the reused and changed regions, those whose problem changed (kept points or walls in
    /// reach, or a nearby tile's height limit) but were not inflated again: a replay of the
    /// inflation's rounds showed every new point and wall separated by a face made before its
    /// turn, so the inflation is the same (a region changes then only where a nearby tile's
    /// ceiling or floor moved its limiting face).
    int replayed = 0;
    /// True where up, floor, ceiling or a tile's heights differ from the last build's (every
    /// region's floor and ceiling faces may then have moved); false for the first build.
    bool structure_changed = false;
    /// Wall time of the call, seconds.
    double time_s = 0.0;
  };

  /// Appends poses (in driving order, after those already added), map points and observations.
  /// An observation's pose indexes every pose added so far (these included), its point every
  /// point added so far (so a keyframe can see earlier points again).
  /// @throws InputError on non-finite values, an observation naming a missing pose or point, no
  ///         pose so far, or every point so far filtered away; OptionError where a fixed length
  ///         is out of the data's range. The builder then keeps its last state.
  Update Add(const Trajectory& new_poses, const Points& new_points,
             const std::vector<Observation>& new_observations = {});

  /// One keyframe: its pose, the points it observed first, and the indices (into points()) of
  /// earlier points it observed again.
  Update AddKeyframe(const Pose& pose, const Points& new_points,
                     const std::vector<int>& seen_again = {});

  const FreeSpaceMap& map() const;
  const BuildReport& report() const;
  /// The options of the last build: those given, with the auto lengths as fixed at the first
  /// build, the up it held (if it held one) and the floor and ceiling heights passed to it to
  /// hold (VerticalOptions::held_floor_height; none where its up moved), so that
  /// BuildFreeSpace with them equals map(); those given before it.
  const BuildOptions& options() const;
  /// True once the first build ran.
  bool built() const;
  /// All points added so far, in order, and the observations.
  const Points& points() const;
  const std::vector<Observation>& observations() const;
  const Trajectory& trajectory() const;

  ~IncrementalBuilder();
  IncrementalBuilder(IncrementalBuilder&&) noexcept;
  IncrementalBuilder& operator=(IncrementalBuilder&&) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navspace
