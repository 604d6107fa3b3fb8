#include "io/path_order_internal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include "random_draws.h"

namespace navspace::internal {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool IsPermutation(const std::vector<int>& order, int n) {
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> identity(n);
  std::iota(identity.begin(), identity.end(), 0);
  return sorted == identity;
}

// Shuffles `truth` (points in driving order), orders them, and checks the recovered sequence is
// the driving order or its reverse.
void ExpectRecovered(const Points& truth, unsigned seed) {
  const int n = static_cast<int>(truth.size());
  std::vector<int> shuffle(n);
  std::iota(shuffle.begin(), shuffle.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(shuffle.begin(), shuffle.end(), rng);
  Points shuffled(n);
  for (int i = 0; i < n; ++i) shuffled[i] = truth[shuffle[i]];

  const std::vector<int> order = OrderAlongPath(shuffled);
  ASSERT_TRUE(IsPermutation(order, n));
  EXPECT_LT(order.front(), order.back());
  std::vector<int> recovered(n);  // driving index of the k-th ordered point
  for (int k = 0; k < n; ++k) recovered[k] = shuffle[order[k]];
  std::vector<int> forward(n);
  std::iota(forward.begin(), forward.end(), 0);
  std::vector<int> backward(forward.rbegin(), forward.rend());
  EXPECT_TRUE(recovered == forward || recovered == backward)
      << "ordered path length " << PathLength(shuffled, order) << " vs. true "
      << PathLength(truth, forward);
}

TEST(OrderAlongPath, SmallInputs) {
  EXPECT_TRUE(OrderAlongPath({}).empty());
  EXPECT_EQ(OrderAlongPath({Vec3(1, 2, 3)}), std::vector<int>({0}));
  EXPECT_EQ(OrderAlongPath({Vec3(5, 0, 0), Vec3(0, 0, 0)}), std::vector<int>({0, 1}));
  // Coincident centres (a multi-camera rig at one place): any permutation, but a valid one.
  const std::vector<int> same = OrderAlongPath(Points(6, Vec3(1, 1, 1)));
  EXPECT_TRUE(IsPermutation(same, 6));
}

TEST(OrderAlongPath, NoisyStraightStreet) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  Points truth;
  for (int i = 0; i < 60; ++i) {
    const Vec3 r = test::Draw3(noise, rng);
    truth.emplace_back(0.3 * r.x(), 0.1 * i + r.y(), 0.5 + r.z());
  }
  ExpectRecovered(truth, 11);
}

// A U-turn: the two legs are 2 apart, so a sort along the principal axis would interleave them.
//
//   0 1 2 3 ... 19
//                 )   <- half circle
//   39 38 ... 20
TEST(OrderAlongPath, UTurnDefeatsPrincipalAxisSort) {
  Points truth;
  for (int i = 0; i < 20; ++i) truth.emplace_back(0.5 * i, 0, 0);
  for (int i = 1; i < 6; ++i) {
    const double a = kPi * i / 6;
    truth.emplace_back(9.5 + std::sin(a), 1 - std::cos(a), 0);
  }
  for (int i = 0; i < 20; ++i) truth.emplace_back(9.5 - 0.5 * i, 2, 0);
  ExpectRecovered(truth, 5);
}

TEST(OrderAlongPath, OpenLoopOf300Degrees) {
  Points truth;
  for (int i = 0; i < 100; ++i) {
    const double a = (300.0 / 180.0) * kPi * i / 99;
    truth.emplace_back(10 * std::cos(a), 10 * std::sin(a), 0.01 * i);
  }
  ExpectRecovered(truth, 17);
}

TEST(OrderAlongPath, DeterministicAndNotLongerThanEitherCandidateWouldBe) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  Points pts;
  for (int i = 0; i < 80; ++i) pts.push_back(test::Draw3(u, rng));
  const std::vector<int> a = OrderAlongPath(pts);
  EXPECT_EQ(a, OrderAlongPath(pts));
  ASSERT_TRUE(IsPermutation(a, 80));
  // A cloud, not a path: the answer is at least no worse than sorting by x, a naive reference.
  std::vector<int> by_x(80);
  std::iota(by_x.begin(), by_x.end(), 0);
  std::sort(by_x.begin(), by_x.end(), [&](int i, int j) { return pts[i].x() < pts[j].x(); });
  EXPECT_LT(PathLength(pts, a), PathLength(pts, by_x));
}

}  // namespace
}  // namespace navspace::internal
