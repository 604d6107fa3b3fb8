// navspace build --follow: a map file replayed keyframe by keyframe through the incremental
// builder, as a live SLAM system would feed it.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <vector>

#include "cli/commands.h"
#include "core/kdtree_internal.h"
#include "navspace/core/primitives.h"
#include "core/clock_internal.h"
#include "navspace/pipeline/incremental_builder.h"
#include "navspace/planning/region_graph.h"
#include "navspace/planning/region_index.h"

namespace navspace::cli {

namespace {

// The keyframe each point arrives with: its first observer; without observations the first pose
// within 1.5 times its distance to the nearest pose plus the local scale (a stand-in for "first
// in view": close poses see it, the first of them brings it).
std::vector<int> Arrivals(const MapPoints& input, const Trajectory& trajectory) {
  const size_t n = trajectory.size();
  std::vector<int> arrival(input.points.size(), -1);
  for (const Observation& ob : input.observations) {
    if (arrival[ob.point] < 0 || ob.pose < arrival[ob.point]) arrival[ob.point] = ob.pose;
  }
  if (!input.observations.empty()) {
    for (int& a : arrival) {
      if (a < 0) a = static_cast<int>(n) - 1;  // never observed: with the last keyframe
    }
    return arrival;
  }
  Points poses(n);
  for (size_t i = 0; i < n; ++i) poses[i] = trajectory[i].position;
  const internal::KdTree tree(poses);
  const double local = EstimateScale(input.points, trajectory).local;
  for (size_t i = 0; i < input.points.size(); ++i) {
    const Vec3& p = input.points[i];
    std::vector<double> d2;
    const std::vector<int> nearest = tree.Nearest(p, 1, &d2);
    const std::vector<int> near = tree.WithinRadius(p, 1.5 * std::sqrt(d2[0]) + local);
    arrival[i] = near.empty() ? nearest[0] : *std::min_element(near.begin(), near.end());
  }
  return arrival;
}

bool SameMaps(const FreeSpaceMap& a, const FreeSpaceMap& b) {
  if (a.regions.size() != b.regions.size() || a.adjacency != b.adjacency ||
      a.obstacles != b.obstacles) {
    return false;
  }
  for (size_t i = 0; i < a.regions.size(); ++i) {
    const Region& x = a.regions[i];
    const Region& y = b.regions[i];
    if (x.seed != y.seed || x.polytope.A() != y.polytope.A() || x.polytope.b() != y.polytope.b() ||
        x.ellipsoid.C != y.ellipsoid.C || x.ellipsoid.d != y.ellipsoid.d) {
      return false;
    }
    // A replayed region's certificate is brought up to date, not computed afresh: the same.
    const Certificate& c = x.certificate;
    const Certificate& d = y.certificate;
    if (c.points_checked != d.points_checked || c.segments_checked != d.segments_checked ||
        c.violations != d.violations || c.min_point_clearance != d.min_point_clearance) {
      return false;
    }
  }
  return true;
}

// The pipeline's stages as the report times them, for each update's breakdown.
struct Stage {
  const char* name;
  double BuildReport::*time;
};
constexpr Stage kStages[] = {{"filter", &BuildReport::filter_s},
                             {"carve", &BuildReport::carve_s},
                             {"seeding", &BuildReport::seeding_s},
                             {"inflation", &BuildReport::inflation_s},
                             {"adjacency", &BuildReport::adjacency_s}};

nlohmann::json StagesJson(const BuildReport& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const Stage& s : kStages) j[s.name] = r.*s.time;
  return j;
}

}  // namespace

FreeSpaceMap FollowBuild(const MapPoints& input, const Trajectory& trajectory,
                         const BuildOptions& options, int every, int warmup, BuildReport* report,
                         std::string* follow_json, bool* equal) {
  const size_t n = trajectory.size();
  const std::vector<int> arrival = Arrivals(input, trajectory);
  std::vector<std::vector<int>> arriving(n), seen(n);
  for (size_t i = 0; i < arrival.size(); ++i) arriving[arrival[i]].push_back(static_cast<int>(i));
  for (const Observation& ob : input.observations) seen[ob.pose].push_back(ob.point);
  // The builder numbers points in order of arrival.
  std::vector<std::int32_t> id(input.points.size(), -1);
  std::int32_t next = 0;

  IncrementalBuilder builder(options, warmup);
  // The planning side kept up to date with the map: the index rebuilt, the graph updated in
  // place (only the pairs of new and recomputed regions cost a Chebyshev ball).
  std::unique_ptr<RegionGraph> graph;
  std::vector<double> times, graph_times;
  std::vector<std::vector<double>> stage_times(std::size(kStages));
  nlohmann::json updates = nlohmann::json::array();
  for (size_t k = 0; k < n; k += static_cast<size_t>(every)) {
    const size_t end = std::min(n, k + static_cast<size_t>(every));
    Trajectory poses(trajectory.begin() + k, trajectory.begin() + end);
    Points points;
    std::vector<Observation> obs;
    for (size_t j = k; j < end; ++j) {
      for (int i : arriving[j]) {
        points.push_back(input.points[i]);
        id[i] = next++;
      }
    }
    for (size_t j = k; j < end; ++j) {
      for (int i : seen[j]) obs.push_back({static_cast<std::int32_t>(j), id[i]});
    }
    const IncrementalBuilder::Update u = builder.Add(poses, points, obs);
    if (!u.built) continue;
    times.push_back(u.time_s);
    const auto t_graph = internal::Clock::now();
    auto index = graph ? std::make_shared<RegionIndex>(builder.map().regions, RegionIndexOptions(),
                                                       graph->index())
                       : std::make_shared<RegionIndex>(builder.map().regions);
    RegionGraphUpdate g;
    if (graph) {
      g = graph->Update(builder.map(), index);
    } else {
      graph = std::make_unique<RegionGraph>(builder.map(), index);
      g.computed_pairs = static_cast<int>(builder.map().adjacency.size());
    }
    graph_times.push_back(internal::Seconds(t_graph));
    std::printf(
        "keyframe %zu/%zu: +%zu points, %d regions (%zu new, %zu recomputed, %d reused, %d of "
        "them replayed), %.1f ms; index and graph %.1f ms (%d of %d overlaps taken over)\n",
        end, n, points.size(), builder.report().regions, u.new_regions.size(),
        u.changed_regions.size(), u.reused, u.replayed, 1e3 * u.time_s, 1e3 * graph_times.back(),
        g.reused_pairs, g.reused_pairs + g.computed_pairs);
    updates.push_back({{"keyframes", end},
                       {"points", builder.points().size()},
                       {"new", u.new_regions.size()},
                       {"recomputed", u.changed_regions.size()},
                       {"reused", u.reused},
                       {"replayed", u.replayed},
                       {"structure_changed", u.structure_changed},
                       {"time_s", u.time_s},
                       {"pipeline_s", builder.report().total_s},
                       {"graph_time_s", graph_times.back()},
                       {"overlaps_taken_over", g.reused_pairs},
                       {"overlaps_computed", g.computed_pairs},
                       {"stages_s", StagesJson(builder.report())}});
    for (size_t i = 0; i < std::size(kStages); ++i) {
      stage_times[i].push_back(builder.report().*kStages[i].time);
    }
  }
  // The batch build under the options the stream fixed, on the same points in the same order.
  MapPoints ordered;
  ordered.points = builder.points();
  ordered.observations = builder.observations();
  BuildReport batch_report;
  const FreeSpaceMap batch =
      BuildFreeSpace(ordered, builder.trajectory(), builder.options(), &batch_report);
  // Fewer keyframes than the warm-up: nothing was built incrementally, the batch build stands.
  *equal = !builder.built() || SameMaps(builder.map(), batch);
  if (!builder.built()) {
    std::printf(
        "follow: %zu keyframes, fewer than the %d gathered before the first build: the "
        "batch build stands\n",
        n, warmup);
  }
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  auto quantile = [&](double q) {
    return sorted.empty()
               ? 0.0
               : sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * sorted.size()))];
  };
  double total = 0.0;
  for (double t : times) total += t;
  std::printf(
      "follow: %zu updates of %d keyframe%s after %d gathered; update time median %.1f ms, 95th "
      "percentile %.1f, max %.1f, %.0f ms in all (the batch build %.0f ms); index and graph "
      "update median %.1f ms; equal to the batch build with the fixed options: %s\n",
      times.size(), every, every == 1 ? "" : "s", warmup, 1e3 * Median(times), 1e3 * quantile(0.95),
      1e3 * (sorted.empty() ? 0.0 : sorted.back()), 1e3 * total, 1e3 * batch_report.total_s,
      1e3 * Median(graph_times), *equal ? "yes" : "NO");
  nlohmann::json median_stages = nlohmann::json::object();
  if (!times.empty()) {
    std::printf("follow: median per stage:");
    for (size_t i = 0; i < std::size(kStages); ++i) {
      median_stages[kStages[i].name] = Median(stage_times[i]);
      std::printf("%s %s %.1f ms", i == 0 ? "" : ",", kStages[i].name,
                  1e3 * Median(stage_times[i]));
    }
    std::printf("\n");
  }
  nlohmann::json j = {{"every", every},
                      {"warmup", warmup},
                      {"updates", updates},
                      {"median_update_s", Median(times)},
                      {"p95_update_s", quantile(0.95)},
                      {"max_update_s", sorted.empty() ? 0.0 : sorted.back()},
                      {"total_s", total},
                      {"median_graph_update_s", Median(graph_times)},
                      {"median_stages_s", median_stages},
                      {"batch_s", batch_report.total_s},
                      {"equals_batch", *equal}};
  *follow_json = j.dump();
  if (builder.built()) {
    *report = builder.report();
    return builder.map();
  }
  *report = batch_report;
  return batch;
}

}  // namespace navspace::cli
