#pragma once
// TBB's set-up started beside a command's own start.

#include <exception>
#include <thread>

#include "core/parallel_internal.h"

namespace navspace::cli {

/// Starts internal::WarmUpThreads(num_threads) on a thread of its own and joins it when it goes.
/// A command makes one once its options are checked (num_threads among them), before it reads
/// its input: the first parallel loop then finds TBB set up and its workers running. Where no
/// thread can be started, or the warm-up fails, nothing is warmed up (the loops set TBB up
/// themselves, and report what fails).
class ThreadWarmUp {
 public:
  explicit ThreadWarmUp(int num_threads) {
    try {
      thread_ = std::thread([num_threads] {
        try {
          internal::WarmUpThreads(num_threads);
        } catch (...) {
        }
      });
    } catch (const std::exception&) {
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
