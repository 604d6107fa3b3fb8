#include "core/parallel_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

namespace navspace::internal {

int ResolveThreads(int requested) {
  return requested > 0 ? requested
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void ParallelFor(size_t n, int num_threads, const std::function<void(size_t)>& body) {
  tbb::task_arena arena(num_threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const auto& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) body(i);
    });
  });
}

}  // namespace navspace::internal
