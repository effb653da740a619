#pragma once
/// What a stage cost the process: its wall time and its peak resident memory. Linux keeps the
/// peak (VmHWM of /proc/self/status); writing 5 to /proc/self/clear_refs resets it (proc(5)),
/// so each stage's peak is measured on its own. Not reproducible: kept under timing keys.
#include <chrono>

namespace mineloop::app {

class StageMeter {
 public:
  /// Resets the peak and starts the clock.
  StageMeter();
  double seconds() const;
  /// Peak resident memory since construction [MB]; the process's peak so far when the kernel
  /// refused the reset; 0 when /proc is not there.
  double peakMb() const;

 private:
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace mineloop::app
