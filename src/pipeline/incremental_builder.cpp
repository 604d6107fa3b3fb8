#include "navspace/pipeline/incremental_builder.h"

#include "pipeline/pipeline_internal.h"
#include "navspace/core/error.h"

namespace navspace {

struct IncrementalBuilder::Impl {
  BuildOptions options;
  Points points;
  Trajectory trajectory;
  FreeSpaceMap map;
  BuildReport report;
  internal::PipelineState state;
};

IncrementalBuilder::IncrementalBuilder(BuildOptions options) : impl_(std::make_unique<Impl>()) {
  options.Validate();
  const std::vector<std::string> from_data = LengthsFromData(options);
  if (!from_data.empty()) {
    std::string names;
    for (const std::string& n : from_data) names += (names.empty() ? "" : ", ") + n;
    throw OptionError(
        names, "auto",
        "explicit lengths: these would be taken from the map's scale, and incremental "
        "results may not depend on data that has not arrived yet");
  }
  impl_->options = std::move(options);
}

IncrementalBuilder::~IncrementalBuilder() = default;
IncrementalBuilder::IncrementalBuilder(IncrementalBuilder&&) noexcept = default;
IncrementalBuilder& IncrementalBuilder::operator=(IncrementalBuilder&&) noexcept = default;

const FreeSpaceMap& IncrementalBuilder::map() const { return impl_->map; }
const BuildReport& IncrementalBuilder::report() const { return impl_->report; }
const Points& IncrementalBuilder::points() const { return impl_->points; }

IncrementalBuilder::Update IncrementalBuilder::Add(const Trajectory& new_poses,
                                                   const Points& new_points) {
  Impl& m = *impl_;
  const BuildOptions& o = m.options;
  internal::CheckInputs(new_points, new_poses, "new map point", "new pose");
  Points points = m.points;
  points.insert(points.end(), new_points.begin(), new_points.end());
  Trajectory trajectory = m.trajectory;
  trajectory.insert(trajectory.end(), new_poses.begin(), new_poses.end());
  if (trajectory.empty()) throw InputError("no poses yet: add keyframes with their points");
  if (points.empty()) throw InputError("no map points yet");

  BuildReport report;
  internal::PipelineState state;
  std::vector<char> recomputed;
  MapPoints input;
  input.points = points;
  FreeSpaceMap map =
      internal::RunPipeline(input, trajectory, o, &m.state, &state, &recomputed, &report);

  // Region ids of the seeds that changed.
  Update update;
  int id = 0;
  for (size_t s = 0; s < state.outcomes.size(); ++s) {
    if (state.outcomes[s].status == RegionStatus::kSeedBlocked) continue;
    if (s >= m.state.problems.size()) {
      update.new_regions.push_back(id);
    } else if (recomputed[s]) {
      update.changed_regions.push_back(id);
    } else {
      ++update.reused;
    }
    ++id;
  }
  // Commit only now: a throw above leaves the builder as it was.
  m.points = std::move(points);
  m.trajectory = std::move(trajectory);
  m.map = std::move(map);
  m.report = std::move(report);
  m.state = std::move(state);
  return update;
}

}  // namespace navspace
