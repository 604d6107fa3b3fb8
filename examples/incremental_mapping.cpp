// Feeds the built-in world to the incremental builder as a SLAM system would: keyframe by
// keyframe, each with the points it saw first and the earlier points it saw again. Default
// options: the first keyframes are gathered, then the auto lengths are fixed from them. Then the
// rest arrive in chunks of 25 keyframes, with up, floor and ceiling given (a ground robot knows
// them), so that regions far from new data are reused. Prints what each step created,
// changed and reused, and how long it took.
#include <navspace/pipeline/incremental_builder.h>
#include <navspace/world/synthetic_world.h>

#include <algorithm>
#include <cstdio>
#include <vector>

int main() {
  const navspace::SyntheticWorld world = navspace::MakeBuiltInWorld("square_loop", 1);
  const size_t n = world.trajectory.size();
  // The keyframe that saw each point first, and what each keyframe saw.
  std::vector<int> first(world.map.points.size(), static_cast<int>(n) - 1);
  for (const navspace::Observation& ob : world.map.observations) {
    first[ob.point] = std::min(first[ob.point], static_cast<int>(ob.pose));
  }
  std::vector<std::vector<int>> seen_first(n), seen_again(n);
  for (size_t i = 0; i < first.size(); ++i) seen_first[first[i]].push_back(static_cast<int>(i));
  for (const navspace::Observation& ob : world.map.observations) {
    if (ob.pose != first[ob.point]) seen_again[ob.pose].push_back(ob.point);
  }
  std::vector<int> id(world.map.points.size(), -1);  // a point's index in the builder
  int next = 0;

  navspace::IncrementalBuilder builder;  // default options: lengths fixed from the first keyframes
  int steps = 0, created = 0, changed = 0, reused = 0;
  double total_s = 0.0;
  size_t k = 0;
  // Keyframe by keyframe until the first build.
  for (; k < n && !builder.built(); ++k) {
    navspace::Points points;
    for (int i : seen_first[k]) {
      points.push_back(world.map.points[i]);
      id[i] = next++;
    }
    std::vector<int> again;
    for (int i : seen_again[k]) {
      if (id[i] >= 0) again.push_back(id[i]);
    }
    const auto update = builder.AddKeyframe(world.trajectory[k], points, again);
    total_s += update.time_s;
    if (update.built) {
      std::printf("keyframe %zu: first build, %zu regions, %.1f ms\n", k, update.new_regions.size(),
                  1e3 * update.time_s);
      created += static_cast<int>(update.new_regions.size());
      ++steps;
    }
  }
  // A ground robot knows its up (gravity) and roughly where floor and ceiling are. Estimated
  // afresh on each step they would move a little and touch every region (the result would still
  // equal the batch build); given, far regions are reused. (Up estimated from the first
  // keyframes alone, a straight drive, is not good enough to fix: it tilts.)
  navspace::BuildOptions fixed = builder.options();
  fixed.vertical.up = navspace::Vec3::UnitZ();
  fixed.vertical.floor_height = 0.0;
  fixed.vertical.ceiling_height = 2.5;
  std::printf("fixed from the first %zu keyframes: seed spacing %.3f, box half-extent %.3f\n", k,
              *fixed.seed_spacing, *fixed.box_half_extent);
  navspace::IncrementalBuilder steady(fixed);
  {
    navspace::Trajectory poses(world.trajectory.begin(), world.trajectory.begin() + k);
    const auto update = steady.Add(poses, builder.points(), builder.observations());
    std::printf("with up, floor and ceiling fixed: %zu regions from %zu keyframes, %.1f ms\n",
                update.new_regions.size(), k, 1e3 * update.time_s);
  }
  constexpr size_t kStep = 25;
  for (; k < n; k += kStep) {
    navspace::Trajectory poses;
    navspace::Points points;
    std::vector<navspace::Observation> observations;
    const size_t end = std::min(n, k + kStep);
    for (size_t j = k; j < end; ++j) {
      poses.push_back(world.trajectory[j]);
      for (int i : seen_first[j]) {
        points.push_back(world.map.points[i]);
        id[i] = next++;
      }
    }
    for (size_t j = k; j < end; ++j) {
      for (int i : seen_first[j]) observations.push_back({static_cast<int>(j), id[i]});
      for (int i : seen_again[j]) observations.push_back({static_cast<int>(j), id[i]});
    }
    const auto update = steady.Add(poses, points, observations);
    std::printf("keyframes %zu-%zu: %zu new, %zu recomputed, %d reused regions, %.1f ms\n", k,
                end - 1, update.new_regions.size(), update.changed_regions.size(), update.reused,
                1e3 * update.time_s);
    ++steps;
    total_s += update.time_s;
    created += static_cast<int>(update.new_regions.size());
    changed += static_cast<int>(update.changed_regions.size());
    reused += update.reused;
  }
  const navspace::BuildReport& r = steady.report();
  std::printf(
      "incremental_mapping: %d steps, %d regions (%d created, %d recomputed, %d reused), "
      "%d violations, %.0f ms in all\n",
      steps, r.regions, created, changed, reused, r.certificate_violations, 1e3 * total_s);
  return r.regions > 0 && r.certificate_violations == 0 && reused > 0 ? 0 : 1;
}
