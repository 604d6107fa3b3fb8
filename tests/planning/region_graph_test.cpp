#include "navspace/planning/region_graph.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <random>
#include <thread>

#include "navspace/core/error.h"
#include "navspace/pipeline/incremental_builder.h"
#include "navspace/world/synthetic_world.h"
#include "incremental_options.h"
#include "planning_fixture.h"
#include "test_util.h"

namespace navspace {
namespace {

void ExpectInsideByDenseSamples(const RegionIndex& index, const Points& path) {
  for (size_t k = 1; k < path.size(); ++k) {
    for (int s = 0; s <= 200; ++s) {
      const Vec3 x = path[k - 1] + (s / 200.0) * (path[k] - path[k - 1]);
      ASSERT_TRUE(index.Contains(x)) << "piece " << k << " sample " << s;
    }
  }
}

TEST(RegionGraph, PlansAcrossTheLoopInsideTheRegions) {
  const auto& b = test::SquareLoop();
  auto index = std::make_shared<RegionIndex>(b.map.regions);
  const RegionGraph graph(b.map, index);
  EXPECT_EQ(graph.num_nodes(), static_cast<int>(b.map.regions.size()));
  EXPECT_GE(graph.num_edges(), static_cast<int>(b.map.regions.size()) - 1);
  for (int i = 0; i < graph.num_edges(); ++i) {
    const RegionOverlap& o = graph.overlaps()[i];
    ASSERT_LT(o.a, o.b);
    ASSERT_GT(o.radius, 0.0);
    ASSERT_LE(graph.OverlapPolytope(i).SignedViolation(o.point), -o.radius + 1e-9);
    ASSERT_LE(index->eroded(o.a).SignedViolation(o.point), -o.radius + 1e-9);
    ASSERT_LE(index->eroded(o.b).SignedViolation(o.point), -o.radius + 1e-9);
  }
  // The chain along the path keeps the whole loop in one component.
  for (int c : graph.components()) EXPECT_EQ(c, graph.components().front());

  const auto [start, goal] = test::FarApart(b.map);
  for (bool shortcut : {false, true}) {
    RegionPlanOptions o;
    o.shortcut = shortcut;
    const RegionPath path = graph.Plan(start, goal, o);
    ASSERT_TRUE(path.solved()) << path.message;
    EXPECT_EQ(path.waypoints.front(), start);
    EXPECT_EQ(path.waypoints.back(), goal);
    EXPECT_GE(path.length, (goal - start).norm());
    // Consecutive regions overlap (an edge of the graph); without shortcuts each piece lies in
    // one region.
    for (size_t k = 1; k < path.regions.size(); ++k) {
      const int a = std::min(path.regions[k - 1], path.regions[k]),
                c = std::max(path.regions[k - 1], path.regions[k]);
      EXPECT_TRUE(std::any_of(graph.overlaps().begin(), graph.overlaps().end(),
                              [&](const RegionOverlap& o) { return o.a == a && o.b == c; }))
          << a << " " << c;
    }
    if (!shortcut) {
      ASSERT_EQ(path.waypoints.size(), path.regions.size() + 1);
      for (size_t k = 0; k < path.regions.size(); ++k) {
        const Polytope& P = index->eroded(path.regions[k]);
        EXPECT_LE(P.SignedViolation(path.waypoints[k]), 0.0) << k;
        EXPECT_LE(P.SignedViolation(path.waypoints[k + 1]), 0.0) << k;
      }
    }
    ExpectInsideByDenseSamples(*index, path.waypoints);
  }
  // Shortcuts only shorten.
  RegionPlanOptions raw;
  raw.shortcut = false;
  EXPECT_LE(graph.Plan(start, goal).length, graph.Plan(start, goal, raw).length + 1e-12);
}

TEST(RegionGraph, StartOrGoalOutsideGivesTheNearestRegion) {
  const auto& b = test::SquareLoop();
  auto index = std::make_shared<RegionIndex>(b.map.regions);
  const RegionGraph graph(b.map, index);
  const Vec3 inside = b.map.regions.front().seed;
  const Vec3 far = index->bounds().max() + Vec3(3.0, 0.0, 0.0);
  const RegionPath a = graph.Plan(far, inside);
  EXPECT_EQ(a.status, PlanStatus::kStartOutside);
  EXPECT_GE(a.nearest.region, 0);
  EXPECT_GT(a.nearest.distance, 2.9);
  EXPECT_NEAR(a.nearest.distance, DistanceToPolytope(index->eroded(a.nearest.region), far), 1e-9);
  EXPECT_NE(a.message.find("nearest is region"), std::string::npos) << a.message;
  const RegionPath g = graph.Plan(inside, far);
  EXPECT_EQ(g.status, PlanStatus::kGoalOutside);
  EXPECT_TRUE(g.waypoints.empty());
  EXPECT_THROW(graph.Plan(Vec3(std::nan(""), 0, 0), inside), InputError);
}

TEST(RegionGraph, DisconnectedRegionsHaveNoPath) {
  FreeSpaceMap map;
  for (double x0 : {0.0, 5.0}) {
    Region r;
    r.polytope = Polytope::Box(Vec3(x0, 0, 0), Vec3(x0 + 1, 1, 1));
    r.ellipsoid.d = Vec3(x0 + 0.5, 0.5, 0.5);
    r.ellipsoid.C = 0.1 * Mat3::Identity();
    r.vertices = {Vec3(x0, 0, 0), Vec3(x0 + 1, 1, 1)};
    map.regions.push_back(r);
  }
  auto index = std::make_shared<RegionIndex>(map.regions);
  const RegionGraph graph(map, index);
  EXPECT_EQ(graph.num_edges(), 0);
  const RegionPath p = graph.Plan(Vec3(0.5, 0.5, 0.5), Vec3(5.5, 0.5, 0.5));
  EXPECT_EQ(p.status, PlanStatus::kNoPath);
  // Within one region: the straight segment.
  const RegionPath q = graph.Plan(Vec3(0.1, 0.5, 0.5), Vec3(0.9, 0.5, 0.5));
  ASSERT_TRUE(q.solved());
  EXPECT_EQ(q.waypoints.size(), 2u);
  EXPECT_NEAR(q.length, 0.8, 1e-12);
}

// Planning from many threads at once gives the same answers (queries are const).
// After each step of an incremental build, the graph updated in place equals the graph built
// afresh, overlap for overlap, while taking over the pairs of unchanged regions.
TEST(RegionGraph, UpdateInPlaceEqualsAFreshGraph) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 1);
  IncrementalBuilder inc(test::SquareLoopIncrementalOptions());
  std::unique_ptr<RegionGraph> graph;
  constexpr double kRadius = 0.05;
  RegionIndexOptions io;
  io.robot_radius = kRadius;
  int reused = 0, reused_regions = 0;
  for (size_t start = 0; start < w.trajectory.size(); start += 45) {
    const size_t end = std::min(w.trajectory.size(), start + 45);
    Trajectory poses(w.trajectory.begin() + start, w.trajectory.begin() + end);
    Points pts;
    for (size_t i = 0; i < w.map.points.size(); ++i) {
      // Points by the pose nearest to them, in chunks along the drive.
      size_t best = 0;
      double d = 1e300;
      for (size_t k = 0; k < w.trajectory.size(); ++k) {
        const double dk = (w.trajectory[k].position - w.map.points[i]).squaredNorm();
        if (dk < d) d = dk, best = k;
      }
      if (best >= start && best < end) pts.push_back(w.map.points[i]);
    }
    inc.Add(poses, pts);
    const FreeSpaceMap& map = inc.map();
    auto fresh_index = std::make_shared<RegionIndex>(map.regions, io);
    const RegionGraph fresh(map, fresh_index);
    if (!graph) {
      graph = std::make_unique<RegionGraph>(map, fresh_index);
      continue;
    }
    // The index taking over the previous step's per-region work answers as the fresh one.
    auto index = std::make_shared<RegionIndex>(map.regions, io, graph->index());
    ASSERT_EQ(index->num_usable(), fresh_index->num_usable());
    ASSERT_EQ(index->cell_size(), fresh_index->cell_size());
    ASSERT_TRUE(index->bounds().isApprox(fresh_index->bounds(), 0.0));
    std::mt19937_64 rng(static_cast<unsigned>(start));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    ASSERT_EQ(index->num_cells(), fresh_index->num_cells());
    ASSERT_EQ(index->num_entries(), fresh_index->num_entries());
    reused_regions += index->num_reused();
    for (int q = 0; q < 2000; ++q) {
      const Vec3 x = fresh_index->bounds().min() + fresh_index->bounds().sizes().cwiseProduct(
                                                       Vec3(unit(rng), unit(rng), unit(rng)));
      const Vec3 y = fresh_index->bounds().min() + fresh_index->bounds().sizes().cwiseProduct(
                                                       Vec3(unit(rng), unit(rng), unit(rng)));
      ASSERT_EQ(index->Find(x), fresh_index->Find(x));
      ASSERT_EQ(index->Candidates(x), fresh_index->Candidates(x));
      ASSERT_EQ(index->Clearance(x), fresh_index->Clearance(x));
      ASSERT_EQ(index->Cover(x, y).t, fresh_index->Cover(x, y).t);
    }
    const RegionGraphUpdate u = graph->Update(map, index);
    reused += u.reused_pairs;
    EXPECT_EQ(u.reused_pairs + u.computed_pairs, static_cast<int>(map.adjacency.size()));
    ASSERT_EQ(graph->num_edges(), fresh.num_edges()) << "after pose " << end;
    for (int e = 0; e < fresh.num_edges(); ++e) {
      const RegionOverlap& a = graph->overlaps()[e];
      const RegionOverlap& b = fresh.overlaps()[e];
      ASSERT_EQ(a.a, b.a);
      ASSERT_EQ(a.b, b.b);
      ASSERT_EQ(a.point, b.point);
      ASSERT_EQ(a.radius, b.radius);
      ASSERT_EQ(a.cost, b.cost);
    }
    EXPECT_EQ(graph->components(), fresh.components());
  }
  EXPECT_GT(reused, 200);  // 320 measured
  EXPECT_GT(reused_regions, 0);
  // Planning on the updated graph gives the fresh graph's path.
  const Vec3 s = w.trajectory.front().position, g = w.trajectory[w.trajectory.size() / 2].position;
  const RegionGraph fresh(inc.map(), std::make_shared<RegionIndex>(inc.map().regions, io));
  EXPECT_EQ(graph->Plan(s, g).waypoints, fresh.Plan(s, g).waypoints);
  // An update refused (an index of another map) leaves the graph as it was.
  const int edges = graph->num_edges();
  std::vector<Region> fewer(inc.map().regions.begin(), inc.map().regions.begin() + 3);
  EXPECT_THROW(graph->Update(inc.map(), std::make_shared<RegionIndex>(fewer, io)), InputError);
  EXPECT_EQ(graph->num_edges(), edges);
  EXPECT_TRUE(graph->Plan(s, g).solved());
}

TEST(RegionGraph, ThreadSafePlanning) {
  const auto& b = test::SquareLoop();
  auto index = std::make_shared<RegionIndex>(b.map.regions);
  const RegionGraph graph(b.map, index);
  const auto ends = test::FarApart(b.map);  // a pair, not bindings: lambdas capture it (C++17)
  const Vec3 start = ends.first, goal = ends.second;
  const double expected = graph.Plan(start, goal).length;
  std::vector<double> lengths(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] { lengths[t] = graph.Plan(start, goal).length; });
  }
  for (auto& th : threads) th.join();
  for (double l : lengths) EXPECT_EQ(l, expected);
}

}  // namespace
}  // namespace navspace
