#include "apps/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.hpp"
#include "common/geometry.hpp"

namespace mineloop::app {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  const double yaw = yawOf(R);
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {roll, pitch, yaw};
}

Eigen::Isometry3d poseFromXyzRpy(double x, double y, double z, double roll, double pitch,
                                 double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

nlohmann::json poseJson(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d a = rpy(T.linear());
  const Eigen::Vector3d t = T.translation();
  return {{"x", t.x()},    {"y", t.y()},     {"z", t.z()},
          {"roll", a.x()}, {"pitch", a.y()}, {"yaw", a.z()}};
}

nlohmann::json parseJson(const std::string& text, const std::string& where) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + e.what() + ")");
  }
}

const nlohmann::json& jsonField(const nlohmann::json& j, const char* key,
                                const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + ": missing \"" + key + "\"");
  return j.at(key);
}

double jsonNumber(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = jsonField(j, key, where);
  if (!v.is_number()) throw InputError(where + ": \"" + key + "\" is not a number");
  return v.get<double>();
}

std::string jsonString(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = jsonField(j, key, where);
  if (!v.is_string()) throw InputError(where + ": \"" + key + "\" is not a string");
  return v.get<std::string>();
}

}  // namespace mineloop::app
