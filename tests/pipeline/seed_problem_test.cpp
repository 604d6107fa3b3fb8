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

}  // namespace
}  // namespace navspace::internal
