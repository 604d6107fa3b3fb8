// The only translation unit that uses OctoMap (its ray traversal).
#include "navspace/carving/observed_free.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/kdtree_internal.h"
#include "navspace/core/error.h"
#include "seeding/path_internal.h"

namespace navspace {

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
  if (inferred_viewer_window < 0 || inferred_viewer_window > 100) {
    throw OptionError("observed_free.inferred_viewer_window", std::to_string(inferred_viewer_window),
                      "0 <= inferred_viewer_window <= 100");
  }
  if (max_range && !(*max_range > 0.0 && std::isfinite(*max_range))) {
    throw OptionError("observed_free.max_range", std::to_string(*max_range),
                      "max_range > 0 and finite, or auto");
  }
}

ObservedFreeMap BuildObservedFree(const MapPoints& map, const std::vector<int>& kept,
                                  const Trajectory& trajectory, const VerticalEstimate& vertical,
                                  const MapScale& scale, const ObservedFreeOptions& options,
                                  ObservedFreeReport* report_out) {
  options.Validate();
  if (trajectory.empty()) throw InputError("the trajectory has no poses");
  const int n_poses = static_cast<int>(trajectory.size());
  const int n_points = static_cast<int>(map.points.size());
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
  ObservedFreeReport report;
  const double cell = options.cell_size.value_or(0.25 * scale.local);
  const double min_stop = options.min_ray_stop.value_or(cell);
  const double max_range = options.max_range.value_or(4.0 * scale.spread);
  report.cell_size = cell;

  // The grid is anchored at the first pose, so it stays put as keyframes are appended.
  const Vec3 origin = trajectory.front().position;
  ObservedFreeMap out(origin, vertical.up, cell, vertical.floor_height, vertical.ceiling_height);

  // The frame OctoMap works in: x, y across up, z along up, about `origin`.
  const Vec3 up = vertical.up.normalized();
  const Vec3 e1 = up.unitOrthogonal();
  const Vec3 e2 = up.cross(e1);
  auto local = [&](const Vec3& x) {
    const Vec3 d = x - origin;
    return octomap::point3d(static_cast<float>(e1.dot(d)), static_cast<float>(e2.dot(d)),
                            static_cast<float>(up.dot(d)));
  };
  const double floor_local = vertical.floor_height - up.dot(origin);
  const double ceiling_local = vertical.ceiling_height - up.dot(origin);
  octomap::OcTree tree(cell);
  octomap::KeySet occupied;
  std::vector<char> is_kept(map.points.size(), 0);
  for (int i : kept) {
    is_kept[i] = 1;
    occupied.insert(tree.coordToKey(local(map.points[i])));
  }

  // Viewers: as the input says, or inferred from the trajectory.
  std::vector<Observation> inferred;
  const std::vector<Observation>* observations = &map.observations;
  if (map.observations.empty()) {
    Points positions;
    for (const Pose& p : trajectory) positions.push_back(p.position);
    const internal::KdTree pose_tree(positions);
    const double cos_fov = std::cos(60.0 * 3.14159265358979323846 / 180.0);
    for (int i : kept) {
      const Vec3& x = map.points[i];
      const int nearest = pose_tree.Nearest(x, 1)[0];
      for (int k = std::max(0, nearest - options.inferred_viewer_window);
           k <= std::min(n_poses - 1, nearest + options.inferred_viewer_window); ++k) {
        const Pose& pose = trajectory[k];
        const Vec3 v = x - pose.position;
        if (v.norm() > max_range) continue;
        if (pose.has_orientation) {
          const Vec3 body = pose.orientation.inverse() * v;
          if (!(body.z() > cos_fov * body.norm())) continue;
        }
        inferred.push_back({k, i});
      }
    }
    report.inferred_observations = static_cast<int>(inferred.size());
    observations = &inferred;
  }

  // Viewing rays, stopped short of their points by the depth noise.
  auto mark_key = [&](const octomap::OcTreeKey& key) {
    const double z = tree.keyToCoord(key[2]);
    if (z < floor_local || z > ceiling_local) return;
    out.MarkFree(static_cast<long>(key[0]) - 32768, static_cast<long>(key[1]) - 32768);
  };
  octomap::KeyRay ray;
  for (const Observation& o : *observations) {
    if (!is_kept[o.point]) continue;  // filtered points are noise: they carve nothing
    const Vec3& c = trajectory[o.pose].position;
    const Vec3& x = map.points[o.point];
    const double depth = (x - c).norm();
    if (depth > max_range) continue;
    const double stop = std::max(options.noise_sigmas * options.relative_depth_noise * depth, min_stop);
    ++report.rays;
    if (depth <= stop) {
      ++report.rays_too_short;
      continue;
    }
    const Vec3 end = c + (x - c) * (1.0 - stop / depth);
    if (!tree.computeRayKeys(local(c), local(end), ray)) continue;
    bool blocked = false;
    for (const octomap::OcTreeKey& key : ray) {
      if (occupied.count(key)) {
        blocked = true;
        break;
      }
    }
    if (blocked) {
      ++report.rays_blocked;
      continue;
    }
    for (const octomap::OcTreeKey& key : ray) mark_key(key);
    // (The cell holding the ray's end is left out: it may reach past the surface.)
  }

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
