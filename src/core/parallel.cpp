#include "core/parallel_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace navspace::internal {

int ResolveThreads(int requested) {
  // The cores the process may run on (its affinity mask: `taskset`, a container's CPU set), as
  // TBB counts them; std::thread::hardware_concurrency counts the machine's.
  return requested > 0 ? requested : std::max(1, tbb::info::default_concurrency());
}

int ThreadsRun(int requested) {
  // An arena wider than the cores gets no more threads: TBB keeps its workers to the cores and
  // said so on the terminal ("TBB Warning: The number of workers is currently limited to 1").
  return std::min(ResolveThreads(requested), ResolveThreads(0));
}

#if defined(__SANITIZE_THREAD__)
#define NAVSPACE_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define NAVSPACE_TSAN 1
#endif
#endif

namespace {

// The arena kept for a thread count, and whether a call is in it.
struct KeptArena {
  explicit KeptArena(int threads) : arena(threads) {}
  tbb::task_arena arena;
  std::atomic<bool> in_use{false};
};

KeptArena* KeptArenaOf(int num_threads) {
  // Never freed, the lock neither: no order of destruction at exit (TBB's own teardown).
  static auto* mutex = new std::mutex();
  static auto* kept = new std::map<int, KeptArena*>();
  const std::lock_guard<std::mutex> lock(*mutex);
  KeptArena*& slot = (*kept)[num_threads];
  if (slot == nullptr) slot = new KeptArena(num_threads);
  return slot;
}

}  // namespace

bool KeptArenaInUse(int num_threads) { return KeptArenaOf(ThreadsRun(num_threads))->in_use.load(); }

int ArenaConcurrency() {
#ifdef NAVSPACE_TSAN
  return 0;
#else
  return tbb::this_task_arena::max_concurrency();
#endif
}

void WarmUpThreads(int num_threads) {
#ifndef NAVSPACE_TSAN
  num_threads = ThreadsRun(num_threads);
  tbb::task_arena& arena = KeptArenaOf(num_threads)->arena;
  arena.initialize();
  // The workers start for a task. Not in an arena of one thread (which is also what a process
  // allowed one core gets): a task there would bring the arena a worker of its own (TBB's
  // "mandatory concurrency"), and its loops would run on more threads than they otherwise would.
  if (num_threads > 1) arena.enqueue([] {});
#else
  (void)num_threads;
#endif
}

void ParallelFor(size_t n, int num_threads, const std::function<void(size_t)>& body) {
  num_threads = ResolveThreads(num_threads);
#ifdef NAVSPACE_TSAN
  const size_t workers = std::min<size_t>(static_cast<size_t>(num_threads), n);
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(workers);
  threads.reserve(workers);
  for (size_t w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      try {
        for (size_t i = w * n / workers; i < (w + 1) * n / workers; ++i) body(i);
      } catch (...) {
        errors[w] = std::current_exception();  // thrown on to the caller, as TBB does
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return;
#endif
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const auto& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) body(i);
    });
  };
  // An arena per thread count, kept: making one costs 25 to 70 us (a live update calls this a few
  // dozen times), entering a kept one under 3. A call that finds it in use (another thread's
  // call, or one nested in it) makes its own, as every call did before, so concurrent callers
  // never share their threads. No wider than the cores (ThreadsRun).
  num_threads = ThreadsRun(num_threads);
  KeptArena* k = KeptArenaOf(num_threads);
  bool expected = false;
  if (k->in_use.compare_exchange_strong(expected, true)) {
    struct Release {
      std::atomic<bool>* flag;
      ~Release() { flag->store(false); }
    } release{&k->in_use};
    k->arena.execute(run);
    return;
  }
  tbb::task_arena arena(num_threads);
  arena.execute(run);
}

}  // namespace navspace::internal
