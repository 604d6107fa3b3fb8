// The only translation unit that uses OctoMap (its ray traversal).
#include "navspace/carving/observed_free.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include "core/kdtree_internal.h"
#include "core/parallel_internal.h"
#include "navspace/core/error.h"
#include "seeding/path_internal.h"

namespace navspace {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The cells (OctoMap keys) holding a kept point: a bitmap over their bounding box where that is
// at most 2^27 cells (16 MiB), else a hash set. Lookups are const and thread safe.
class OccupiedCells {
 public:
  explicit OccupiedCells(const std::vector<octomap::OcTreeKey>& keys) {
    if (keys.empty()) return;
    lo_ = hi_ = keys.front();
    for (const octomap::OcTreeKey& k : keys) {
      for (int d = 0; d < 3; ++d) {
        lo_[d] = std::min(lo_[d], k[d]);
        hi_[d] = std::max(hi_[d], k[d]);
      }
    }
    for (int d = 0; d < 3; ++d) size_[d] = static_cast<size_t>(hi_[d] - lo_[d]) + 1;
    if (size_[0] * size_[1] * size_[2] <= (size_t{1} << 27)) {
      bits_.assign(size_[0] * size_[1] * size_[2], false);
      for (const octomap::OcTreeKey& k : keys) bits_[Index(k)] = true;
    } else {
      set_.insert(keys.begin(), keys.end());
    }
  }
  bool Contains(const octomap::OcTreeKey& k) const {
    if (bits_.empty()) return !set_.empty() && set_.count(k) > 0;
    for (int d = 0; d < 3; ++d) {
      if (k[d] < lo_[d] || k[d] > hi_[d]) return false;
    }
    return bits_[Index(k)];
  }

 private:
  size_t Index(const octomap::OcTreeKey& k) const {
    return (static_cast<size_t>(k[2] - lo_[2]) * size_[1] + static_cast<size_t>(k[1] - lo_[1])) * size_[0] +
           static_cast<size_t>(k[0] - lo_[0]);
  }
  octomap::OcTreeKey lo_, hi_;
  size_t size_[3] = {0, 0, 0};
  std::vector<bool> bits_;
  octomap::KeySet set_;
};

// Candidate viewpoints along the path: one every `spacing` of path length, interpolated between
// the poses (positions linearly, orientations by slerp), plus every pose that has turned more
// than 15 degrees since the last viewpoint (turning on the spot). A keyframe file and a 30 Hz
// file of the same drive give much the same viewpoints. `arc` gets each one's path length.
Trajectory Viewpoints(const Trajectory& trajectory, double spacing, std::vector<double>* arc) {
  const double cos_turn = std::cos(15.0 * kPi / 180.0);
  // At most about a million viewpoints, whatever the path's length against the spacing.
  double total = 0.0;
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
    total += (trajectory[i + 1].position - trajectory[i].position).norm();
  }
  spacing = std::max(spacing, total * 1e-6);
  Trajectory out;
  auto add = [&](const Pose& p, double s) {
    out.push_back(p);
    arc->push_back(s);
  };
  add(trajectory.front(), 0.0);
  double s = 0.0;        // path length at pose i
  double next = spacing;  // path length of the next interpolated viewpoint
  for (size_t i = 0; i + 1 < trajectory.size(); ++i) {
    const Pose& a = trajectory[i];
    const Pose& b = trajectory[i + 1];
    const double length = (b.position - a.position).norm();
    for (; next < s + length; next += spacing) {
      const double t = (next - s) / length;
      Pose p;
      p.timestamp = a.timestamp + t * (b.timestamp - a.timestamp);
      p.position = a.position + t * (b.position - a.position);
      p.has_orientation = a.has_orientation && b.has_orientation;
      if (p.has_orientation) p.orientation = a.orientation.slerp(t, b.orientation);
      add(p, next);
    }
    s += length;
    const Pose& last = out.back();
    const bool turned = b.has_orientation && last.has_orientation &&
                        (b.orientation * Vec3::UnitZ()).dot(last.orientation * Vec3::UnitZ()) < cos_turn;
    if (turned || i + 2 == trajectory.size()) add(b, s);
  }
  return out;
}

// Viewers of points that the input names none for, by geometry over the whole path: for each
// kept point, the viewpoints within `max_range` that have it inside the field-of-view cone, of
// which at most `max_inferred_viewers` spread evenly along the path length they cover.
// Observation::pose indexes `viewpoints`.
std::vector<Observation> InferViewers(const Points& points, const std::vector<int>& kept,
                                      const Trajectory& viewpoints, const std::vector<double>& arc,
                                      const ObservedFreeOptions& options, double max_range,
                                      ObservedFreeReport* report) {
  Points positions, axes;  // optical axes in the map frame; zero where a pose has no orientation
  positions.reserve(viewpoints.size());
  axes.reserve(viewpoints.size());
  for (const Pose& p : viewpoints) {
    positions.push_back(p.position);
    axes.push_back(p.has_orientation ? Vec3(p.orientation * Vec3::UnitZ()) : Vec3::Zero());
  }
  const internal::KdTree pose_tree(positions);
  const double cos_half_fov = std::cos(0.5 * options.field_of_view_deg * kPi / 180.0);
  const size_t max_viewers = static_cast<size_t>(options.max_inferred_viewers);

  std::vector<std::vector<Observation>> per_point(kept.size());
  internal::ParallelFor(kept.size(), internal::ResolveThreads(options.num_threads), [&](size_t k) {
    const int point = kept[k];
    const Vec3& x = points[point];
    std::vector<int> in_view;  // indices into viewpoints, by path length
    for (int c : pose_tree.WithinRadius(x, max_range)) {
      const Vec3 v = x - positions[c];
      if (!(v.squaredNorm() > 0.0)) continue;
      if (!axes[c].isZero() && !(axes[c].dot(v) >= cos_half_fov * v.norm())) continue;
      in_view.push_back(c);
    }
    std::sort(in_view.begin(), in_view.end());
    std::vector<Observation>& out = per_point[k];
    if (in_view.size() <= max_viewers) {
      for (int c : in_view) out.push_back({c, point});
      return;
    }
    // Evenly spread targets along the covered path length; the candidate nearest each.
    const double s0 = arc[in_view.front()], s1 = arc[in_view.back()];
    size_t j = 0;
    int previous = -1;
    for (size_t t = 0; t < max_viewers; ++t) {
      const double target = max_viewers == 1 ? 0.5 * (s0 + s1)
                                             : s0 + (s1 - s0) * static_cast<double>(t) /
                                                        static_cast<double>(max_viewers - 1);
      while (j + 1 < in_view.size() &&
             std::abs(arc[in_view[j + 1]] - target) <= std::abs(arc[in_view[j]] - target)) {
        ++j;
      }
      if (in_view[j] == previous) continue;
      previous = in_view[j];
      out.push_back({in_view[j], point});
    }
  });
  std::vector<Observation> inferred;
  for (const auto& v : per_point) {
    inferred.insert(inferred.end(), v.begin(), v.end());
    report->points_with_inferred_viewers += !v.empty();
  }
  report->inferred_observations = static_cast<int>(inferred.size());
  report->candidate_viewers = static_cast<int>(viewpoints.size());
  return inferred;
}

}  // namespace

ObservedFreeMap::ObservedFreeMap(const Vec3& origin, const Vec3& up, double cell,
                                 double floor_height, double ceiling_height)
    : origin_(origin), up_(up.normalized()), cell_(cell), floor_(floor_height),
      ceiling_(ceiling_height) {
  e1_ = up_.unitOrthogonal();
  e2_ = up_.cross(e1_);
}

std::pair<long, long> ObservedFreeMap::ColumnOf(const Vec3& x) const {
  const Vec3 d = x - origin_;
  return {static_cast<long>(std::floor(e1_.dot(d) / cell_)),
          static_cast<long>(std::floor(e2_.dot(d) / cell_))};
}

ObservedFreeMap::Column ObservedFreeMap::state(long i, long j) const {
  return free_.count(Key(i, j)) ? Column::kFree : Column::kUnknown;
}

void ObservedFreeMap::MarkFree(long i, long j) {
  if (free_.insert(Key(i, j)).second) free_cells_.emplace_back(i, j);
}

void ObservedFreeMap::MarkFreeKey(long long key) {
  if (free_.insert(key).second) {
    free_cells_.emplace_back(static_cast<long>(key >> 32), static_cast<long>(static_cast<std::int32_t>(key & 0xffffffffLL)));
  }
}

std::vector<std::pair<long, long>> ObservedFreeMap::FrontierColumns() const {
  std::set<std::pair<long, long>> frontier;
  for (const auto& [i, j] : free_cells_) {
    for (long di = -1; di <= 1; ++di) {
      for (long dj = -1; dj <= 1; ++dj) {
        if (state(i + di, j + dj) == Column::kUnknown) frontier.emplace(i + di, j + dj);
      }
    }
  }
  return {frontier.begin(), frontier.end()};
}

Vec3 ObservedFreeMap::ColumnCentre(long i, long j, double h) const {
  return origin_ + (i + 0.5) * cell_ * e1_ + (j + 0.5) * cell_ * e2_ +
         (h - up_.dot(origin_)) * up_;
}

Segments ObservedFreeMap::FrontierWalls() const {
  // Walls on the edges an unknown frontier column shares with a free 4-neighbour (at both
  // corners and the midpoint of each such edge): regions then stop at the boundary between seen
  // and unseen columns, to within half the wall spacing, instead of reaching half a cell into
  // the unknown one. A column that touches seen space only diagonally keeps a wall at its
  // centre. Places are in doubled grid coordinates: (2i, 2j) is a corner, (2i+1, 2j+1) a centre.
  std::set<std::pair<long, long>> places;
  auto edge = [&](long x0, long y0, long x1, long y1) {
    places.emplace(x0, y0);
    places.emplace((x0 + x1) / 2, (y0 + y1) / 2);
    places.emplace(x1, y1);
  };
  for (const auto& [i, j] : FrontierColumns()) {
    const long x = 2 * i, y = 2 * j;
    bool side = false;
    if (state(i - 1, j) == Column::kFree) { edge(x, y, x, y + 2); side = true; }
    if (state(i + 1, j) == Column::kFree) { edge(x + 2, y, x + 2, y + 2); side = true; }
    if (state(i, j - 1) == Column::kFree) { edge(x, y, x + 2, y); side = true; }
    if (state(i, j + 1) == Column::kFree) { edge(x, y + 2, x + 2, y + 2); side = true; }
    if (!side) places.emplace(x + 1, y + 1);
  }
  Segments out;
  out.reserve(places.size());
  for (const auto& [X, Y] : places) {
    const Vec3 foot = origin_ + 0.5 * X * cell_ * e1_ + 0.5 * Y * cell_ * e2_ - up_.dot(origin_) * up_;
    out.push_back({foot + floor_ * up_, foot + ceiling_ * up_});
  }
  return out;
}

void ObservedFreeOptions::Validate() const {
  if (cell_size && !(*cell_size > 0.0 && std::isfinite(*cell_size))) {
    throw OptionError("observed_free.cell_size", std::to_string(*cell_size),
                      "cell_size > 0 and finite, or auto");
  }
  if (!(relative_depth_noise >= 0.0 && relative_depth_noise < 1.0)) {
    throw OptionError("observed_free.relative_depth_noise", std::to_string(relative_depth_noise),
                      "0 <= relative_depth_noise < 1");
  }
  if (!(noise_sigmas >= 0.0 && std::isfinite(noise_sigmas))) {
    throw OptionError("observed_free.noise_sigmas", std::to_string(noise_sigmas),
                      "noise_sigmas >= 0 and finite");
  }
  if (min_ray_stop && !(*min_ray_stop >= 0.0 && std::isfinite(*min_ray_stop))) {
    throw OptionError("observed_free.min_ray_stop", std::to_string(*min_ray_stop),
                      "min_ray_stop >= 0 and finite, or auto");
  }
  if (!(robot_radius >= 0.0 && std::isfinite(robot_radius))) {
    throw OptionError("observed_free.robot_radius", std::to_string(robot_radius),
                      "robot_radius >= 0 and finite");
  }
  if (!(field_of_view_deg > 0.0 && field_of_view_deg <= 180.0)) {
    throw OptionError("observed_free.field_of_view_deg", std::to_string(field_of_view_deg),
                      "0 < field_of_view_deg <= 180");
  }
  if (max_inferred_viewers < 1 || max_inferred_viewers > 64) {
    throw OptionError("observed_free.max_inferred_viewers", std::to_string(max_inferred_viewers),
                      "1 <= max_inferred_viewers <= 64");
  }
  if (viewer_spacing && !(*viewer_spacing > 0.0 && std::isfinite(*viewer_spacing))) {
    throw OptionError("observed_free.viewer_spacing", std::to_string(*viewer_spacing),
                      "viewer_spacing > 0 and finite, or auto");
  }
  if (!(max_blocked_share >= 0.0 && max_blocked_share <= 1.0)) {
    throw OptionError("observed_free.max_blocked_share", std::to_string(max_blocked_share),
                      "0 <= max_blocked_share <= 1");
  }
  if (min_points_per_column < 1 || min_points_per_column > 16) {
    throw OptionError("observed_free.min_points_per_column", std::to_string(min_points_per_column),
                      "1 <= min_points_per_column <= 16");
  }
  if (num_threads < 0 || num_threads > 1024) {
    throw OptionError("observed_free.num_threads", std::to_string(num_threads),
                      "0 <= num_threads <= 1024");
  }
  if (max_range && !(*max_range > 0.0 && std::isfinite(*max_range))) {
    throw OptionError("observed_free.max_range", std::to_string(*max_range),
                      "max_range > 0 and finite, or auto");
  }
}

void CheckObservations(const MapPoints& map, size_t num_poses) {
  const long long n_poses = static_cast<long long>(num_poses);
  const long long n_points = static_cast<long long>(map.points.size());
  for (size_t k = 0; k < map.observations.size(); ++k) {
    const Observation& o = map.observations[k];
    if (o.pose < 0 || o.pose >= n_poses) {
      throw InputError("observation " + std::to_string(k) + " names pose " + std::to_string(o.pose) +
                       ", but the trajectory has " + std::to_string(n_poses) + " poses");
    }
    if (o.point < 0 || o.point >= n_points) {
      throw InputError("observation " + std::to_string(k) + " names point " +
                       std::to_string(o.point) + ", but the map has " + std::to_string(n_points) +
                       " points");
    }
  }
}

ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report_out) {
  options.Validate();
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  CheckObservations(map, trajectory.size());
  ObservedFreeReport report;
  const double cell = options.cell_size.value_or(0.25 * scale.local);
  const double min_stop = options.min_ray_stop.value_or(cell);
  const double max_range = options.max_range.value_or(4.0 * scale.spread);
  report.cell_size = cell;

  // The grid is anchored at the first pose, so it stays put as keyframes are appended.
  const Vec3 origin = trajectory.front().position;
  // Floor and ceiling over all tiles: frontier walls stand from the lowest floor to the highest
  // ceiling, so no region passes over or under them where the local heights differ.
  const double lowest_floor = vertical.LowestFloor(), highest_ceiling = vertical.HighestCeiling();
  ObservedFreeMap out(origin, vertical.up, cell, lowest_floor, highest_ceiling);

  // The frame OctoMap works in: x, y across up, z along up, about `origin`.
  const Vec3 up = vertical.up.normalized();
  const Vec3 e1 = up.unitOrthogonal();
  const Vec3 e2 = up.cross(e1);
  auto local = [&](const Vec3& x) {
    const Vec3 d = x - origin;
    return octomap::point3d(static_cast<float>(e1.dot(d)), static_cast<float>(e2.dot(d)),
                            static_cast<float>(up.dot(d)));
  };
  const double floor_local = lowest_floor - up.dot(origin);
  const double ceiling_local = highest_ceiling - up.dot(origin);
  octomap::OcTree tree(cell);
  std::vector<octomap::OcTreeKey> kept_keys;
  kept_keys.reserve(kept.size());
  for (int i : kept) kept_keys.push_back(tree.coordToKey(local(map.points[i])));
  const OccupiedCells occupied(kept_keys);

  // Viewers: as the input says, or inferred by geometry; grouped by point (stable, so each
  // point's rays come in the input's order).
  std::vector<Observation> inferred;
  Trajectory viewpoints;
  const std::vector<Observation>* observations = &map.observations;
  const Trajectory* cameras = &trajectory;
  if (map.observations.empty()) {
    std::vector<double> arc;
    viewpoints = Viewpoints(trajectory, options.viewer_spacing.value_or(cell), &arc);
    inferred = InferViewers(map.points, kept, viewpoints, arc, options, max_range, &report);
    observations = &inferred;
    cameras = &viewpoints;
  }
  std::vector<int> first(map.points.size() + 1, 0);  // CSR: the rays of point i
  for (const Observation& o : *observations) ++first[o.point + 1];
  for (size_t i = 0; i < map.points.size(); ++i) first[i + 1] += first[i];
  std::vector<int> viewer(observations->size());
  {
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (const Observation& o : *observations) viewer[fill[o.point]++] = o.pose;
  }

  // Viewing rays, stopped short of their points by the depth noise, per point in fixed chunks of
  // points (so the order columns are first marked in does not depend on the thread count). Where
  // viewers are inferred, a point whose rays are blocked more often than `max_blocked_share` lies
  // behind a surface, seen through a gap or a stretch without features: none of its rays is
  // trusted; and a column is seen free where trusted rays to at least `min_points_per_column`
  // different points, from two different viewpoints, cross it.
  // Observations the input gives are used as they are: each unblocked ray is trusted.
  const bool inferring = map.observations.empty();
  const size_t need = inferring ? static_cast<size_t>(options.min_points_per_column) : 1;
  const double max_blocked_share = inferring ? options.max_blocked_share : 1.0;
  struct ChunkResult {
    struct Mark {
      long long column;
      int point;
      int viewers[2];  // up to two different viewpoints of the point's rays through the column
    };
    std::vector<Mark> marks;  // each point's columns once
    int rays = 0, blocked = 0, too_short = 0, distrusted_points = 0, distrusted_rays = 0;
  };
  constexpr size_t kChunk = 64;
  const size_t n_kept = kept.size();
  std::vector<ChunkResult> chunks((n_kept + kChunk - 1) / kChunk);
  internal::ParallelFor(chunks.size(), internal::ResolveThreads(options.num_threads), [&](size_t c) {
    ChunkResult& r = chunks[c];
    octomap::KeyRay ray;
    std::vector<std::pair<long long, int>> columns;  // (column, viewer) of the point's unblocked rays
    for (size_t k = c * kChunk; k < std::min(n_kept, (c + 1) * kChunk); ++k) {
      const int point = kept[k];
      const Vec3& x = map.points[point];
      columns.clear();
      int cast = 0, blocked_here = 0;
      for (int v = first[point]; v < first[point + 1]; ++v) {
        const Vec3& cam = (*cameras)[viewer[v]].position;
        const double depth = (x - cam).norm();
        if (depth > max_range) continue;
        const double stop = std::max(options.noise_sigmas * options.relative_depth_noise * depth, min_stop);
        ++r.rays;
        if (depth <= stop) {
          ++r.too_short;
          continue;
        }
        const Vec3 end = cam + (x - cam) * (1.0 - stop / depth);
        if (!tree.computeRayKeys(local(cam), local(end), ray)) continue;
        ++cast;
        bool blocked = false;
        for (const octomap::OcTreeKey& key : ray) {
          if (occupied.Contains(key)) {
            blocked = true;
            break;
          }
        }
        if (blocked) {
          ++blocked_here;
          continue;
        }
        // (The cell holding the ray's end is left out: it may reach past the surface.)
        for (const octomap::OcTreeKey& key : ray) {
          const double z = tree.keyToCoord(key[2]);
          if (z < floor_local || z > ceiling_local) continue;
          columns.emplace_back(ObservedFreeMap::Key(static_cast<long>(key[0]) - 32768,
                                                    static_cast<long>(key[1]) - 32768),
                               viewer[v]);
        }
      }
      r.blocked += blocked_here;
      if (cast > 0 && blocked_here > max_blocked_share * cast) {
        ++r.distrusted_points;
        r.distrusted_rays += cast - blocked_here;
        continue;
      }
      std::sort(columns.begin(), columns.end());
      columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
      for (size_t a = 0; a < columns.size();) {
        size_t b = a + 1;
        while (b < columns.size() && columns[b].first == columns[a].first) ++b;
        r.marks.push_back({columns[a].first, point, {columns[a].second, b > a + 1 ? columns[a + 1].second : -1}});
        a = b;
      }
    }
  });
  // Merged in chunk order: a column is free once rays to `need` different points, from `need`
  // different viewpoints, crossed it (rays of one viewpoint to points in a line cross nothing).
  struct Support {
    int points = 0;
    int viewers[2] = {-1, -1};
    int n_viewers = 0;
    bool free = false;
  };
  std::unordered_map<long long, Support> support;
  size_t n_marks = 0;
  for (const ChunkResult& r : chunks) n_marks += r.marks.size();
  support.reserve(n_marks / 4 + 16);
  for (const ChunkResult& r : chunks) {
    report.rays += r.rays;
    report.rays_blocked += r.blocked;
    report.rays_too_short += r.too_short;
    report.distrusted_points += r.distrusted_points;
    report.rays_distrusted += r.distrusted_rays;
    for (const auto& m : r.marks) {
      Support& c = support[m.column];
      ++c.points;  // each point marks a column at most once: a count of different points
      for (int v : m.viewers) {
        if (v < 0 || c.n_viewers >= 2 || v == c.viewers[0]) continue;
        c.viewers[c.n_viewers++] = v;
      }
      if (!c.free && c.points >= static_cast<int>(need) && c.n_viewers >= std::min<int>(2, static_cast<int>(need))) {
        c.free = true;
        out.MarkFreeKey(m.column);
      }
    }
  }
  for (const auto& [column, c] : support) report.columns_unsupported += !c.free;

  // The robot's swept volume along its path.
  const Points path = internal::PathPositions(trajectory);
  const internal::PathSamples samples = internal::DensifyPath(path, 0.5 * cell);
  const long reach = static_cast<long>(std::ceil(options.robot_radius / cell));
  for (const Vec3& s : samples.points) {
    const auto [ci, cj] = out.ColumnOf(s);
    for (long di = -reach; di <= reach; ++di) {
      for (long dj = -reach; dj <= reach; ++dj) {
        const Vec3 centre = out.ColumnCentre(ci + di, cj + dj, up.dot(s));
        if ((di == 0 && dj == 0) || (centre - s).norm() <= options.robot_radius) {
          out.MarkFree(ci + di, cj + dj);
        }
      }
    }
  }

  report.free_columns = out.free_columns();
  report.frontier_columns = static_cast<int>(out.FrontierColumns().size());
  report.free_area = report.free_columns * cell * cell;
  if (!out.free_list().empty()) {
    long i0 = out.free_list()[0].first, i1 = i0, j0 = out.free_list()[0].second, j1 = j0;
    for (const auto& [i, j] : out.free_list()) {
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
    report.unknown_area = static_cast<double>((i1 - i0 + 1) * (j1 - j0 + 1)) * cell * cell - report.free_area;
  }
  if (report_out) *report_out = report;
  return out;
}

}  // namespace navspace
