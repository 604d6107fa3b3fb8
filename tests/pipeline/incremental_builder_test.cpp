#include "navspace/pipeline/incremental_builder.h"

#include <gtest/gtest.h>

#include <map>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "test_util.h"

namespace navspace {
namespace {

BuildOptions ExplicitOptions() {
  BuildOptions o;
  o.seed_spacing = 0.6;
  o.box_half_extent = 1.8;
  o.filters.trajectory_distance = 3.0;
  o.filters.swept_radius = 0.15;
  o.observed_free.cell_size = 0.15;
  // Up, floor and ceiling fixed: estimated afresh from each chunk they would move a little and
  // touch every region (still equal to the batch build, but nothing could be reused).
  o.vertical.up = Vec3::UnitZ();
  o.vertical.floor_height = 0.0;
  o.vertical.ceiling_height = 2.5;
  o.observed_free.max_range = 5.0;
  return o;
}

void ExpectSameMaps(const FreeSpaceMap& a, const FreeSpaceMap& b) {
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_EQ(a.regions[i].seed, b.regions[i].seed) << i;
    EXPECT_EQ(a.regions[i].polytope.A(), b.regions[i].polytope.A()) << i;
    EXPECT_EQ(a.regions[i].polytope.b(), b.regions[i].polytope.b()) << i;
    EXPECT_EQ(a.regions[i].ellipsoid.C, b.regions[i].ellipsoid.C) << i;
  }
  EXPECT_EQ(a.adjacency, b.adjacency);
  EXPECT_EQ(a.obstacles, b.obstacles);
}

// Keyframes arrive in chunks with the points they first observed; the result equals the batch
// build on everything so far, after every chunk.
TEST(IncrementalBuilder, EqualsBatchAfterEveryChunk) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 3);
  // First observer of each point.
  std::vector<int> first(w.map.points.size(), -1);
  for (const Observation& ob : w.map.observations) {
    if (first[ob.point] < 0 || ob.pose < first[ob.point]) first[ob.point] = ob.pose;
  }
  std::map<int, Points> by_pose;
  for (size_t i = 0; i < first.size(); ++i)
    by_pose[std::max(0, first[i])].push_back(w.map.points[i]);

  const BuildOptions o = ExplicitOptions();
  IncrementalBuilder inc(o);
  Points all;
  Trajectory traj;
  constexpr int kChunk = 40;
  int reused_total = 0;
  for (size_t start = 0; start < w.trajectory.size(); start += kChunk) {
    Trajectory poses(w.trajectory.begin() + start,
                     w.trajectory.begin() + std::min(w.trajectory.size(), start + kChunk));
    Points pts;
    for (size_t k = start; k < start + poses.size(); ++k) {
      const auto it = by_pose.find(static_cast<int>(k));
      if (it != by_pose.end()) pts.insert(pts.end(), it->second.begin(), it->second.end());
    }
    if (start == 0 && pts.size() < 50) continue;
    const IncrementalBuilder::Update up = inc.Add(poses, pts);
    all.insert(all.end(), pts.begin(), pts.end());
    traj.insert(traj.end(), poses.begin(), poses.end());
    reused_total += up.reused;
    const FreeSpaceMap batch = BuildFreeSpace(all, traj, o);
    SCOPED_TRACE("after pose " + std::to_string(start + poses.size()));
    ExpectSameMaps(inc.map(), batch);
    EXPECT_EQ(inc.report().certificate_violations, 0);
  }
  // Later chunks reuse earlier regions instead of recomputing everything.
  EXPECT_GT(reused_total, 0);
}

TEST(IncrementalBuilder, RejectsAutoLengthsAndKeepsStateOnError) {
  // Every length taken from the data is named, in one message.
  NAVSPACE_EXPECT_THROW_MESSAGE(
      IncrementalBuilder{BuildOptions()}, OptionError,
      "^seed_spacing, box_half_extent, filters.trajectory_distance, "
      "filters.swept_radius, vertical.plane_tolerance, .*observed_free.max_range = auto");
  BuildOptions no_range = ExplicitOptions();
  no_range.observed_free.max_range.reset();
  NAVSPACE_EXPECT_THROW_MESSAGE(IncrementalBuilder{no_range}, OptionError,
                                "^observed_free.max_range = auto");
  IncrementalBuilder inc(ExplicitOptions());
  NAVSPACE_EXPECT_THROW_MESSAGE(inc.Add({}, {Vec3(1, 2, 3)}), InputError, "no poses");
  Pose p;
  Trajectory one = {p};
  Points bad = {Vec3(1, 0, 0), Vec3(std::nan(""), 0, 0)};
  NAVSPACE_EXPECT_THROW_MESSAGE(inc.Add(one, bad), InputError, "point 1 is not finite");
  // The same input rules as the batch build: orientations must be rotations.
  Pose skewed;
  skewed.has_orientation = true;
  skewed.orientation = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0);
  NAVSPACE_EXPECT_THROW_MESSAGE(inc.Add({skewed}, {Vec3(1, 0, 0)}), InputError,
                                "new pose 0 has an orientation that is not a rotation");
  EXPECT_TRUE(inc.points().empty());
  EXPECT_TRUE(inc.map().regions.empty());
}

}  // namespace
}  // namespace navspace
