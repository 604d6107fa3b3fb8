#pragma once
// Parallel loops over indices (TBB), shared by the stages that run per seed, per point or per
// chunk of rays. Each body writes only its own slot, so results do not depend on the thread count.
// Under ThreadSanitizer the loops run on std::thread instead (contiguous chunks, one per thread):
// TBB is not instrumented, so TSan cannot see its synchronisation and would report races that
// are not there; with std::thread it sees every hand-over and checks the bodies themselves.

#include <cstddef>
#include <functional>

namespace navspace::internal {

/// `requested` threads, or for 0 the cores the process may run on (its affinity mask).
int ResolveThreads(int requested);

/// The threads a loop asked to run on `requested` gets: ResolveThreads(requested), at most the
/// cores the process may run on. Asking for more splits the work as for that many, on these.
int ThreadsRun(int requested);

/// Calls body(i) for i in [0, n) on `num_threads` threads (0: every core the process may use; at
/// most ThreadsRun of them). An exception from a body reaches the caller (the first, where several
/// threw) once the loop has stopped. Runs in a TBB task arena kept for the thread count, or a
/// fresh one where that is in use (by another thread's call, or one this call is nested in).
void ParallelFor(size_t n, int num_threads, const std::function<void(size_t)>& body);

/// Starts what the first ParallelFor on `num_threads` threads would start (TBB's set-up, some
/// 2 ms here: its allocator library, the arena, the worker threads) and returns without waiting
/// for the workers. A program calls it on a thread of its own, early, so that the set-up
/// overlaps its own start. Safe beside any call of ParallelFor; it changes no loop's threads.
void WarmUpThreads(int num_threads);

/// For tests: whether a call is in the arena kept for `num_threads`, and the thread count of the
/// arena the caller runs in (0 under ThreadSanitizer's std::thread loops).
bool KeptArenaInUse(int num_threads);
int ArenaConcurrency();

}  // namespace navspace::internal
