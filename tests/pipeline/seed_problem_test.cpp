// The seeds' selection of their k nearest: the k-th smallest distance by buckets of high bits is
// nth_element's, and the count below it right, whatever the spread of the values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "pipeline/pipeline_internal.h"

namespace navspace::internal {
namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

void ExpectAsNthElement(const std::vector<std::uint64_t>& values, const char* what) {
  std::vector<std::uint64_t> scratch;
  for (size_t k = 0; k < values.size(); k += std::max<size_t>(1, values.size() / 37)) {
    std::vector<std::uint64_t> sorted = values;
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    size_t below = 0;
    EXPECT_EQ(KthSmallest(values, k, &scratch, &below), sorted[k]) << what << ", k = " << k;
    EXPECT_EQ(below,
              static_cast<size_t>(std::count_if(values.begin(), values.end(),
                                                [&](std::uint64_t x) { return x < sorted[k]; })))
        << what << ", k = " << k;
  }
  std::vector<std::uint64_t> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  size_t below = 0;
  EXPECT_EQ(KthSmallest(values, values.size() - 1, &scratch, &below), sorted.back()) << what;
  EXPECT_EQ(KthSmallest(values, 0, &scratch, &below), sorted.front()) << what;
  EXPECT_EQ(below, 0u) << what;
}

TEST(SeedSelection, KthSmallestIsNthElementsOnEverySpread) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::uint64_t> uniform, spread, clusters, ties, bits;
  for (int i = 0; i < 8000; ++i) {
    uniform.push_back(Bits(u(rng)));                              // one exponent range
    spread.push_back(Bits(std::pow(10.0, -300 + 600 * u(rng))));  // every exponent
    clusters.push_back(Bits(i % 2 ? 1e-6 * (1 + u(rng)) : 1e6 * (1 + u(rng))));
    ties.push_back(Bits(i % 3 == 0 ? 0.25 : 4.0));
    bits.push_back(rng());  // the full 64-bit range
  }
  ExpectAsNthElement(uniform, "uniform");
  ExpectAsNthElement(spread, "1e-300 to 1e300");
  ExpectAsNthElement(clusters, "two clusters");
  ExpectAsNthElement(ties, "two values");
  ExpectAsNthElement(bits, "any 64 bits");
  ExpectAsNthElement(std::vector<std::uint64_t>(100, Bits(2.0)), "all equal");
  ExpectAsNthElement({Bits(3.0)}, "one value");
  ExpectAsNthElement({Bits(0.0), Bits(1e-320)}, "zero and a denormal");
}

// A live map holds its up within twice the median of its estimate's recent steps, from 0.25
// degrees (a steady plane of motion) to 2 (an estimate that jumps).
TEST(HeldUp, WithinTheEstimatesOwnWander) {
  EXPECT_EQ(internal::HeldUpDegrees({}), 0.25);
  EXPECT_EQ(internal::HeldUpDegrees({0.001, 0.002, 0.0005}), 0.25);
  EXPECT_EQ(internal::HeldUpDegrees({0.6, 0.1, 0.6, 1.9, 0.7}), 1.2);
  EXPECT_EQ(internal::HeldUpDegrees({0.1, 0.6}), 0.25);  // the lower median
  EXPECT_EQ(internal::HeldUpDegrees({1.5, 1.9, 1.2}), 2.0);
}

// A live map's scale: the poses' nearest distances brought up to date as points and poses
// arrive give the scale a fresh estimate gives, to the bit (fewer than 10 points at first, a
// jump in the number of points that makes it search afresh, and more than 256 poses, where it
// samples them).
TEST(ScaleState, GrownEqualsAFreshEstimate) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  Points points;
  Trajectory trajectory;
  ScaleState state;
  int updates = 0;
  for (int step = 0; step < 320; ++step) {
    Pose pose;
    pose.position = Vec3(0.05 * step, std::sin(0.02 * step), 0.1 * g(rng));
    trajectory.push_back(pose);
    const int arriving = step == 150 ? 2000 : static_cast<int>(rng() % 12);
    for (int i = 0; i < arriving; ++i) {
      points.push_back(pose.position + Vec3(g(rng), g(rng), 0.3 * g(rng)));
    }
    if (points.empty()) continue;
    const MapScale live = EstimateScale(points, trajectory, 2, &state);
    const MapScale fresh = navspace::EstimateScale(points, trajectory);
    SCOPED_TRACE(::testing::Message()
                 << points.size() << " points, " << trajectory.size() << " poses");
    ASSERT_EQ(live.local, fresh.local);
    ASSERT_EQ(live.spread, fresh.spread);
    ASSERT_EQ(live.extent, fresh.extent);
    EXPECT_EQ(state.points, points.size());
    EXPECT_EQ(state.nearest.size(), trajectory.size());
    ++updates;
  }
  EXPECT_GT(updates, 300);
}

}  // namespace
}  // namespace navspace::internal
