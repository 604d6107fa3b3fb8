#pragma once
/// @file
/// What a build reports: the map's scale, the options as resolved, what each stage did and how
/// long it took.

#include <map>
#include <string>
#include <vector>

#include "navspace/pipeline/options.h"

namespace navspace {

struct BuildReport {
  /// The map's length scales; auto lengths are multiples of them, so unscaled (monocular) maps
  /// work.
  MapScale scale;
  /// The options as resolved (ResolveOptions): every length the build used as a number, the
  /// threads that ran; what it did not use stays nullopt.
  BuildOptions options;
  FilterReport filters;
  UnknownPolicy unknown = UnknownPolicy::kOccupied;
  /// The body frame the trajectory was read in, and why.
  BodyFrameEstimate body_frame;
  /// Up and where it came from, always; floor, ceiling and tiles under the occupied policy.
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
  /// In a live map's update (IncrementalBuilder): regions whose problem changed (kept points or
  /// walls in reach, or only the nearby tiles' height limits) but not their inflation: a replay
  /// of its rounds against the change showed every new point or wall separated by a face made
  /// before its turn. The same inflation, bit for bit, its certificate brought up to date (and
  /// the region finished afresh where the height limits changed).
  int regions_replayed = 0;
  int adjacency_pairs = 0;
  /// Consecutive region pairs (i, i+1) that intersect, and how many consecutive pairs there are.
  int consecutive_overlaps = 0;
  int consecutive_pairs = 0;
  /// What the build noticed in its input and went on with (a trajectory mostly outside the
  /// points' box, say), one sentence each; the CLI prints them and report.json keeps them.
  std::vector<std::string> warnings;
  /// The per-seed work, summed over the seeds solved in this build (reused ones not counted):
  /// IRIS rounds, Newton steps of the ellipsoid solves, obstacles tested for a separating face,
  /// and the time in the inflation (rounds, certificate, repair) and in the mesh (vertices,
  /// facets, height-limit faces), summed over the threads.
  struct SeedWork {
    int seeds = 0;
    long rounds = 0, newton_iterations = 0, obstacles_tested = 0;
    double inflate_s = 0.0, mesh_s = 0.0;
    SeedWork& operator+=(const SeedWork& o) {
      seeds += o.seeds;
      rounds += o.rounds;
      newton_iterations += o.newton_iterations;
      obstacles_tested += o.obstacles_tested;
      inflate_s += o.inflate_s;
      mesh_s += o.mesh_s;
      return *this;
    }
  };
  SeedWork seed_work;
  /// Wall times, seconds. `carve_s` is up (and under the occupied policy the floor, ceiling and
  /// observed free space); `inflation_s` covers the per-seed work in parallel (inflation,
  /// certificate, vertices and facets); `assemble_s` the numbering of regions after it.
  double filter_s = 0.0, carve_s = 0.0, seeding_s = 0.0, inflation_s = 0.0, assemble_s = 0.0,
         adjacency_s = 0.0, total_s = 0.0;
};

}  // namespace navspace
