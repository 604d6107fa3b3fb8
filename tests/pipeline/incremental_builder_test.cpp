#include "navspace/pipeline/incremental_builder.h"

#include <gtest/gtest.h>

#include <map>

#include "navspace/core/error.h"
#include "navspace/world/synthetic_world.h"
#include "navspace/io/trajectory_reader.h"
#include "navspace/io/map_reader.h"
#include "corridor_scene.h"
#include "incremental_options.h"
#include "test_util.h"

namespace navspace {
namespace {

BuildOptions ExplicitOptions() { return test::SquareLoopIncrementalOptions(); }

void ExpectSameMaps(const FreeSpaceMap& a, const FreeSpaceMap& b) {
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_EQ(a.regions[i].seed, b.regions[i].seed) << i;
    EXPECT_EQ(a.regions[i].polytope.A(), b.regions[i].polytope.A()) << i;
    EXPECT_EQ(a.regions[i].polytope.b(), b.regions[i].polytope.b()) << i;
    EXPECT_EQ(a.regions[i].ellipsoid.C, b.regions[i].ellipsoid.C) << i;
    EXPECT_EQ(a.regions[i].ellipsoid.d, b.regions[i].ellipsoid.d) << i;
    const Certificate& x = a.regions[i].certificate;
    const Certificate& y = b.regions[i].certificate;
    EXPECT_EQ(x.points_checked, y.points_checked) << i;
    EXPECT_EQ(x.segments_checked, y.segments_checked) << i;
    EXPECT_EQ(x.violations, y.violations) << i;
    EXPECT_EQ(x.min_point_clearance, y.min_point_clearance) << i;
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
  int reused_total = 0, replayed_total = 0;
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
    replayed_total += up.replayed;
    const FreeSpaceMap batch = BuildFreeSpace(all, traj, o);
    SCOPED_TRACE("after pose " + std::to_string(start + poses.size()));
    ExpectSameMaps(inc.map(), batch);
    EXPECT_EQ(inc.report().certificate_violations, 0);
  }
  // Later chunks reuse earlier regions instead of recomputing everything, some of them with new
  // points in their box (replayed).
  EXPECT_GT(reused_total, 0);
  EXPECT_GT(replayed_total, 0);
}

// A straight corridor without orientations: up comes from the map's dominant plane, whose
// tolerance is the fixed plane_tolerance (the live map measures the spread, which would set it,
// only at its first build). Equal to the batch build with the fixed options after every chunk.
TEST(IncrementalBuilder, DominantPlaneUpEqualsBatch) {
  const test::CorridorScene s = test::MakeCorridor(9, 3000, 10.0);
  Trajectory traj = s.trajectory;
  for (Pose& p : traj) p.orientation = Eigen::Quaterniond::Identity();
  IncrementalBuilder inc(BuildOptions{}, 20);
  Points all;
  Trajectory so_far;
  std::vector<char> added(s.points.size(), 0);
  int built = 0;
  for (size_t start = 0; start < traj.size(); start += 20) {
    const size_t end = std::min(traj.size(), start + 20);
    const Trajectory poses(traj.begin() + start, traj.begin() + end);
    Points pts;
    for (size_t i = 0; i < s.points.size(); ++i) {
      if (!added[i] && s.points[i].x() <= traj[end - 1].position.x() + 2.0) {
        added[i] = 1;
        pts.push_back(s.points[i]);
      }
    }
    const IncrementalBuilder::Update u = inc.Add(poses, pts);
    all.insert(all.end(), pts.begin(), pts.end());
    so_far.insert(so_far.end(), poses.begin(), poses.end());
    if (!u.built) continue;
    ++built;
    SCOPED_TRACE("after pose " + std::to_string(end));
    EXPECT_EQ(inc.report().vertical.up_source.rfind("dominant plane", 0), 0u)
        << inc.report().vertical.up_source;
    ExpectSameMaps(inc.map(), BuildFreeSpace(all, so_far, inc.options()));
  }
  EXPECT_GE(built, 3);
}

// Defaults work: the first keyframes are buffered, then the auto lengths are fixed from them
// (the body frame is detected on every build); keyframes come with which points they saw
// (observations passed through, new points and points seen again); the result equals the batch
// build with the fixed options.
TEST(IncrementalBuilder, FixesAutoLengthsAtTheFirstBuildAndPassesObservations) {
  const SyntheticWorld w = MakeBuiltInWorld("square_loop", 2);
  // Per pose: the points it observed first, and the earlier points it observed again.
  const size_t n = w.trajectory.size();
  std::vector<int> first(w.map.points.size(), -1);
  for (const Observation& ob : w.map.observations) {
    if (first[ob.point] < 0 || ob.pose < first[ob.point]) first[ob.point] = ob.pose;
  }
  std::vector<std::vector<int>> firsts(n), again(n);
  for (size_t i = 0; i < first.size(); ++i) firsts[std::max(0, first[i])].push_back(i);
  for (const Observation& ob : w.map.observations) {
    if (ob.pose != first[ob.point]) again[ob.pose].push_back(ob.point);
  }
  IncrementalBuilder inc;  // every length auto
  EXPECT_FALSE(LengthsFromData(inc.options()).empty());
  std::vector<int> new_id(w.map.points.size(), -1);  // a point's index in the builder
  int next = 0;
  MapPoints all;
  auto keyframe = [&](size_t k) {
    Points pts;
    for (int i : firsts[k]) {
      pts.push_back(w.map.points[i]);
      new_id[i] = next++;
    }
    std::vector<int> seen;
    for (int i : again[k]) {
      if (new_id[i] >= 0) seen.push_back(new_id[i]);
    }
    return inc.AddKeyframe(w.trajectory[k], pts, seen);
  };
  for (size_t k = 0; k + 1 < IncrementalBuilder::kDefaultWarmupKeyframes; ++k) {
    const IncrementalBuilder::Update u = keyframe(k);
    EXPECT_FALSE(u.built) << k;
    EXPECT_TRUE(inc.map().regions.empty());
  }
  const IncrementalBuilder::Update first_build =
      keyframe(IncrementalBuilder::kDefaultWarmupKeyframes - 1);
  ASSERT_TRUE(first_build.built);
  EXPECT_FALSE(first_build.new_regions.empty());
  // Fixed: no length is taken from the data any more. The body frame stays auto, detected on
  // every build from the whole trajectory as the batch build does.
  const BuildOptions fixed = inc.options();
  EXPECT_TRUE(LengthsFromData(fixed).empty());
  EXPECT_EQ(fixed.body_frame, BodyFrame::kAuto);
  EXPECT_EQ(inc.report().body_frame.frame, BodyFrame::kCamera);
  auto expect_batch = [&](const std::string& when) {
    SCOPED_TRACE(when);
    MapPoints input;
    input.points = inc.points();
    input.observations = inc.observations();
    // The lengths stay fixed; the up may be held from the build before (options() carries it).
    BuildOptions now = inc.options();
    EXPECT_EQ(now.seed_spacing, fixed.seed_spacing);
    EXPECT_EQ(now.box_half_extent, fixed.box_half_extent);
    ExpectSameMaps(inc.map(), BuildFreeSpace(input, inc.trajectory(), now));
    EXPECT_EQ(inc.report().certificate_violations, 0);
  };
  // Keyframe by keyframe for a while, then (to keep the test short) the rest in chunks of 40
  // through Add() with the observations renumbered to the builder's points.
  // Under the default options the up is held and the heights rounded, so a keyframe leaves far
  // regions as they were (every region was recomputed on every keyframe while up, floor and
  // ceiling moved a little with each).
  const size_t one_by_one = 30;
  int reused = 0;
  for (size_t k = IncrementalBuilder::kDefaultWarmupKeyframes; k < one_by_one; ++k) {
    const IncrementalBuilder::Update u = keyframe(k);
    EXPECT_TRUE(u.built);
    reused += u.reused;
  }
  EXPECT_GT(reused, 0);
  EXPECT_TRUE(inc.options().vertical.up.has_value());  // held from the build before
  expect_batch("after keyframe " + std::to_string(one_by_one - 1));
  for (size_t start = one_by_one; start < n; start += 40) {
    const size_t end = std::min(n, start + 40);
    Trajectory poses(w.trajectory.begin() + start, w.trajectory.begin() + end);
    Points pts;
    std::vector<Observation> obs;
    for (size_t k = start; k < end; ++k) {
      for (int i : firsts[k]) {
        pts.push_back(w.map.points[i]);
        new_id[i] = next++;
      }
    }
    for (size_t k = start; k < end; ++k) {
      for (int i : firsts[k]) obs.push_back({static_cast<std::int32_t>(k), new_id[i]});
      for (int i : again[k]) obs.push_back({static_cast<std::int32_t>(k), new_id[i]});
    }
    EXPECT_TRUE(inc.Add(poses, pts, obs).built);
  }
  expect_batch("after the last keyframe");
  EXPECT_EQ(inc.options().seed_spacing, fixed.seed_spacing);  // never changed after the first
  // Every observation of the world, renumbered, reached the builder.
  EXPECT_EQ(inc.observations().size(), w.map.observations.size());
  EXPECT_EQ(inc.points().size(), w.map.points.size());
  NAVSPACE_EXPECT_THROW_MESSAGE(inc.AddKeyframe(w.trajectory.back(), {}, {100000}), InputError,
                                "sees point 100000 again, but only");
}

// On a hand-held camera's map (ORB-SLAM2), whose up wanders and whose floor and ceiling fits
// waver, the live map equals the batch build with options() after every keyframe, through
// updates that hold up, floor and ceiling and updates that let them go; options() carries held
// heights only with a held (or given) up.
TEST(IncrementalBuilder, HoldsAWanderingStructureAndStillEqualsBatch) {
  NAVSPACE_REQUIRE_SHARED_DATA(dir);
  const std::string base = dir + "/orbslam2_mono_keyframes_mappoints/";
  const MapPoints map = ReadMapPoints(base + "MapPointsInKeyFrames.txt");
  const Trajectory trajectory = ReadTrajectory(base + "KeyFrameTrajectory.txt");
  std::vector<int> first(map.points.size(), -1);
  for (const Observation& ob : map.observations) {
    if (first[ob.point] < 0 || ob.pose < first[ob.point]) first[ob.point] = ob.pose;
  }
  IncrementalBuilder inc;
  std::vector<int> id(map.points.size(), -1);
  int next = 0, held = 0, let_go = 0, compared = 0;
  bool held_before = false;
  constexpr size_t kKeyframes = 100;  // the first 100 of 198: the up jumps, then wanders
  for (size_t k = 0; k < kKeyframes; ++k) {
    Points pts;
    for (size_t i = 0; i < map.points.size(); ++i) {
      if (first[i] == static_cast<int>(k)) {
        pts.push_back(map.points[i]);
        id[i] = next++;
      }
    }
    std::vector<int> seen;
    for (const Observation& ob : map.observations) {
      if (ob.pose == static_cast<std::int32_t>(k) && first[ob.point] != ob.pose) {
        seen.push_back(id[ob.point]);
      }
    }
    const IncrementalBuilder::Update u = inc.AddKeyframe(trajectory[k], pts, seen);
    if (!u.built) continue;
    const VerticalOptions& v = inc.options().vertical;
    const bool heights = v.held_floor_height || v.held_ceiling_height;
    if (heights) {
      EXPECT_TRUE(v.up.has_value()) << "keyframe " << k << ": held heights need a held up";
      ++held;
    }
    if (held_before && !v.up) ++let_go;  // heights were passed in, the up moved: fitted afresh
    held_before =
        inc.report().vertical.floor_from_points || inc.report().vertical.ceiling_from_points;
    MapPoints input;
    input.points = inc.points();
    input.observations = inc.observations();
    SCOPED_TRACE("keyframe " + std::to_string(k));
    ExpectSameMaps(inc.map(), BuildFreeSpace(input, inc.trajectory(), inc.options()));
    ++compared;
  }
  EXPECT_EQ(compared,
            static_cast<int>(kKeyframes) - IncrementalBuilder::kDefaultWarmupKeyframes + 1);
  EXPECT_GT(held, 5) << held;
  EXPECT_GT(let_go, 0) << let_go;
}

TEST(IncrementalBuilder, KeepsStateOnError) {
  NAVSPACE_EXPECT_THROW_MESSAGE(IncrementalBuilder(BuildOptions(), 0), OptionError,
                                "warmup_keyframes");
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
