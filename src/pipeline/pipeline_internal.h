#pragma once
// Pieces of the pipeline shared by the batch builder and the incremental one, so that both
// compute each region by the same function of the same inputs.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/clock_internal.h"
#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "carving/observed_free_internal.h"
#include "filtering/filters_internal.h"
#include "inflation/iris_internal.h"
#include "navspace/pipeline/build.h"
#include "navspace/geometry/vertices.h"
#include "navspace/seeding/seeds.h"

namespace navspace::internal {

inline Polytope Translate(const Polytope& P, const Vec3& by) {
  return Polytope(P.A(), P.b() + P.A() * by);
}

/// Regions count as adjacent when their intersection holds a ball deeper than this.
inline double TouchTolerance(double box_half_extent) { return 1e-9 * box_half_extent; }

/// A tile whose ceiling lies below (or floor above) the seed's own: over the tile, the region
/// keeps direction . x <= limit (direction +up for a ceiling, -up for a floor, limit already
/// `margin` inside). Coordinates centred on the seed.
struct HeightLimit {
  Vec3 corner = Vec3::Zero();                       ///< a tile corner, at height 0 along up
  Vec3 side1 = Vec3::Zero(), side2 = Vec3::Zero();  ///< the tile's sides, across up
  Vec3 direction = Vec3::UnitZ();
  double limit = 0.0;
  bool operator==(const HeightLimit& o) const {
    return corner == o.corner && side1 == o.side1 && side2 == o.side2 && direction == o.direction &&
           limit == o.limit;
  }
};

/// The largest direction . x over the part of `region` above or below the tile (exact: the
/// maximum of a linear function over region and prism lies at a vertex of their intersection,
/// and each such vertex is a vertex of the region, a mesh edge (`edges`, from MeshEdges)
/// crossing a side of the prism,
/// or an end of a vertical edge of the prism clipped by the region). -infinity where the
/// region misses the prism.
double HighestOverTile(const Polytope& region, const PolytopeMesh& mesh,
                       const std::vector<std::pair<int, int>>& edges, const HeightLimit& tile);
/// The mesh's edges (vertex index pairs, smaller first), each once.
std::vector<std::pair<int, int>> MeshEdges(const PolytopeMesh& mesh);

/// A face that keeps the region below the limit over the whole tile: through the tile's edge
/// facing the seed (at the origin), at the limit, tilted towards the seed by at most 45 degrees
/// so that the seed and `next` (if given) stay `clearance` inside; horizontal, or vertical at
/// the edge, where no tilt keeps them.
std::pair<Vec3, double> HeightLimitFace(const HeightLimit& tile, const Vec3* next,
                                        double clearance);

/// The tiles near `origin` (within `reach` across up) whose ceiling lies below `ceiling` or
/// whose floor lies above `floor`, as limits `margin` inside them, centred on `origin`.
std::vector<HeightLimit> HeightLimits(const VerticalEstimate& v, const Vec3& origin, double reach,
                                      double floor, double ceiling, double margin);

/// What EstimateScale keeps between a live map's builds (points and poses only appended): each
/// pose's 10 smallest squared distances to the points (ascending, +inf where fewer points), over
/// the first `points` points.
struct ScaleState {
  size_t points = 0;
  std::vector<std::array<double, 10>> nearest;
  /// The last spread measured.
  double spread = 0.0;
};
/// EstimateScale, its per-point queries on `num_threads` threads; with `state`, the poses'
/// nearest distances brought up to date from the last call where most points are old (the same
/// scale either way), and `state` describing these points and poses afterwards. Without
/// `measure_spread` (and with a state that has one) the spread is the state's last.
MapScale EstimateScale(const Points& points, const Trajectory& trajectory, int num_threads,
                       ScaleState* state, bool measure_spread = true);

/// A live map keeps the up of its last build while the estimate from everything stays within
/// HeldUpDegrees(steps) of it: twice the (lower) median angle between its last kUpSteps
/// consecutive estimates (`steps`, degrees; jumps beyond 2 degrees left out), within [0.25, 2]
/// degrees. So an up as steady as a ground robot's plane of motion is held within 0.25 degrees,
/// and one that wanders with every keyframe (a hand-held camera's, a median 0.6 degrees on
/// ORB-SLAM2) within its own wander: holding it there loses nothing the next estimate would
/// have gained, and every region keeps its floor and ceiling faces.
constexpr size_t kUpSteps = 16;
double HeldUpDegrees(const std::vector<double>& steps);

/// Everything one seed's region depends on, in coordinates centred on the seed. Two equal
/// problems give bit-identical regions.
struct SeedProblem {
  Vec3 origin = Vec3::Zero();
  double path_length = 0.0;
  bool has_next = false;
  Vec3 next = Vec3::Zero();
  /// Kept points within the box grown by margin, as indices into the input points (stable as a
  /// live map grows: its input is a prefix of the next): the k_nearest nearest first (at the
  /// k-th distance the first by index), then the rest, each part by index. Indices, not points: on
  /// a map the box covers whole, every seed holds every point, and 24 bytes each freshly allocated
  /// cost more in page faults than the gathering (the solve centres them in a buffer of its own
  /// thread).
  std::vector<int> in_reach;
  /// Frontier walls that meet the box grown by margin, as indices into the run's walls
  /// (PipelineState::walls), ascending.
  std::vector<int> walls_in_reach;
  /// Extra bounding faces (floor and ceiling), in coordinates centred on the seed.
  Polytope::MatrixX3 extra_A;
  Eigen::VectorXd extra_b;
  /// Nearby tiles with a lower ceiling or a higher floor than the seed's own.
  std::vector<HeightLimit> height_limits;
};

/// True iff the problems' extra faces (floor and ceiling) are the same.
bool SameExtraFaces(const SeedProblem& a, const SeedProblem& b);
/// True iff the problems are the same, `a`'s walls indexing `walls_a` and `b`'s `walls_b`.
bool SameProblem(const SeedProblem& a, const Segments& walls_a, const SeedProblem& b,
                 const Segments& walls_b);

struct SeedOutcome {
  RegionStatus status = RegionStatus::kConverged;
  std::string message;
  /// Faces added to keep the region under lower ceilings (over higher floors) of nearby tiles.
  int height_faces = 0;
  /// This seed's work (BuildReport::SeedWork with seeds = 1).
  BuildReport::SeedWork work;
  Region region;  // id unset; valid unless status is kSeedBlocked
  /// Where traced (a live map): the inflation's result and its choices, to replay, and the
  /// obstacles its faces were made for (input points ascending, walls in map coordinates; the
  /// trace numbers them as the problem it was solved from did).
  InflationResult inflation;
  InflationTrace trace;
  std::vector<int> generator_points;
  Segments generator_walls;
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

/// What the input looks odd for, without being refused (BuildReport::warnings): most poses
/// outside the points' box (the 2nd to 98th percentile per axis, grown by a tenth of its
/// diagonal), which a trajectory in another frame, offset or units gives (a shift beyond the
/// points' extent is refused by CheckMapScale).
std::vector<std::string> InputWarnings(const Points& points, const Trajectory& trajectory);

/// The k-th smallest (0-based) of `values`, k < values.size(), and in *below how many values
/// are smaller than it: a histogram of their high bits finds the bucket that holds it, and
/// nth_element runs on that bucket alone (in `scratch`). The same value as nth_element over all
/// of them, in about a third of the time when a seed's box holds the whole map (the squared
/// distances' bit patterns, ordered as the doubles).
std::uint64_t KthSmallest(const std::vector<std::uint64_t>& values, size_t k,
                          std::vector<std::uint64_t>* scratch, size_t* below);

/// `tree` over `obstacles` (or null: a scan of them), the input points `kept_idx` names
/// (ascending).
SeedProblem MakeSeedProblem(const std::vector<Seed>& seeds, size_t s, const KdTree* tree,
                            const Points& obstacles, const std::vector<int>& kept_idx,
                            const WallIndex& walls, double h, double margin,
                            size_t nearest_ordered);
struct EvidenceChange;
/// MakeSeedProblem's problem for seed s where the last run's problem `q` had the same seed and
/// next seed: its points in reach brought up to date by the kept points added and removed since
/// (`change`, input indices) instead of gathered again, its walls by WallsInReachSince. False
/// (and *p untouched) where a removed point was among q's k nearest or missing from q.
/// `points` are the input points.
bool UpdateSeedProblem(const SeedProblem& q, const std::vector<Seed>& seeds, size_t s,
                       const EvidenceChange& change, const Points& points, const WallIndex& walls,
                       double h, double margin, size_t nearest_ordered, SeedProblem* p);
/// Whether segment g meets the box of half side `reach` about `origin` (Polytope::ClipSegment's
/// arithmetic): the test WallsInReach makes of each wall near the box.
bool WallMeetsBox(const Vec3& origin, double reach, const Segment& g);
/// The walls of `index` that meet the box of half side `reach` about `origin`, ascending.
std::vector<int> WallsInReach(const Vec3& origin, double reach, const WallIndex& index);
/// The same from `before`, the last run's answer for that box (its walls' indices): the walls
/// both runs have renumbered, those added tested (where the change is not walls_comparable,
/// WallsInReach).
std::vector<int> WallsInReachSince(const std::vector<int>& before, const EvidenceChange& change,
                                   const Vec3& origin, double reach, const WallIndex& index);
/// The box of half side h about the seed with the problem's extra faces: what it inflates in.
Polytope SeedBounds(const SeedProblem& p, double h);
/// `points` and `walls`: what the problem's indices refer to. With `trace`, the outcome keeps
/// the inflation's result and choices (for a live map to replay them against new evidence).
SeedOutcome SolveSeed(const SeedProblem& p, const Seed& seed, const Points& points,
                      const Segments& walls, int k_nearest, double h,
                      const InflationOptions& options, bool trace = false);
/// The region from an inflation's result: limited under local ceilings, meshed, in map
/// coordinates. Its work holds the mesh time alone.
SeedOutcome FinishSeed(const SeedProblem& p, const Seed& seed, const InflationResult& r, double h,
                       const InflationOptions& options);
/// A seed whose problem went from `q` (walls indexing `walls_q`; solved and traced as `old`) to
/// `p` (walls indexing `walls_p`): true iff its origin, next seed and extra faces stayed (the
/// points and walls in reach and the height limits may differ), the change accounts for every
/// point and wall in reach, and ReplayHolds certifies the inflation unchanged against it. *out
/// is then `old` with its certificate against the new evidence, the region finished afresh
/// (FinishSeed) where the height limits changed (*refinished true).
bool ReplaySeed(const SeedProblem& q, const Segments& walls_q, const SeedOutcome& old,
                const SeedProblem& p, const Segments& walls_p, const EvidenceChange& change,
                const Seed& seed, const Points& points, int k_nearest, double h,
                const InflationOptions& options, SeedOutcome* out, bool* refinished);
/// Solves the seeds marked in `todo`, keeping the other entries of `outcomes`.
std::vector<SeedOutcome> SolveSeedsInParallel(const std::vector<SeedProblem>& problems,
                                              const std::vector<Seed>& seeds, const Points& points,
                                              const Segments& walls, const std::vector<char>& todo,
                                              int k_nearest, double h,
                                              const InflationOptions& options, int num_threads,
                                              std::vector<SeedOutcome> outcomes,
                                              bool trace = false);
/// Numbers the regions of unblocked seeds in seed order and fills the report's counts.
void AssembleMap(const std::vector<SeedOutcome>& outcomes, FreeSpaceMap* map, BuildReport* report);
/// `known(i, j)` (optional) answers a pair without testing it: 1 adjacent, 0 not, -1 test it
/// (the incremental builder's pairs of regions it reused).
void ComputeAdjacency(double touch, int num_threads, FreeSpaceMap* map, BuildReport* report,
                      const std::function<int(int, int)>& known = {});
/// `statistical` (optional): as for internal::FilterPoints.
std::vector<int> FilterOrThrow(const Points& points, const Trajectory& trajectory,
                               const MapScale& scale, const FilterOptions& options,
                               FilterReport* report, int num_threads,
                               StatisticalState* statistical = nullptr);

/// The per-seed inputs and results of one pipeline run, kept by the incremental builder.
struct PipelineState {
  std::vector<SeedProblem> problems;
  std::vector<SeedOutcome> outcomes;
  /// Pairs (s, t), s < t, of seeds whose regions are adjacent.
  std::vector<std::pair<int, int>> adjacent_seeds;
  /// The evidence the problems were made from: kept points (input indices, ascending), frontier
  /// walls, floor, ceiling and tiles.
  std::vector<int> kept_idx;
  Segments walls;
  std::optional<VerticalEstimate> vertical;
  /// Keep each inflation's choices (set by the incremental builder before a run): a seed whose
  /// problem changed only by points and walls in reach is then replayed against the change
  /// (ReplayHolds) instead of inflated again.
  bool trace = false;
  /// Where traced: what the statistical filter learnt of the points, to bring it up to date,
  /// and the scale's nearest distances of the poses.
  StatisticalState statistical;
  ScaleState scale;
  /// Where traced and the map has observations: what the carve traced, so the next carve traces
  /// again only the points whose rays can have changed.
  CarveState carve;
  /// Where traced, under the occupied policy: up as estimated from everything (held or not), and
  /// the angles between the last kUpSteps consecutive estimates (degrees).
  std::optional<Vec3> fresh_up;
  std::vector<double> up_steps;
};

/// The evidence of a run that differs from an earlier run's, whose input points were a prefix
/// of this one's: kept points added or removed, walls added or removed. Not `comparable` where
/// floor, ceiling or tiles differ (every seed is then computed afresh).
struct EvidenceChange {
  bool comparable = false;
  Points points;
  Segments walls;
  /// The same as indices, whether or not comparable: kept points added and removed (input
  /// indices, ascending), walls added (into the new run's walls) and removed (into the earlier
  /// run's), ascending; and whether the walls both runs have come in the same order in both.
  std::vector<int> added_kept, removed_kept, added_walls, removed_walls;
  bool walls_in_order = true;
  /// Each earlier wall's index among the new run's walls, -1 if removed; and whether a box's
  /// walls can be brought up to date from them (in order, and the same longest wall).
  std::vector<int> wall_now;
  bool walls_comparable = false;
  /// True iff a changed point lies within `reach` (max norm) of origin, or a changed wall's
  /// bounding box meets that box.
  bool Touches(const Vec3& origin, double reach) const;
};
EvidenceChange ChangeSince(const PipelineState& previous, const PipelineState& now,
                           const Points& points);
bool SameHeights(const std::optional<VerticalEstimate>& a,
                 const std::optional<VerticalEstimate>& b);

/// filter -> seeds -> per seed (inflate, certify, mesh) -> assemble -> adjacency. A seed whose
/// problem equals the one at the same index in `previous` keeps its outcome; `recomputed` says
/// which seeds were solved. @throws InputError when every point is filtered away.
FreeSpaceMap RunPipeline(const MapPoints& points, const Trajectory& trajectory,
                         const BuildOptions& options, const PipelineState* previous,
                         PipelineState* state, std::vector<char>* recomputed, BuildReport* report);

}  // namespace navspace::internal
