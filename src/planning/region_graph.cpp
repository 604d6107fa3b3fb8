#include "navspace/planning/region_graph.h"

#include "core/parallel_internal.h"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/astar_search.hpp>
#include <boost/graph/connected_components.hpp>

#include <cmath>
#include <map>
#include <optional>
#include <limits>
#include <utility>

#include "navspace/core/error.h"
#include "navspace/geometry/chebyshev.h"

namespace navspace {

using Graph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                          boost::property<boost::edge_weight_t, double>>;
using Vertex = boost::graph_traits<Graph>::vertex_descriptor;

struct RegionGraph::Impl {
  Graph graph;
  // Per vertex: (neighbour, overlap index), to find the overlap of each step of an A* path.
  std::vector<std::vector<std::pair<int, int>>> incident;
};

namespace {

struct FoundGoal {};

// Stops A* when the goal is expanded.
class GoalVisitor : public boost::default_astar_visitor {
 public:
  explicit GoalVisitor(Vertex goal) : goal_(goal) {}
  template <class G>
  void examine_vertex(Vertex u, const G&) {
    if (u == goal_) throw FoundGoal();
  }

 private:
  Vertex goal_;
};

// Straight-line distance to the goal region's centre: consistent for the edge costs
// |c_a - o| + |o - c_b| (triangle inequality), so A* returns the cheapest region sequence.
class Heuristic : public boost::astar_heuristic<Graph, double> {
 public:
  Heuristic(const std::vector<Vec3>* centres, Vertex goal) : centres_(centres), goal_(goal) {}
  double operator()(Vertex u) const { return ((*centres_)[u] - (*centres_)[goal_]).norm(); }

 private:
  const std::vector<Vec3>* centres_;
  Vertex goal_;
};

}  // namespace

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kStartOutside:
      return "start outside every region";
    case PlanStatus::kGoalOutside:
      return "goal outside every region";
    case PlanStatus::kNoPath:
      return "no path";
  }
  return "?";
}

RegionGraph::RegionGraph(const FreeSpaceMap& map, std::shared_ptr<const RegionIndex> index)
    : impl_(std::make_unique<Impl>()) {
  Build(map, std::move(index), nullptr);
}

RegionGraphUpdate RegionGraph::Update(const FreeSpaceMap& map,
                                      std::shared_ptr<const RegionIndex> index) {
  RegionGraph previous(std::move(*this));
  impl_ = std::make_unique<Impl>();
  try {
    return Build(map, std::move(index), &previous);
  } catch (...) {
    *this = std::move(previous);  // a refused update leaves the graph as it was
    throw;
  }
}

RegionGraph::RegionGraph(RegionGraph&&) noexcept = default;
RegionGraph& RegionGraph::operator=(RegionGraph&&) noexcept = default;

RegionGraphUpdate RegionGraph::Build(const FreeSpaceMap& map,
                                     std::shared_ptr<const RegionIndex> index,
                                     const RegionGraph* previous) {
  if (index == nullptr) throw InputError("RegionGraph: the index is null");
  const int n = static_cast<int>(map.regions.size());
  if (index->size() != n) {
    throw InputError("RegionGraph: the index holds " + std::to_string(index->size()) +
                     " regions, the map " + std::to_string(n) +
                     ": build the index from the map's regions");
  }
  index_ = std::move(index);
  centres_.resize(n);
  for (int i = 0; i < n; ++i) centres_[i] = map.regions[i].ellipsoid.d;
  impl_->graph = Graph(n);
  impl_->incident.assign(n, {});
  const double r = index_->robot_radius();
  // A pair's overlap depends on both regions' polytopes and centres and on the radius: where
  // those are as in `previous`, its result (overlap or none) is taken over.
  std::vector<char> same(n, 0);
  std::map<std::pair<int, int>, size_t> before;
  if (previous != nullptr && previous->index_->robot_radius() == r) {
    const int m = std::min(n, static_cast<int>(previous->centres_.size()));
    for (int i = 0; i < m; ++i) {
      const Polytope& P = previous->index_->eroded(i);
      const Polytope& Q = index_->eroded(i);
      same[i] = previous->centres_[i] == centres_[i] && P.A() == Q.A() && P.b() == Q.b();
    }
    for (size_t k = 0; k < previous->pairs_.size(); ++k) before[previous->pairs_[k]] = k;
  }
  // The overlaps' Chebyshev balls in parallel (the costly part), then the edges in pair order:
  // the graph does not depend on the thread count.
  pairs_ = map.adjacency;
  found_.assign(pairs_.size(), std::nullopt);
  std::vector<char> todo(pairs_.size(), 1);
  RegionGraphUpdate update;
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const auto [a, b] = pairs_[k];
    if (a < 0 || b < 0 || a >= n || b >= n || a == b || !same[a] || !same[b]) continue;
    const auto it = before.find(pairs_[k]);
    if (it == before.end()) continue;
    found_[k] = previous->found_[it->second];
    todo[k] = 0;
    ++update.reused_pairs;
  }
  internal::ParallelFor(pairs_.size(), 0, [&](size_t k) {
    if (!todo[k]) return;
    const auto [a, b] = pairs_[k];
    if (a < 0 || b < 0 || a >= n || b >= n || a == b) return;
    // Erosion by r shrinks every face by r, so the eroded overlap's ball has radius - r. The
    // radius is the one the returned centre achieves (exact for it, even if the solver stops
    // early).
    const double scale = 1.0 + centres_[a].cwiseAbs().maxCoeff();
    const ChebyshevBall ball =
        ComputeIntersectionBall(map.regions[a].polytope, map.regions[b].polytope,
                                0.5 * (centres_[a] + centres_[b]), 1e-6 * scale);
    if (!(ball.radius - r > 1e-9 * scale)) return;
    // The centre must lie inside both eroded polytopes (it does, by the radius; checked).
    if (index_->eroded(a).SignedViolation(ball.center) > 0.0 ||
        index_->eroded(b).SignedViolation(ball.center) > 0.0) {
      return;
    }
    RegionOverlap o;
    o.a = std::min(a, b);
    o.b = std::max(a, b);
    o.point = ball.center;
    o.radius = ball.radius - r;
    o.cost = (centres_[o.a] - o.point).norm() + (o.point - centres_[o.b]).norm();
    found_[k] = o;
  });
  for (const char t : todo) update.computed_pairs += t;
  overlaps_.clear();
  for (const auto& o : found_) {
    if (!o) continue;
    const int id = static_cast<int>(overlaps_.size());
    overlaps_.push_back(*o);
    boost::add_edge(o->a, o->b, Graph::edge_property_type(o->cost), impl_->graph);
    impl_->incident[o->a].emplace_back(o->b, id);
    impl_->incident[o->b].emplace_back(o->a, id);
  }
  component_.assign(n, -1);
  std::vector<int> comp(n);
  boost::connected_components(impl_->graph, comp.data());
  for (int i = 0; i < n; ++i) component_[i] = index_->eroded(i).num_faces() > 0 ? comp[i] : -1;
  return update;
}

RegionGraph::~RegionGraph() = default;

Polytope RegionGraph::OverlapPolytope(int i) const {
  NAVSPACE_DEMAND(i >= 0 && i < num_edges(), "overlap index in range");
  const Polytope& P = index_->eroded(overlaps_[i].a);
  const Polytope& Q = index_->eroded(overlaps_[i].b);
  Polytope::MatrixX3 A(P.num_faces() + Q.num_faces(), 3);
  Eigen::VectorXd b(A.rows());
  A << P.A(), Q.A();
  b << P.b(), Q.b();
  return Polytope(A, b);
}

int RegionGraph::num_nodes() const { return static_cast<int>(boost::num_vertices(impl_->graph)); }

RegionPath RegionGraph::Plan(const Vec3& start, const Vec3& goal,
                             const RegionPlanOptions& options) const {
  RegionPath out;
  if (!start.allFinite() || !goal.allFinite()) {
    throw InputError("plan: start and goal must be finite");
  }
  // A start or goal in no region: say which region is nearest, and how far.
  auto outside = [&](PlanStatus status, const char* what, const Vec3& x) {
    out.status = status;
    out.nearest = index_->Nearest(x);
    out.message =
        std::string("the ") + what + " lies in no region; " +
        (out.nearest.region < 0 ? std::string("no region is within reach of it")
                                : "nearest is region " + std::to_string(out.nearest.region) +
                                      " at distance " + std::to_string(out.nearest.distance));
    return out;
  };
  const int s = index_->Find(start);
  if (s < 0) return outside(PlanStatus::kStartOutside, "start", start);
  const int g = index_->Find(goal);
  if (g < 0) return outside(PlanStatus::kGoalOutside, "goal", goal);
  if (component_[s] != component_[g]) {
    out.status = PlanStatus::kNoPath;
    out.message = "start (region " + std::to_string(s) + ") and goal (region " + std::to_string(g) +
                  ") lie in regions that no chain of overlaps joins";
    return out;
  }
  // A* over regions.
  std::vector<int> regions;
  if (s == g) {
    regions = {s};
  } else {
    const int n = num_nodes();
    std::vector<Vertex> pred(n);
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    try {
      boost::astar_search(impl_->graph, static_cast<Vertex>(s),
                          Heuristic(&centres_, static_cast<Vertex>(g)),
                          boost::predecessor_map(pred.data())
                              .distance_map(dist.data())
                              .visitor(GoalVisitor(static_cast<Vertex>(g))));
    } catch (const FoundGoal&) {
    }
    if (!std::isfinite(dist[g])) {
      out.status = PlanStatus::kNoPath;
      out.message = "no chain of overlaps joins the start's and the goal's regions";
      return out;
    }
    for (Vertex v = g;; v = pred[v]) {
      regions.push_back(static_cast<int>(v));
      if (v == static_cast<Vertex>(s)) break;
    }
    std::reverse(regions.begin(), regions.end());
  }
  // start -> overlap points -> goal: consecutive waypoints share a region.
  Points waypoints{start};
  for (size_t k = 0; k + 1 < regions.size(); ++k) {
    const int a = regions[k], b = regions[k + 1];
    int id = -1;
    for (const auto& [nb, o] : impl_->incident[a]) {
      if (nb == b) {
        id = o;
        break;
      }
    }
    NAVSPACE_DEMAND(id >= 0, "consecutive regions of an A* path share an edge");
    waypoints.push_back(overlaps_[id].point);
  }
  waypoints.push_back(goal);
  if (options.shortcut && waypoints.size() > 2) {
    // Greedy, forward: from each kept corner, the farthest later corner reachable straight.
    Points shortened{waypoints.front()};
    size_t i = 0;
    while (i + 1 < waypoints.size()) {
      size_t j = i + 1;  // reachable by construction
      while (j + 1 < waypoints.size() && index_->SegmentInside(waypoints[i], waypoints[j + 1])) ++j;
      shortened.push_back(waypoints[j]);
      i = j;
    }
    waypoints = std::move(shortened);
  }
  out.status = PlanStatus::kSolved;
  out.regions = std::move(regions);
  out.waypoints = std::move(waypoints);
  out.length = PathLength(out.waypoints);
  return out;
}

}  // namespace navspace
