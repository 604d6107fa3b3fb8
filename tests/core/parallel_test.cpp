// ParallelFor keeps one task arena per thread count and makes a fresh one where that is busy:
// every index must run exactly once whether calls come one after another, from several threads at
// once, nested in one another, with other thread counts, or throw.
#include "core/parallel_internal.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace navspace::internal {
namespace {

// Runs ParallelFor over n indices and checks each ran once.
void ExpectEachOnce(size_t n, int threads) {
  std::vector<std::atomic<int>> runs(n);
  ParallelFor(n, threads, [&](size_t i) { runs[i].fetch_add(1); });
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(runs[i].load(), 1) << "index " << i << " of " << n;
}

TEST(ParallelFor, EachIndexOnceOneCallAfterAnother) {
  for (int threads : {1, 2, 3, 0}) {
    for (size_t n : {0, 1, 2, 7, 1000}) ExpectEachOnce(n, threads);
  }
}

TEST(ParallelFor, EachIndexOnceFromThreadsAtOnce) {
  // Callers on the same thread count at once: one enters the kept arena, the others their own.
  std::vector<std::thread> callers;
  std::atomic<int> failures{0};
  for (int t = 0; t < 6; ++t) {
    callers.emplace_back([&, t] {
      for (int rep = 0; rep < 50; ++rep) {
        const size_t n = 100 + 37 * static_cast<size_t>(t);
        std::vector<std::atomic<int>> runs(n);
        ParallelFor(n, 2, [&](size_t i) { runs[i].fetch_add(1); });
        for (size_t i = 0; i < n; ++i) failures += runs[i].load() != 1;
      }
    });
  }
  for (std::thread& c : callers) c.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(ParallelFor, EachIndexOnceNested) {
  const size_t outer = 20, inner = 50;
  std::vector<std::atomic<int>> runs(outer * inner);
  ParallelFor(outer, 2, [&](size_t i) {
    // The same thread count nested (the kept arena is busy), and another one.
    ParallelFor(inner, i % 2 == 0 ? 2 : 3, [&](size_t j) { runs[i * inner + j].fetch_add(1); });
  });
  for (size_t k = 0; k < runs.size(); ++k) ASSERT_EQ(runs[k].load(), 1) << "index " << k;
}

TEST(ParallelFor, AThrowLeavesTheArenaUsable) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](size_t i) {
                             if (i == 42) throw std::runtime_error("index 42");
                           }),
               std::runtime_error);
  ExpectEachOnce(1000, 2);
}

}  // namespace
}  // namespace navspace::internal
