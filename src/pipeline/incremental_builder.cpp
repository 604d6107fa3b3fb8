#include "navspace/pipeline/incremental_builder.h"

#include "core/clock_internal.h"
#include "navspace/carving/observed_free.h"
#include "navspace/core/error.h"
#include "pipeline/pipeline_internal.h"

namespace navspace {

struct IncrementalBuilder::Impl {
  // As given, then as fixed at the first build, with the floor and ceiling planes of the last
  // build to hold in the next.
  BuildOptions options;
  // Those of the last build: with the up it held, if it held one, and the heights passed to it.
  BuildOptions last;
  int warmup = IncrementalBuilder::kDefaultWarmupKeyframes;
  bool built = false;
  MapPoints input;
  Trajectory trajectory;
  FreeSpaceMap map;
  BuildReport report;
  internal::PipelineState state;
};

IncrementalBuilder::IncrementalBuilder(BuildOptions options, int warmup_keyframes)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  if (warmup_keyframes < 1 || warmup_keyframes > 1000000) {
    throw OptionError("warmup_keyframes", std::to_string(warmup_keyframes), "in [1, 1e6]");
  }
  // Every length given: nothing to fix from the data, the first keyframe builds.
  impl_->warmup = LengthsFromData(options).empty() ? 1 : warmup_keyframes;
  impl_->last = options;
  impl_->options = std::move(options);
}

IncrementalBuilder::~IncrementalBuilder() = default;
IncrementalBuilder::IncrementalBuilder(IncrementalBuilder&&) noexcept = default;
IncrementalBuilder& IncrementalBuilder::operator=(IncrementalBuilder&&) noexcept = default;

const FreeSpaceMap& IncrementalBuilder::map() const { return impl_->map; }
const BuildReport& IncrementalBuilder::report() const { return impl_->report; }
const BuildOptions& IncrementalBuilder::options() const { return impl_->last; }
bool IncrementalBuilder::built() const { return impl_->built; }
const Points& IncrementalBuilder::points() const { return impl_->input.points; }
const std::vector<Observation>& IncrementalBuilder::observations() const {
  return impl_->input.observations;
}
const Trajectory& IncrementalBuilder::trajectory() const { return impl_->trajectory; }

IncrementalBuilder::Update IncrementalBuilder::Add(
    const Trajectory& new_poses, const Points& new_points,
    const std::vector<Observation>& new_observations) {
  const auto t0 = internal::Clock::now();
  Impl& m = *impl_;
  internal::CheckInputs(new_points, new_poses, "new map point", "new pose");
  MapPoints input = m.input;
  input.points.insert(input.points.end(), new_points.begin(), new_points.end());
  input.observations.insert(input.observations.end(), new_observations.begin(),
                            new_observations.end());
  Trajectory trajectory = m.trajectory;
  trajectory.insert(trajectory.end(), new_poses.begin(), new_poses.end());
  if (trajectory.empty()) throw InputError("no poses yet: add keyframes with their points");
  CheckObservations(input, trajectory.size());

  Update update;
  if (!m.built && static_cast<int>(trajectory.size()) < m.warmup) {
    // Gathering the first keyframes: the auto lengths are fixed from them once there are enough.
    m.input = std::move(input);
    m.trajectory = std::move(trajectory);
    update.time_s = internal::Seconds(t0);
    return update;
  }
  if (input.points.empty()) throw InputError("no map points yet");

  BuildReport report;
  internal::PipelineState state;
  state.trace = true;
  std::vector<char> recomputed;
  FreeSpaceMap map = internal::RunPipeline(
      input, trajectory, m.options, m.built ? &m.state : nullptr, &state, &recomputed, &report);
  BuildOptions options = m.options;
  if (!m.built) {
    // Fix every auto length the first build took from the data. The body frame stays as given:
    // resolved again on every build, as the batch build resolves it from the whole trajectory
    // (a hand-held camera's first keyframes can look like a robot's travel, and a wrong frame
    // turns up upside down).
    options = report.options;
    options.num_threads = m.options.num_threads;
    options.body_frame = m.options.body_frame;
  }

  // Region ids of the seeds that changed.
  update.built = true;
  update.replayed = report.regions_replayed;
  update.structure_changed = m.built && !internal::SameHeights(m.state.vertical, state.vertical);
  int id = 0;
  for (size_t s = 0; s < state.outcomes.size(); ++s) {
    if (state.outcomes[s].status == RegionStatus::kSeedBlocked) continue;
    if (!m.built || s >= m.state.problems.size()) {
      update.new_regions.push_back(id);
    } else if (recomputed[s]) {
      update.changed_regions.push_back(id);
    } else {
      ++update.reused;
    }
    ++id;
  }
  // The floor and ceiling planes this build found, held by the next while their fit stays near
  // them (VerticalOptions::held_floor_height), where no height is given.
  if (report.unknown == UnknownPolicy::kOccupied) {
    const VerticalEstimate& v = report.vertical;
    options.vertical.held_floor_height.reset();
    options.vertical.held_ceiling_height.reset();
    if (!options.vertical.floor_height && v.floor_from_points) {
      options.vertical.held_floor_height = v.floor_height;
    }
    if (!options.vertical.ceiling_height && v.ceiling_from_points) {
      options.vertical.held_ceiling_height = v.ceiling_height;
    }
  }
  // Commit only now: a throw above leaves the builder as it was.
  m.last = options;
  m.last.vertical.up = report.options.vertical.up;  // as given, or held from the build before
  // The heights this build held (none where its up moved), not those it passes on.
  m.last.vertical.held_floor_height = report.options.vertical.held_floor_height;
  m.last.vertical.held_ceiling_height = report.options.vertical.held_ceiling_height;
  m.input = std::move(input);
  m.trajectory = std::move(trajectory);
  m.map = std::move(map);
  m.report = std::move(report);
  m.state = std::move(state);
  m.options = std::move(options);
  m.built = true;
  update.time_s = internal::Seconds(t0);
  return update;
}

IncrementalBuilder::Update IncrementalBuilder::AddKeyframe(const Pose& pose,
                                                           const Points& new_points,
                                                           const std::vector<int>& seen_again) {
  const std::int32_t pose_index = static_cast<std::int32_t>(impl_->trajectory.size());
  const std::int32_t first = static_cast<std::int32_t>(impl_->input.points.size());
  std::vector<Observation> obs;
  obs.reserve(new_points.size() + seen_again.size());
  for (size_t i = 0; i < new_points.size(); ++i) {
    obs.push_back({pose_index, first + static_cast<std::int32_t>(i)});
  }
  for (const int p : seen_again) {
    if (p < 0 || p >= first) {
      throw InputError("keyframe " + std::to_string(pose_index) + " sees point " +
                       std::to_string(p) + " again, but only " + std::to_string(first) +
                       " points were added before it");
    }
    obs.push_back({pose_index, p});
  }
  return Add({pose}, new_points, obs);
}

}  // namespace navspace
