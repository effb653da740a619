#pragma once
/// Small helpers shared by the app layer: number formatting, poses, JSON fields, wall time.
#include <Eigen/Geometry>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mineloop::app {

/// `v` with `digits` decimals.
std::string fixed(double v, int digits = 4);

/// Wall time since t0 [s].
double secondsSince(std::chrono::steady_clock::time_point t0);

/// Median of the values (0 when empty).
double median(std::vector<double> v);

/// Roll, pitch, yaw (ZYX) of a rotation [rad].
Eigen::Vector3d rpy(const Eigen::Matrix3d& R);

/// The pose of a translation and roll, pitch, yaw (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)), the
/// inverse of rpy() [m, rad].
Eigen::Isometry3d poseFromXyzRpy(double x, double y, double z, double roll, double pitch,
                                 double yaw);

/// {x, y, z, roll, pitch, yaw} of a pose [m, rad].
nlohmann::json poseJson(const Eigen::Isometry3d& T);

/// `text` parsed as JSON, or InputError "`where`: not valid JSON (...)".
nlohmann::json parseJson(const std::string& text, const std::string& where);

/// j[key], or InputError "`where`: missing "key"".
const nlohmann::json& jsonField(const nlohmann::json& j, const char* key, const std::string& where);
/// j[key] as a number, or InputError naming `where` and the key.
double jsonNumber(const nlohmann::json& j, const char* key, const std::string& where);
/// j[key] as a string, or InputError naming `where` and the key.
std::string jsonString(const nlohmann::json& j, const char* key, const std::string& where);

}  // namespace mineloop::app
