#include "apps/format.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/error.hpp"
#include "common/geometry.hpp"

namespace mineloop::app {

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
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
