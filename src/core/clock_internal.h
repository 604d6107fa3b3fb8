#pragma once
// Wall-clock timing of pipeline stages.

#include <chrono>

namespace navspace::internal {

using Clock = std::chrono::steady_clock;

/// Seconds since `t`.
inline double Seconds(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace navspace::internal
