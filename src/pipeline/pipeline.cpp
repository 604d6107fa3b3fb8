// The pipeline: body frame, scale, filters, (occupied policy) vertical structure and observed free
// space, seeds and their problems, the seeds solved, the map assembled, adjacency.
#include "core/format_internal.h"
#include "navspace/pipeline/build.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "navspace/core/primitives.h"
#include "navspace/seeding/seeds.h"
#include "navspace/structure/body_frame.h"
#include "pipeline/pipeline_internal.h"

namespace navspace {
namespace internal {

void CheckInputs(const Points& points, const Trajectory& trajectory, const std::string& point,
                 const std::string& pose) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw InputError(point + " " + std::to_string(i) + " is not finite");
    }
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (!trajectory[i].position.allFinite()) {
      throw InputError(pose + " " + std::to_string(i) + " is not finite");
    }
    const double n = trajectory[i].orientation.norm();
    if (trajectory[i].has_orientation && !(std::abs(n - 1.0) <= 1e-6)) {
      throw InputError(pose + " " + std::to_string(i) +
                       " has an orientation that is not a rotation (quaternion norm " +
                       std::to_string(n) + ", expected 1)");
    }
  }
}

std::vector<int> FilterOrThrow(const Points& points, const Trajectory& trajectory,
                               const MapScale& scale, const FilterOptions& options,
                               FilterReport* report, int num_threads,
                               StatisticalState* statistical) {
  std::vector<int> kept =
      FilterPoints(points, trajectory, scale, options, report, num_threads, statistical);
  if (kept.empty()) {
    const FilterReport& f = *report;
    throw InputError("every map point was filtered away (" + std::to_string(f.input_points) +
                     " in: statistical removed " + std::to_string(f.removed_statistical) +
                     ", trajectory " + std::to_string(f.removed_trajectory) + ", clearance " +
                     std::to_string(f.removed_clearance) + ")");
  }
  return kept;
}

double HeldUpDegrees(const std::vector<double>& steps) {
  if (steps.empty()) return 0.25;
  std::vector<double> v = steps;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);  // lower median
  std::nth_element(v.begin(), mid, v.end());
  return std::clamp(2.0 * *mid, 0.25, 2.0);
}

bool SameHeights(const std::optional<VerticalEstimate>& a,
                 const std::optional<VerticalEstimate>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  if (a->up != b->up || a->floor_height != b->floor_height ||
      a->ceiling_height != b->ceiling_height || a->tile_size != b->tile_size ||
      a->tile_origin != b->tile_origin || a->tiles.size() != b->tiles.size()) {
    return false;
  }
  for (size_t i = 0; i < a->tiles.size(); ++i) {
    const VerticalEstimate::Tile& x = a->tiles[i];
    const VerticalEstimate::Tile& y = b->tiles[i];
    if (x.i != y.i || x.j != y.j || x.floor_height != y.floor_height ||
        x.ceiling_height != y.ceiling_height || x.min != y.min || x.max != y.max) {
      return false;
    }
  }
  return true;
}

bool EvidenceChange::Touches(const Vec3& origin, double reach) const {
  // Points as MakeSeedProblem takes them (its box's corners, rounded as it rounds them: far from
  // the origin a test relative to it would round otherwise), or a little beyond; walls as
  // WallsInReach clips them, or by their bounding box (a superset of those that meet it).
  const double r = reach * (1.0 + 1e-12);
  const Vec3 lo = origin - Vec3::Constant(reach), hi = origin + Vec3::Constant(reach);
  for (const Vec3& p : points) {
    if ((p - origin).cwiseAbs().maxCoeff() <= r || InBox(p, lo, hi)) {
      return true;
    }
  }
  const Eigen::AlignedBox3d box(origin - Vec3::Constant(r), origin + Vec3::Constant(r));
  for (const Segment& g : walls) {
    Eigen::AlignedBox3d b(g.a);
    b.extend(g.b);
    if (box.intersects(b) || WallMeetsBox(origin, reach, g)) return true;
  }
  return false;
}

EvidenceChange ChangeSince(const PipelineState& previous, const PipelineState& now,
                           const Points& points) {
  EvidenceChange c;
  std::set_difference(now.kept_idx.begin(), now.kept_idx.end(), previous.kept_idx.begin(),
                      previous.kept_idx.end(), std::back_inserter(c.added_kept));
  std::set_difference(previous.kept_idx.begin(), previous.kept_idx.end(), now.kept_idx.begin(),
                      now.kept_idx.end(), std::back_inserter(c.removed_kept));
  // Walls by their ends, as index permutations of either run's walls.
  auto less = [](const Segment& x, const Segment& y) {
    return std::lexicographical_compare(x.a.data(), x.a.data() + 3, y.a.data(), y.a.data() + 3) ||
           (x.a == y.a &&
            std::lexicographical_compare(x.b.data(), x.b.data() + 3, y.b.data(), y.b.data() + 3));
  };
  auto sorted = [&](const Segments& walls) {
    std::vector<int> order(walls.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) {
      return less(walls[i], walls[j]) || (!less(walls[j], walls[i]) && i < j);
    });
    return order;
  };
  const std::vector<int> before = sorted(previous.walls), after = sorted(now.walls);
  std::vector<std::pair<int, int>> common;  // (new index, old index)
  size_t i = 0, j = 0;
  while (i < before.size() || j < after.size()) {
    if (j == after.size() ||
        (i < before.size() && less(previous.walls[before[i]], now.walls[after[j]]))) {
      c.removed_walls.push_back(before[i++]);
    } else if (i == before.size() || less(now.walls[after[j]], previous.walls[before[i]])) {
      c.added_walls.push_back(after[j++]);
    } else {
      common.emplace_back(after[j++], before[i++]);
    }
  }
  std::sort(c.added_walls.begin(), c.added_walls.end());
  std::sort(c.removed_walls.begin(), c.removed_walls.end());
  std::sort(common.begin(), common.end());
  for (size_t t = 1; t < common.size(); ++t) {
    if (common[t].second < common[t - 1].second) c.walls_in_order = false;
  }
  c.wall_now.assign(previous.walls.size(), -1);
  for (const auto& [now_index, before_index] : common) c.wall_now[before_index] = now_index;
  auto longest = [](const Segments& walls) {  // as WallIndex measures it
    double m = 0.0;
    for (const Segment& g : walls) m = std::max(m, 0.5 * (g.b - g.a).norm());
    return m;
  };
  c.walls_comparable = c.walls_in_order && longest(previous.walls) == longest(now.walls);
  if (!SameHeights(previous.vertical, now.vertical)) return c;  // every seed computed afresh
  c.comparable = true;
  for (int k : c.added_kept) c.points.push_back(points[k]);
  for (int k : c.removed_kept) c.points.push_back(points[k]);
  for (int k : c.added_walls) c.walls.push_back(now.walls[k]);
  for (int k : c.removed_walls) c.walls.push_back(previous.walls[k]);
  return c;
}

FreeSpaceMap RunPipeline(const MapPoints& input, const Trajectory& input_trajectory,
                         const BuildOptions& given, const PipelineState* previous,
                         PipelineState* state, std::vector<char>* recomputed, BuildReport* report) {
  const auto t_start = Clock::now();
  const Points& points = input.points;
  // 0. Orientations in the camera convention, whatever body frame the input was written in.
  report->body_frame = ResolveBodyFrame(input_trajectory, given.body_frame);
  const Trajectory trajectory = ToCameraFrame(input_trajectory, report->body_frame.frame);
  if (state->trace && previous != nullptr) state->scale = previous->scale;
  // The spread feeds only auto lengths and, where up is estimated, the dominant plane's
  // tolerance (plane_tolerance, resolved under the occupied policy): a live map that has fixed
  // all of them keeps its last spread instead of measuring the distance of 4,096 points to the
  // path again (1.2 ms an update on ORB-SLAM2).
  const bool spread_unused =
      state->trace && previous != nullptr && LengthsFromData(given).empty() &&
      (given.vertical.up.has_value() ||
       (given.unknown == UnknownPolicy::kOccupied && given.vertical.plane_tolerance.has_value()));
  report->scale = EstimateScale(points, trajectory, given.num_threads,
                                state->trace ? &state->scale : nullptr, !spread_unused);
  CheckMapScale(points, trajectory, report->scale);
  report->warnings = InputWarnings(points, trajectory);
  report->unknown = given.unknown;
  // A live map holds the up of its last build while the estimate from everything stays within
  // HeldUpDegrees of it: the estimate moves with every keyframe (the built-in world's plane of
  // motion by about 1e-4 rad, a hand-held camera's by a median 0.6 degrees), and every region's
  // floor and ceiling faces follow it.
  std::optional<Vec3> held_up;
  std::string held_source;
  std::optional<Vec3> fresh_up;
  if (previous != nullptr && previous->vertical && !given.vertical.up &&
      given.unknown == UnknownPolicy::kOccupied) {
    const UpEstimate fresh =
        EstimateUp(points, trajectory, report->scale, std::nullopt,
                   ResolveVerticalOptions(given.vertical, report->scale).plane_tolerance);
    fresh_up = fresh.up;
    state->up_steps = previous->up_steps;
    if (previous->fresh_up) {
      const double step =
          std::acos(std::clamp(fresh.up.dot(*previous->fresh_up), -1.0, 1.0)) / kDegree;
      // A jump (the estimate's source changing: camera axes, plane of motion) is no wander.
      if (step <= 2.0) state->up_steps.push_back(step);
      if (state->up_steps.size() > kUpSteps) state->up_steps.erase(state->up_steps.begin());
    }
    if (fresh.up.dot(previous->vertical->up) >=
        std::cos(HeldUpDegrees(state->up_steps) * kDegree)) {
      held_up = previous->vertical->up;
      held_source = fresh.source;
    }
  }
  const auto resolve = [&]() {
    BuildOptions o = ResolveOptions(given, report->scale);
    if (held_up) o.vertical.up = held_up;
    // Heights held along an up that moved are along another axis: fitted afresh.
    if (previous != nullptr && given.unknown == UnknownPolicy::kOccupied && !given.vertical.up &&
        !held_up) {
      o.vertical.held_floor_height.reset();
      o.vertical.held_ceiling_height.reset();
    }
    return o;
  };
  // Every auto length a number, once (the box again below, once the height is known).
  BuildOptions options = resolve();

  // 1. Filters.
  auto t = Clock::now();
  // A live map brings the statistical filter's neighbours up to date instead of searching again.
  if (state->trace && previous != nullptr) state->statistical = previous->statistical;
  const std::vector<int> kept_idx =
      FilterOrThrow(points, trajectory, report->scale, options.filters, &report->filters,
                    options.num_threads, state->trace ? &state->statistical : nullptr);
  FreeSpaceMap map;
  map.trajectory = trajectory;
  map.margin = options.inflation.margin;
  map.obstacles.reserve(kept_idx.size());
  for (int i : kept_idx) map.obstacles.push_back(points[i]);
  report->filter_s = Seconds(t);

  // 1b. Unknown space as occupied: the frontier of what the map has seen free, floor, ceiling.
  const double margin = options.inflation.margin;
  const Points& obstacles = map.obstacles;
  std::optional<VerticalEstimate> vertical;
  if (options.unknown == UnknownPolicy::kOccupied) {
    t = Clock::now();
    vertical = EstimateVertical(points, trajectory, report->scale, options.vertical);
    if (held_up) vertical->up_source = held_source + ", held from the last update";
    state->fresh_up = fresh_up ? *fresh_up : vertical->up;
    // A floor or ceiling given beyond the trajectory leaves every seed outside: say so.
    double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
    for (const Pose& pose : trajectory) {
      lowest = std::min(lowest, vertical->up.dot(pose.position));
      highest = std::max(highest, vertical->up.dot(pose.position));
    }
    if (options.vertical.ceiling_height && !(*options.vertical.ceiling_height > highest)) {
      throw OptionError("vertical.ceiling_height",
                        internal::ShortNumber(*options.vertical.ceiling_height),
                        "above the trajectory (its highest pose at height " +
                            internal::ShortNumber(highest) + ")");
    }
    if (options.vertical.floor_height && !(*options.vertical.floor_height < lowest)) {
      throw OptionError(
          "vertical.floor_height", internal::ShortNumber(*options.vertical.floor_height),
          "below the trajectory (its lowest pose at height " + internal::ShortNumber(lowest) + ")");
    }
    const ObservedFreeMap observed = BuildObservedFree(
        input, kept_idx, trajectory, *vertical, report->scale, options.observed_free,
        &report->observed_free, previous != nullptr ? &previous->carve : nullptr,
        state->trace ? &state->carve : nullptr);
    map.frontier_walls = observed.FrontierWalls();
    report->vertical = *vertical;
    report->frontier_walls = static_cast<int>(map.frontier_walls.size());
    map.up = vertical->up;
    map.vertical = vertical;
    report->carve_s = Seconds(t);
  } else {
    // No floor or ceiling bounds the regions, but pictures and exports still look along up.
    t = Clock::now();
    const UpEstimate up = EstimateUp(points, trajectory, report->scale, options.vertical.up);
    map.up = up.up;
    report->vertical.up = up.up;
    report->vertical.up_source = up.source;
    report->carve_s = Seconds(t);
  }

  // 2. Seeds, and what each seed's region depends on.
  t = Clock::now();
  // With floor and ceiling bounding regions, the box may reach both from any seed between them:
  // those that points show. A height cap (where no plane was found) is no structure to reach;
  // counted, it made the box of a map seen by 20 keyframes three times the whole map's (the
  // incremental builder fixes its lengths from such a start).
  if (vertical) {
    double top = vertical->path_max_height, bottom = vertical->path_min_height;
    if (vertical->ceiling_from_points) top = std::max(top, vertical->ceiling_height);
    if (vertical->floor_from_points) bottom = std::min(bottom, vertical->floor_height);
    for (const VerticalEstimate::Tile& tile : vertical->tiles) {
      if (tile.ceiling_support > 0) top = std::max(top, tile.ceiling_height);
      if (tile.floor_support > 0) bottom = std::min(bottom, tile.floor_height);
    }
    report->scale.height = top - bottom;
    options = resolve();
  }
  report->options = options;
  report->options.body_frame = report->body_frame.frame;
  const double spacing = *options.seed_spacing;
  const double h = *options.box_half_extent;
  {
    double length = 0.0;
    for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
      length += (trajectory[i + 1].position - trajectory[i].position).norm();
    }
    const double needed = std::floor(length / spacing) + 2.0;
    if (needed > options.max_seeds) {
      throw OptionError("seed_spacing", internal::ShortNumber(spacing),
                        "at most max_seeds = " + std::to_string(options.max_seeds) +
                            " seeds along the path, which is " + internal::ShortNumber(length) +
                            " map units long and would need about " +
                            internal::ShortNumber(needed) + ": a spacing of at least " +
                            internal::ShortNumber(length / (options.max_seeds - 1)) +
                            ", or a larger max_seeds");
    }
  }
  const std::vector<Seed> seeds = PlaceSeeds(trajectory, spacing);
  // A live map gathers few seeds afresh (new ones, and those whose k nearest lost a point): a
  // scan of the kept points each costs less than a kd-tree over them (1.3 ms on ORB-SLAM2), up
  // to kScannedGathers of them; then the tree is built (once) for the rest. Either gives the
  // same points in the same order.
  constexpr int kScannedGathers = 16;
  std::optional<KdTree> tree;
  std::once_flag tree_built;
  std::atomic<int> gathers{0};
  if (previous == nullptr) tree.emplace(obstacles);
  auto gathering_tree = [&]() -> const KdTree* {
    if (previous == nullptr) return &*tree;
    if (gathers.fetch_add(1) < kScannedGathers) return nullptr;
    std::call_once(tree_built, [&]() { tree.emplace(obstacles); });
    return &*tree;
  };
  const WallIndex walls(map.frontier_walls);
  state->problems.resize(seeds.size());
  recomputed->assign(seeds.size(), 1);
  state->kept_idx = kept_idx;
  state->walls = map.frontier_walls;
  state->vertical = vertical;
  // What changed since `previous` (whose input is a prefix of this one): kept points added or
  // removed, frontier walls added or removed. With the same floor, ceiling and tiles, a seed that
  // stayed where it was and whose box (grown by margin) holds none of it has its old problem.
  const EvidenceChange change =
      previous != nullptr ? ChangeSince(*previous, *state, points) : EvidenceChange{};
  const double reach = h + margin;
  ParallelFor(seeds.size(), options.num_threads, [&](size_t s) {
    if (change.comparable && s < previous->problems.size()) {
      const SeedProblem& q = previous->problems[s];
      const bool has_next = s + 1 < seeds.size();
      if (q.origin == seeds[s].position && q.path_length == seeds[s].path_length &&
          q.has_next == has_next && (!has_next || q.next == seeds[s + 1].position - q.origin) &&
          !change.Touches(q.origin, reach)) {
        state->problems[s] = q;
        // The same walls, numbered as this run's.
        state->problems[s].walls_in_reach =
            WallsInReachSince(q.walls_in_reach, change, q.origin, reach, walls);
        (*recomputed)[s] = 0;
        return;
      }
    }
    // A live map's seed that stayed: its points in reach brought up to date, not gathered.
    if (previous == nullptr || s >= previous->problems.size() ||
        !UpdateSeedProblem(previous->problems[s], seeds, s, change, points, walls, h, margin,
                           static_cast<size_t>(options.k_nearest), &state->problems[s])) {
      state->problems[s] = MakeSeedProblem(seeds, s, gathering_tree(), obstacles, kept_idx, walls,
                                           h, margin, static_cast<size_t>(options.k_nearest));
    }
    if (vertical) {
      // Floor and ceiling of the seed's tile bound the region, `margin` inside them, where the
      // seed lies between; nearby tiles with a lower ceiling or higher floor limit it over them.
      SeedProblem& p = state->problems[s];
      const Vec3& up = vertical->up;
      const double height = up.dot(p.origin);
      const double floor = vertical->FloorAt(p.origin), ceiling = vertical->CeilingAt(p.origin);
      p.height_limits = HeightLimits(*vertical, p.origin, h + margin, floor, ceiling, margin);
      std::vector<std::pair<Vec3, double>> faces;
      if (height > floor + margin) faces.emplace_back(-up, height - floor - margin);
      if (height < ceiling - margin) faces.emplace_back(up, ceiling - margin - height);
      p.extra_A.resize(static_cast<Eigen::Index>(faces.size()), 3);
      p.extra_b.resize(static_cast<Eigen::Index>(faces.size()));
      for (size_t f = 0; f < faces.size(); ++f) {
        p.extra_A.row(f) = faces[f].first.transpose();
        p.extra_b(f) = faces[f].second;
      }
    }
    if (previous != nullptr && s < previous->problems.size()) {
      (*recomputed)[s] =
          !SameProblem(state->problems[s], state->walls, previous->problems[s], previous->walls);
    }
  });
  report->seeding_s = Seconds(t);

  // 3-5. Per seed, in parallel, in coordinates centred on the seed: inflate, certify, mesh.
  t = Clock::now();
  std::vector<SeedOutcome> outcomes =
      previous != nullptr ? previous->outcomes : std::vector<SeedOutcome>();
  outcomes.resize(seeds.size());
  // A live map's seeds whose problem changed by points and walls in reach alone: replay their
  // inflation against the change, and inflate only those it does not certify unchanged.
  std::vector<char> todo = *recomputed;
  if (previous != nullptr && state->trace) {
    std::vector<char> replayed(seeds.size(), 0);
    ParallelFor(seeds.size(), options.num_threads, [&](size_t s) {
      if (!todo[s] || s >= previous->problems.size()) return;
      bool refinished = false;
      SeedOutcome out;
      if (ReplaySeed(previous->problems[s], previous->walls, previous->outcomes[s],
                     state->problems[s], state->walls, change, seeds[s], points, options.k_nearest,
                     h, options.inflation, &out, &refinished)) {
        outcomes[s] = std::move(out);
        todo[s] = 0;
        (*recomputed)[s] = refinished;
        replayed[s] = 1;
      }
    });
    report->regions_replayed = static_cast<int>(std::count(replayed.begin(), replayed.end(), 1));
  }
  state->outcomes = SolveSeedsInParallel(state->problems, seeds, points, state->walls, todo,
                                         options.k_nearest, h, options.inflation,
                                         options.num_threads, std::move(outcomes), state->trace);
  report->inflation_s = Seconds(t);
  report->seed_work = BuildReport::SeedWork();
  for (size_t s = 0; s < seeds.size(); ++s) {
    if (todo[s]) report->seed_work += state->outcomes[s].work;
  }
  t = Clock::now();
  AssembleMap(state->outcomes, &map, report);
  report->assemble_s = Seconds(t);

  // 6. Adjacency: non-empty intersection, tested where vertex bounding boxes overlap; a pair of
  // regions both reused from `previous` keeps its answer.
  t = Clock::now();
  std::vector<int> seed_of;  // region id -> seed index
  for (size_t s = 0; s < state->outcomes.size(); ++s) {
    if (state->outcomes[s].status != RegionStatus::kSeedBlocked)
      seed_of.push_back(static_cast<int>(s));
  }
  std::function<int(int, int)> known;
  std::set<std::pair<int, int>> adjacent_before;
  if (previous != nullptr) {
    adjacent_before.insert(previous->adjacent_seeds.begin(), previous->adjacent_seeds.end());
    known = [&](int i, int j) {
      const int a = seed_of[i], b = seed_of[j];
      const auto reused = [&](int s) {
        return static_cast<size_t>(s) < previous->problems.size() && !(*recomputed)[s];
      };
      if (!reused(a) || !reused(b)) return -1;
      return adjacent_before.count({a, b}) > 0 ? 1 : 0;
    };
  }
  ComputeAdjacency(TouchTolerance(h), options.num_threads, &map, report, known);
  state->adjacent_seeds.clear();
  for (const auto& [i, j] : map.adjacency)
    state->adjacent_seeds.emplace_back(seed_of[i], seed_of[j]);
  report->adjacency_s = Seconds(t);
  report->total_s = Seconds(t_start);
  return map;
}

}  // namespace internal

FreeSpaceMap BuildFreeSpace(const MapPoints& input, const Trajectory& trajectory,
                            const BuildOptions& options, BuildReport* report_out) {
  options.Validate();
  if (input.points.empty()) throw InputError("no map points: the cloud is empty");
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  internal::CheckInputs(input.points, trajectory, "map point", "trajectory pose");
  CheckObservations(input, trajectory.size());  // under either policy
  BuildReport report;
  internal::PipelineState state;
  std::vector<char> recomputed;
  FreeSpaceMap map =
      internal::RunPipeline(input, trajectory, options, nullptr, &state, &recomputed, &report);
  if (report_out) *report_out = std::move(report);
  return map;
}

FreeSpaceMap BuildFreeSpace(const Points& points, const Trajectory& trajectory,
                            const BuildOptions& options, BuildReport* report_out) {
  MapPoints input;
  input.points = points;
  return BuildFreeSpace(input, trajectory, options, report_out);
}

}  // namespace navspace
