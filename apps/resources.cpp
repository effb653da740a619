#include "apps/resources.hpp"

#include <fstream>
#include <sstream>
#include <string>

namespace mineloop::app {

StageMeter::StageMeter() : t0_(std::chrono::steady_clock::now()) {
  std::ofstream clear("/proc/self/clear_refs");
  if (clear) clear << "5";
}

double StageMeter::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

double StageMeter::peakMb() const {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream in(line.substr(6));
    double kb = 0.0;
    in >> kb;
    return kb / 1024.0;
  }
  return 0.0;
}

}  // namespace mineloop::app
