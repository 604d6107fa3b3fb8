// ParallelFor keeps one task arena per thread count and makes a fresh one where that is busy:
// every index must run exactly once, on as many threads as asked, whether calls come one after
// another, from several threads at once, nested in one another, with other thread counts, or
// throw; and a throw must leave the kept arena free for the next call. Warming the arenas up
// (WarmUpThreads, on a thread of its own) must change none of it.
#include "core/parallel_internal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace navspace::internal {
namespace {

// The arena a body runs in has the thread count asked for, at most the cores (not checked under
// ThreadSanitizer, whose loops run on plain threads).
bool RightArena(int threads) {
  const int c = ArenaConcurrency();
  return c == 0 || c == std::min(ResolveThreads(threads), ThreadsRun(0));
}

// Runs ParallelFor over n indices and checks each ran once, in an arena of `threads`.
void ExpectEachOnce(size_t n, int threads) {
  std::vector<std::atomic<int>> runs(n);
  std::atomic<int> wrong_arena{0};
  ParallelFor(n, threads, [&](size_t i) {
    runs[i].fetch_add(1);
    wrong_arena += !RightArena(threads);
  });
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(runs[i].load(), 1) << "index " << i << " of " << n;
  EXPECT_EQ(wrong_arena.load(), 0) << n << " indices on " << threads << " threads";
  EXPECT_FALSE(KeptArenaInUse(threads)) << "the kept arena stayed taken after the call";
}

TEST(ParallelFor, EachIndexOnceOneCallAfterAnother) {
  for (int threads : {1, 2, 3, 0}) {
    for (size_t n : {0, 1, 2, 7, 1000}) ExpectEachOnce(n, threads);
  }
}

// More threads than cores: the work split as asked, run on the cores (TBB would give no more,
// and said so on the terminal).
TEST(ParallelFor, NoWiderThanTheCores) {
  const int cores = ThreadsRun(0);
  EXPECT_GE(cores, 1);
  EXPECT_EQ(ThreadsRun(1), 1);
  EXPECT_EQ(ThreadsRun(cores + 3), cores);
  EXPECT_EQ(ThreadsRun(1024), cores);
  ExpectEachOnce(1000, cores + 3);
}

TEST(ParallelFor, EachIndexOnceFromThreadsAtOnce) {
  // Callers on the same thread count at once: one enters the kept arena, the others their own,
  // each of two threads.
  std::vector<std::thread> callers;
  std::atomic<int> failures{0}, wrong_arena{0};
  for (int t = 0; t < 6; ++t) {
    callers.emplace_back([&, t] {
      for (int rep = 0; rep < 50; ++rep) {
        const size_t n = 100 + 37 * static_cast<size_t>(t);
        std::vector<std::atomic<int>> runs(n);
        ParallelFor(n, 2, [&](size_t i) {
          runs[i].fetch_add(1);
          wrong_arena += !RightArena(2);
        });
        for (size_t i = 0; i < n; ++i) failures += runs[i].load() != 1;
      }
    });
  }
  for (std::thread& c : callers) c.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(wrong_arena.load(), 0);
  EXPECT_FALSE(KeptArenaInUse(2));
}

TEST(ParallelFor, EachIndexOnceNested) {
  const size_t outer = 20, inner = 50;
  std::vector<std::atomic<int>> runs(outer * inner);
  std::atomic<int> wrong_arena{0};
  ParallelFor(outer, 2, [&](size_t i) {
    // The same thread count nested (the kept arena is busy), and another one.
    const int threads = i % 2 == 0 ? 2 : 3;
    ParallelFor(inner, threads, [&](size_t j) {
      runs[i * inner + j].fetch_add(1);
      wrong_arena += !RightArena(threads);
    });
    wrong_arena += !RightArena(2);  // back in the outer loop's arena
  });
  for (size_t k = 0; k < runs.size(); ++k) ASSERT_EQ(runs[k].load(), 1) << "index " << k;
  EXPECT_EQ(wrong_arena.load(), 0);
  EXPECT_FALSE(KeptArenaInUse(2));
  EXPECT_FALSE(KeptArenaInUse(3));
}

TEST(ParallelFor, AThrowReachesTheCallerAndFreesTheArena) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](size_t i) {
                             if (i == 42) throw std::runtime_error("index 42");
                           }),
               std::runtime_error);
  EXPECT_FALSE(KeptArenaInUse(2)) << "a throw left the kept arena taken";
  ExpectEachOnce(1000, 2);
}

TEST(ParallelFor, WarmUpBesideCallsChangesNothing) {
  // Warm-ups on other threads while loops run, on the loops' thread count and others, and
  // before any loop of a count: every index still runs once, in the right arena, and the kept
  // arenas are free afterwards.
  std::vector<std::thread> warmers;
  for (int threads : {0, 1, 2, 3, 5}) warmers.emplace_back([threads] { WarmUpThreads(threads); });
  for (int rep = 0; rep < 20; ++rep) ExpectEachOnce(500, rep % 2 == 0 ? 2 : 5);
  for (std::thread& w : warmers) w.join();
  WarmUpThreads(2);                                                  // again, with nothing running
  for (int threads : {0, 1, 2, 3, 5}) ExpectEachOnce(300, threads);  // checks the kept arena too
}

TEST(ParallelFor, WarmUpLeavesOneThreadLoopsOnOneThread) {
  // A task enqueued in an arena of one thread would bring it a worker (its concurrency 2 until
  // the task ran): the warm-up enqueues none there, so a one-thread loop right after it still
  // runs in an arena of one thread, on the calling thread (under ThreadSanitizer every loop
  // runs on threads of its own: only the arena is checked, which it skips).
  const std::thread::id caller = std::this_thread::get_id();
  for (int rep = 0; rep < 50; ++rep) {
    WarmUpThreads(1);
    std::atomic<int> elsewhere{0}, wrong_arena{0};
    std::atomic<bool> plain_threads{false};
    ParallelFor(200, 1, [&](size_t) {
      if (ArenaConcurrency() == 0) plain_threads = true;
      wrong_arena += !RightArena(1);
      elsewhere += std::this_thread::get_id() != caller;
    });
    ASSERT_EQ(wrong_arena.load(), 0) << "repetition " << rep;
    if (!plain_threads) ASSERT_EQ(elsewhere.load(), 0) << "repetition " << rep;
  }
}

}  // namespace
}  // namespace navspace::internal
