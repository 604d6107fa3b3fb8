#pragma once
// Parallel loops over indices (TBB), shared by the stages that run per seed, per point or per
// chunk of rays. Each body writes only its own slot, so results do not depend on the thread count.
// Under ThreadSanitizer the loops run on std::thread instead (contiguous chunks, one per thread):
// TBB is not instrumented, so TSan cannot see its synchronisation and would report races that
// are not there; with std::thread it sees every hand-over and checks the bodies themselves.

#include <cstddef>
#include <functional>

namespace navspace::internal {

/// `requested` threads, or all hardware threads for 0.
int ResolveThreads(int requested);

/// Calls body(i) for i in [0, n) on `num_threads` threads (0: all hardware threads).
void ParallelFor(size_t n, int num_threads, const std::function<void(size_t)>& body);

}  // namespace navspace::internal
