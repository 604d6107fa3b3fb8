#include "core/parallel_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>
#include <vector>

namespace navspace::internal {

int ResolveThreads(int requested) {
  return requested > 0 ? requested
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

#if defined(__SANITIZE_THREAD__)
#define NAVSPACE_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define NAVSPACE_TSAN 1
#endif
#endif

void ParallelFor(size_t n, int num_threads, const std::function<void(size_t)>& body) {
  num_threads = ResolveThreads(num_threads);
#ifdef NAVSPACE_TSAN
  const size_t workers = std::min<size_t>(static_cast<size_t>(num_threads), n);
  std::vector<std::thread> threads;
  threads.reserve(workers);
  for (size_t w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      for (size_t i = w * n / workers; i < (w + 1) * n / workers; ++i) body(i);
    });
  }
  for (std::thread& t : threads) t.join();
  return;
#endif
  tbb::task_arena arena(num_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const auto& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) body(i);
    });
  });
}

}  // namespace navspace::internal
