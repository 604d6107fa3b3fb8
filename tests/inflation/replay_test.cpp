// The replay of an inflation against new evidence (what lets a live map keep a region when
// points arrive in its box): where it says the region stands, inflating again on the changed
// inputs gives the same region to the bit, and its certificate as updated.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "inflation/iris_internal.h"
#include "random_draws.h"
#include "test_util.h"

namespace navspace::internal {
namespace {

Points RandomCloud(std::mt19937_64* rng, int n, double half, double keep_out) {
  std::uniform_real_distribution<double> u(-half, half);
  Points pts;
  while (static_cast<int>(pts.size()) < n) {
    const Vec3 p = test::Draw3(u, *rng);
    if (p.norm() > keep_out) pts.push_back(p);
  }
  return pts;
}

Segments RandomWalls(std::mt19937_64* rng, int n, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  Segments walls;
  for (int i = 0; i < n; ++i) {
    const double x = u(*rng), y = u(*rng);
    if (std::hypot(x, y) < 0.4) continue;
    walls.push_back({Vec3(x, y, -half), Vec3(x, y, half)});
  }
  return walls;
}

// The k nearest of `all` to the origin, by distance (then index).
Points Nearest(const Points& all, size_t k) {
  std::vector<int> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return all[a].squaredNorm() < all[b].squaredNorm(); });
  order.resize(std::min(k, order.size()));
  std::sort(order.begin(), order.end());  // by index, as a seed's problem holds them
  Points out;
  for (int i : order) out.push_back(all[i]);
  return out;
}

void ExpectSameResult(const InflationResult& a, const InflationResult& b) {
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.polytope.A(), b.polytope.A());
  EXPECT_EQ(a.polytope.b(), b.polytope.b());
  EXPECT_EQ(a.ellipsoid.C, b.ellipsoid.C);
  EXPECT_EQ(a.ellipsoid.d, b.ellipsoid.d);
  EXPECT_EQ(a.repair_faces, b.repair_faces);
  EXPECT_EQ(a.contains_next_seed, b.contains_next_seed);
}

struct Tally {
  int held = 0, refused = 0, changed = 0;
};

// One trial: a region among random points (and walls) from their k nearest (few: the repair
// passes then take what the rounds missed), then new points (and walls) and,
// where `remove`, some obstacles no face was made for taken away; the replay's verdict against
// inflating the changed inputs afresh.
void Trial(std::mt19937_64* rng, bool walls, bool next, bool remove, double spread, size_t k,
           Tally* tally) {
  const double h = 2.0;
  const Polytope box = Polytope::Box(Vec3::Constant(-h), Vec3::Constant(h));
  Points all = RandomCloud(rng, 300, h * 1.05, 0.25);
  Segments segments = walls ? RandomWalls(rng, 6, h) : Segments();
  InflationOptions options;
  options.margin = 0.01;
  const Vec3 next_seed(0.15, 0.05, 0.0);
  const Vec3* next_ptr = next ? &next_seed : nullptr;
  const Points near = Nearest(all, k);
  InflationTrace trace;
  const InflationResult before =
      InflateRegionTraced(Vec3::Zero(), next_ptr, box, near, all, segments, options, &trace);
  if (before.status == RegionStatus::kSeedBlocked) return;

  // The change: points anywhere within `spread` of the seed, a wall now and then.
  std::uniform_int_distribution<int> how_many(1, 12);
  // Close to the seed some land on it or on the kept segment (the seed then blocked, or the
  // segment lost: never replayed away).
  const Points fresh = RandomCloud(rng, how_many(*rng), spread, spread < 1.0 ? 0.0 : 0.25);
  InflationChange change;
  Points all_after = all;
  for (const Vec3& p : fresh) all_after.push_back(p);
  Segments segments_after = segments;
  if (walls && std::uniform_int_distribution<int>(0, 2)(*rng) == 0) {
    const Segments wall = RandomWalls(rng, 1, spread);
    for (const Segment& g : wall) {
      segments_after.push_back(g);
      change.added_segments.push_back(g);
    }
  }
  if (remove) {
    // Points no face was made for (neither a round's nor a repair's), anywhere in the cloud.
    std::vector<char> generator(all.size(), 0);
    for (const auto& pass : trace.repairs) {
      for (const auto& f : pass.faces) {
        if (static_cast<size_t>(f.obstacle) < all.size()) generator[f.obstacle] = 1;
      }
    }
    for (const auto& round : trace.rounds) {
      for (const auto& f : round.faces) {
        if (static_cast<size_t>(f.obstacle) >= near.size()) continue;
        for (size_t i = 0; i < all.size(); ++i) {
          if (all[i] == near[f.obstacle]) generator[i] = 1;
        }
      }
    }
    Points kept;
    for (size_t i = 0; i < all_after.size(); ++i) {
      if (i < all.size() && !generator[i] && std::uniform_int_distribution<int>(0, 9)(*rng) == 0) {
        change.removed_certified_points.push_back(all_after[i]);
      } else {
        kept.push_back(all_after[i]);
      }
    }
    all_after = kept;
    // And a wall no face was made for.
    std::vector<char> wall_generator(segments.size(), 0);
    for (const auto& round : trace.rounds) {
      for (const auto& f : round.faces) {
        if (static_cast<size_t>(f.obstacle) >= near.size())
          wall_generator[f.obstacle - near.size()] = 1;
      }
    }
    for (const auto& pass : trace.repairs) {
      for (const auto& f : pass.faces) {
        if (static_cast<size_t>(f.obstacle) >= all.size())
          wall_generator[f.obstacle - all.size()] = 1;
      }
    }
    for (size_t j = 0; j < segments.size(); ++j) {
      if (!wall_generator[j]) {
        segments_after.erase(segments_after.begin() + static_cast<std::ptrdiff_t>(j));
        change.removed_segments = true;
        break;
      }
    }
  }
  const Points near_after = Nearest(all_after, k);
  // Who joined the k nearest, and whether a face's obstacle left them (then no replay).
  for (const Vec3& p : near_after) {
    if (std::find(near.begin(), near.end(), p) == near.end()) change.added_obstacles.push_back(p);
  }
  for (const auto& round : trace.rounds) {
    for (const auto& f : round.faces) {
      if (static_cast<size_t>(f.obstacle) < near.size() &&
          std::find(near_after.begin(), near_after.end(), near[f.obstacle]) == near_after.end()) {
        return;  // the caller refuses this before asking
      }
    }
  }
  change.added_certified = fresh;  // none of them is removed
  change.points_checked = static_cast<int>(all_after.size());
  change.segments_checked = static_cast<int>(segments_after.size());
  change.min_clearance = [&]() {
    double m = std::numeric_limits<double>::infinity();
    for (const Vec3& p : all_after) m = std::min(m, before.polytope.SignedViolation(p));
    return m;
  };

  Certificate certificate;
  const bool held =
      ReplayHolds(trace, before, Vec3::Zero(), next_ptr, box, change, options, &certificate);
  const InflationResult after =
      InflateRegion(Vec3::Zero(), next_ptr, box, near_after, all_after, segments_after, options);
  const bool same = after.status == before.status && after.polytope.A() == before.polytope.A() &&
                    after.polytope.b() == before.polytope.b();
  if (held) {
    ++tally->held;
    ExpectSameResult(after, before);
    EXPECT_EQ(certificate.points_checked, after.certificate.points_checked);
    EXPECT_EQ(certificate.segments_checked, after.certificate.segments_checked);
    EXPECT_EQ(certificate.violations, after.certificate.violations);
    EXPECT_EQ(certificate.min_point_clearance, after.certificate.min_point_clearance);
  } else {
    ++tally->refused;
    tally->changed += !same;
  }
}

// Property: wherever the replay says the region stands, inflating again gives it bit for bit,
// with the certificate it computed; and it says so for most changes far from the region, so a
// live map gains from it.
TEST(InflationReplay, WhereItHoldsInflatingAgainGivesTheSameRegion) {
  std::mt19937_64 rng(11);
  for (const bool walls : {false, true}) {
    for (const bool next : {false, true}) {
      for (const bool remove : {false, true}) {
        Tally anywhere, close;
        for (int t = 0; t < 40; ++t) {
          SCOPED_TRACE(::testing::Message() << "walls " << walls << " next " << next << " remove "
                                            << remove << " trial " << t);
          for (const size_t k : {60, 12}) {
            Trial(&rng, walls, next, remove, 2.1, k, &anywhere);
            Trial(&rng, walls, next, remove, 0.6, k, &close);
          }
        }
        SCOPED_TRACE(::testing::Message()
                     << "walls " << walls << " next " << next << " remove " << remove);
        // Points anywhere in the box: many land behind faces.
        EXPECT_GT(anywhere.held, 10);
        // Points near the seed: most would change the region, and the replay says so.
        EXPECT_GT(close.refused, close.held);
        // A refusal is right more often than not: the region would have changed.
        EXPECT_GT(anywhere.changed + close.changed, (anywhere.refused + close.refused) / 2);
      }
    }
  }
}

// A point inside the region, or one that blocks the seed, is never replayed away; a point far
// behind a face is.
TEST(InflationReplay, RefusesPointsInsideAndKeepsPointsBehindFaces) {
  const Polytope box = Polytope::Box(Vec3::Constant(-1), Vec3::Constant(1));
  const Points pts = {Vec3(0.5, 0, 0),  Vec3(-0.5, 0, 0), Vec3(0, 0.5, 0),
                      Vec3(0, -0.5, 0), Vec3(0, 0, 0.5),  Vec3(0, 0, -0.5)};
  InflationOptions options;
  InflationTrace trace;
  const InflationResult r =
      InflateRegionTraced(Vec3::Zero(), nullptr, box, pts, pts, Segments(), options, &trace);
  ASSERT_NE(r.status, RegionStatus::kSeedBlocked);
  ASSERT_FALSE(trace.rounds.empty());
  auto verdict = [&](const Vec3& p) {
    InflationChange c;
    c.added_obstacles = {p};
    c.added_certified = {p};
    c.points_checked = 7;
    Certificate certificate;
    return ReplayHolds(trace, r, Vec3::Zero(), nullptr, box, c, options, &certificate);
  };
  EXPECT_FALSE(verdict(Vec3(0.05, 0.05, 0.0)));  // inside
  EXPECT_FALSE(verdict(Vec3(1e-9, 0.0, 0.0)));   // on the seed
  EXPECT_TRUE(verdict(Vec3(0.9, 0.05, 0.02)));   // behind the face at x = 0.5
  // An incomplete trace (a blocked seed, or none recorded) is never replayed.
  InflationChange none;
  Certificate certificate;
  EXPECT_FALSE(
      ReplayHolds(InflationTrace(), r, Vec3::Zero(), nullptr, box, none, options, &certificate));
}

}  // namespace
}  // namespace navspace::internal
