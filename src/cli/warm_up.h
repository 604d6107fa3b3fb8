#pragma once
// TBB's set-up started beside a command's own start.

#include <system_error>
#include <thread>

#include "core/parallel_internal.h"

namespace navspace::cli {

/// Starts internal::WarmUpThreads(num_threads) on a thread of its own and joins it when it goes.
/// A command makes one first, before it reads its input: the first parallel loop then finds TBB
/// set up and its workers running. Where no thread can be started, nothing is warmed up.
class ThreadWarmUp {
 public:
  explicit ThreadWarmUp(int num_threads) {
    try {
      thread_ = std::thread([num_threads] { internal::WarmUpThreads(num_threads); });
    } catch (const std::system_error&) {
    }
  }
  ~ThreadWarmUp() {
    if (thread_.joinable()) thread_.join();
  }
  ThreadWarmUp(const ThreadWarmUp&) = delete;
  ThreadWarmUp& operator=(const ThreadWarmUp&) = delete;

 private:
  std::thread thread_;
};

}  // namespace navspace::cli
