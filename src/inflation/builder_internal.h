#pragma once
// Pieces of the pipeline shared by the batch builder and the incremental one, so that both
// compute each region by the same function of the same inputs.

#include <string>
#include <vector>

#include "core/clock_internal.h"
#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/builder.h"
#include "navspace/seeding/seeds.h"

namespace navspace::internal {

inline Polytope Translate(const Polytope& P, const Vec3& by) {
  return Polytope(P.A(), P.b() + P.A() * by);
}

/// Regions count as adjacent when their intersection holds a ball deeper than this.
inline double TouchTolerance(double box_half_extent) { return 1e-9 * box_half_extent; }

/// Everything one seed's region depends on, in coordinates centred on the seed. Two equal
/// problems give bit-identical regions.
struct SeedProblem {
  Vec3 origin = Vec3::Zero();
  double path_length = 0.0;
  bool has_next = false;
  Vec3 next = Vec3::Zero();
  /// Kept points within the box grown by margin: the k_nearest nearest
  /// first, in order (ties by index), then the rest by index.
  Points in_reach;
  /// Frontier walls that can meet the box grown by margin, by index.
  Segments walls_in_reach;
  /// Extra bounding faces (floor and ceiling), in coordinates centred on the seed.
  Polytope::MatrixX3 extra_A;
  Eigen::VectorXd extra_b;
  bool operator==(const SeedProblem& o) const {
    return origin == o.origin && path_length == o.path_length && has_next == o.has_next &&
           (!has_next || next == o.next) && in_reach == o.in_reach && walls_in_reach == o.walls_in_reach &&
           extra_A == o.extra_A &&
           extra_b == o.extra_b;
  }
};

struct SeedOutcome {
  RegionStatus status = RegionStatus::kConverged;
  std::string message;
  Region region;  // id unset; valid unless status is kSeedBlocked
};

/// Walls with a kd-tree over their midpoints, for gathering those near a seed.
struct WallIndex {
  explicit WallIndex(const Segments& walls);
  const Segments& walls;
  Points midpoints;
  double max_half_length = 0.0;
  KdTree tree;
};

/// Throws InputError for a non-finite point or pose, or an orientation that is not a rotation;
/// `point` and `pose` name them in the message ("map point 3 is not finite").
void CheckInputs(const Points& points, const Trajectory& trajectory, const std::string& point,
                 const std::string& pose);

SeedProblem MakeSeedProblem(const std::vector<Seed>& seeds, size_t s, const KdTree& tree,
                            const Points& obstacles, const WallIndex& walls, double h,
                            double margin, size_t nearest_ordered);
SeedOutcome SolveSeed(const SeedProblem& p, const Seed& seed, int k_nearest, double h,
                      const InflationOptions& options);
/// Solves the seeds marked in `todo`, keeping the other entries of `outcomes`.
std::vector<SeedOutcome> SolveSeedsInParallel(const std::vector<SeedProblem>& problems,
                                              const std::vector<Seed>& seeds,
                                              const std::vector<char>& todo, int k_nearest,
                                              double h, const InflationOptions& options,
                                              int num_threads, std::vector<SeedOutcome> outcomes);
/// Numbers the regions of unblocked seeds in seed order and fills the report's counts.
void AssembleMap(const std::vector<SeedOutcome>& outcomes, FreeSpaceMap* map, BuildReport* report);
void ComputeAdjacency(double touch, int num_threads, FreeSpaceMap* map, BuildReport* report);
std::vector<int> FilterOrThrow(const Points& points, const Trajectory& trajectory,
                               const MapScale& scale, const FilterOptions& options,
                               FilterReport* report);

/// The per-seed inputs and results of one pipeline run, kept by the incremental builder.
struct PipelineState {
  std::vector<SeedProblem> problems;
  std::vector<SeedOutcome> outcomes;
};

/// filter -> seeds -> per seed (inflate, certify, mesh) -> assemble -> adjacency. A seed whose
/// problem equals the one at the same index in `previous` keeps its outcome; `recomputed` says
/// which seeds were solved. @throws InputError when every point is filtered away.
FreeSpaceMap RunPipeline(const MapPoints& points, const Trajectory& trajectory,
                         const BuildOptions& options, const PipelineState* previous,
                         PipelineState* state, std::vector<char>* recomputed, BuildReport* report);

}  // namespace navspace::internal
