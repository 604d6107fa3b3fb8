#pragma once
/// @file
/// The region-adjacency graph: nodes are regions, edges join regions whose (eroded) polytopes
/// overlap, each edge carrying a point deep inside the overlap (the Chebyshev centre of the
/// intersection) and a cost. A* (Boost.Graph) from the start's region to the goal's returns the
/// region sequence and a piecewise linear path start -> overlap points -> goal whose every piece
/// lies in one region: inside the union by construction, no collision check involved. An optional
/// shortcut pass replaces runs of pieces by straight segments the exact segment cover accepts.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "navspace/core/primitives.h"
#include "navspace/pipeline/free_space_map.h"
#include "navspace/planning/region_index.h"

namespace navspace {

/// One edge: regions a < b overlap; `point` is inside both (eroded) regions, `radius` the
/// radius of the largest ball about it inside both.
struct RegionOverlap {
  int a = 0;
  int b = 0;
  Vec3 point = Vec3::Zero();
  double radius = 0.0;
  /// |centre_a - point| + |point - centre_b| (centres: the regions' ellipsoid centres).
  double cost = 0.0;
};

enum class PlanStatus {
  kSolved,
  /// The start lies in no region: see RegionPath::nearest.
  kStartOutside,
  kGoalOutside,
  /// Start and goal lie in regions of different connected components.
  kNoPath,
};
const char* ToString(PlanStatus status);

struct RegionPath {
  PlanStatus status = PlanStatus::kNoPath;
  /// Regions visited, start's first.
  std::vector<int> regions;
  /// start, overlap points (or the shortcut's corners), goal.
  Points waypoints;
  double length = 0.0;
  /// For kStartOutside / kGoalOutside: the region nearest to the point outside and its distance.
  NearestRegion nearest;
  std::string message;
  bool solved() const { return status == PlanStatus::kSolved; }
};

struct RegionPlanOptions {
  /// Replace runs of pieces by straight segments wherever the exact cover accepts them.
  bool shortcut = true;
};

/// What RegionGraph::Update() took over and what it computed afresh.
struct RegionGraphUpdate {
  /// Adjacency pairs whose result (an overlap or none) was taken over: both regions unchanged.
  int reused_pairs = 0;
  /// Pairs computed afresh (a new or changed region, or a new pair).
  int computed_pairs = 0;
};

class RegionGraph {
 public:
  /// Overlaps are computed for the map's adjacency pairs on the index's eroded polytopes; pairs
  /// whose eroded overlap has no interior are dropped. `index` must be built from `map.regions`
  /// (the graph shares it). @throws InputError for a null index or one of another number of
  /// regions.
  RegionGraph(const FreeSpaceMap& map, std::shared_ptr<const RegionIndex> index);
  ~RegionGraph();
  RegionGraph(const RegionGraph&) = delete;
  RegionGraph& operator=(const RegionGraph&) = delete;
  RegionGraph(RegionGraph&&) noexcept;
  RegionGraph& operator=(RegionGraph&&) noexcept;

  /// The graph of `map` (as the constructor builds it, equal to RegionGraph(map, index)), in
  /// place, taking over the overlap of every adjacency pair whose two regions are as before (the
  /// same ids, eroded polytopes and centres, the same robot radius), so that after an
  /// incremental build only the pairs of new and recomputed regions cost a Chebyshev ball.
  /// Regions that moved to other ids are computed afresh, never taken for others. Not thread
  /// safe against concurrent Plan() calls. @throws InputError as the constructor (the graph is
  /// then left as it was).
  RegionGraphUpdate Update(const FreeSpaceMap& map, std::shared_ptr<const RegionIndex> index);

  int num_nodes() const;
  int num_edges() const { return static_cast<int>(overlaps_.size()); }
  const std::vector<RegionOverlap>& overlaps() const { return overlaps_; }
  /// The intersection of the two (eroded) regions of overlap `i`, as one polytope (faces of
  /// both, stacked).
  Polytope OverlapPolytope(int i) const;
  const RegionIndex& index() const { return *index_; }
  /// Connected component of each region (a region the erosion left without overlaps is a
  /// component of its own; -1 for a region without faces).
  const std::vector<int>& components() const { return component_; }

  /// Thread safe. A start or goal outside every region, or no connection, is a result
  /// (RegionPath::status), never an exception. @throws InputError for a non-finite start or goal.
  RegionPath Plan(const Vec3& start, const Vec3& goal, const RegionPlanOptions& options = {}) const;

 private:
  RegionGraphUpdate Build(const FreeSpaceMap& map, std::shared_ptr<const RegionIndex> index,
                          const RegionGraph* previous);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const RegionIndex> index_;
  std::vector<RegionOverlap> overlaps_;
  // The map's adjacency pairs and each one's overlap (none where the eroded overlap has no
  // interior), for Update().
  std::vector<std::pair<int, int>> pairs_;
  std::vector<std::optional<RegionOverlap>> found_;
  std::vector<Vec3> centres_;
  std::vector<int> component_;
};

}  // namespace navspace
