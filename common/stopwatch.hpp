#pragma once
// Wall time of a step, for the timing a run reports.
#include <chrono>

namespace mineloop {

/// Seconds [s] of wall time since t0, on the steady clock.
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace mineloop
