// Feeds the built-in world to the incremental builder a few keyframes at a time, as a SLAM
// system would, and prints how many regions each step created, changed and reused.
#include <navspace/pipeline/incremental_builder.h>
#include <navspace/world/synthetic_world.h>

#include <cstdio>
#include <vector>

int main() {
  const navspace::SyntheticWorld world = navspace::MakeBuiltInWorld("square_loop", 1);
  // Each point arrives with the first keyframe that observed it.
  std::vector<navspace::Points> arriving(world.trajectory.size());
  std::vector<int> first(world.map.points.size(), static_cast<int>(world.trajectory.size()) - 1);
  for (const navspace::Observation& ob : world.map.observations) {
    first[ob.point] = std::min(first[ob.point], static_cast<int>(ob.pose));
  }
  for (size_t i = 0; i < first.size(); ++i) arriving[first[i]].push_back(world.map.points[i]);

  navspace::BuildOptions options;
  options.seed_spacing = 0.6;
  options.box_half_extent = 1.8;
  options.filters.trajectory_distance = 3.0;
  options.filters.swept_radius = 0.15;
  options.observed_free.cell_size = 0.15;
  // Fixed up, floor and ceiling let regions far from new data be reused.
  options.vertical.up = navspace::Vec3::UnitZ();
  options.vertical.floor_height = 0.0;
  options.vertical.ceiling_height = 2.5;
  options.observed_free.max_range = 5.0;
  navspace::IncrementalBuilder builder(options);
  constexpr size_t kStep = 25;
  int steps = 0, created = 0, changed = 0, reused = 0;
  for (size_t k = 0; k < world.trajectory.size(); k += kStep) {
    navspace::Trajectory poses;
    navspace::Points points;
    for (size_t j = k; j < std::min(world.trajectory.size(), k + kStep); ++j) {
      poses.push_back(world.trajectory[j]);
      points.insert(points.end(), arriving[j].begin(), arriving[j].end());
    }
    const auto update = builder.Add(poses, points);
    ++steps;
    created += static_cast<int>(update.new_regions.size());
    changed += static_cast<int>(update.changed_regions.size());
    reused += update.reused;
  }
  const navspace::BuildReport& r = builder.report();
  std::printf(
      "incremental_mapping: %d steps, %d regions (%d created, %d recomputed, %d reused), "
      "%d violations\n",
      steps, r.regions, created, changed, reused, r.certificate_violations);
  return r.regions > 0 && r.certificate_violations == 0 ? 0 : 1;
}
