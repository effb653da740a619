#include "apps/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.hpp"
#include "common/geometry.hpp"

namespace mineloop::app {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d a = rpy(T.linear());
  const Eigen::Vector3d t = T.translation();
  return {{"x", t.x()},    {"y", t.y()},     {"z", t.z()},
          {"roll", a.x()}, {"pitch", a.y()}, {"yaw", a.z()}};
}

}  // namespace mineloop::app
