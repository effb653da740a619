#pragma once
/// Dead reckoning from wheel rotation and a yaw-rate gyro (the paper, Sec. 2.1: no globally
/// consistent metric pose is available). Pure: no Bullet, no truth; fed the wheels' rolled
/// distance and the gyro's yaw rate, with the noise of real ones drawn from stream
/// `robot.odometry`.
#include <Eigen/Geometry>
#include <cstdint>

#include "common/geometry.hpp"
#include "common/rng.hpp"

namespace mineloop::robot {

struct OdometrySettings {
  /// 1-sigma of the wheel-distance scale error, drawn once per survey (tyre radius, slip on
  /// wet floor): measured distance = (1 + e) * rolled distance. Key robot.odometry.distance_error.
  double distance_error = 0.02;
  double distance_noise = 0.01;  ///< [m/sqrt(m)] random walk of distance per sqrt metre
  double gyro_bias = 0.0005;     ///< [rad/s] 1-sigma of a constant gyro bias per survey
  double gyro_noise = 0.002;     ///< [rad/s/sqrt(Hz)] white noise density of the gyro
};

/// A planar odometry pose: x, y [m], yaw [rad], in the odometry frame (the start pose).
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
  /// The planar part of a 3D pose: x, y and the heading of its x axis.
  static Pose2 planar(const Eigen::Isometry3d& T);
  Eigen::Isometry2d matrix() const;
  /// The pose as a gravity-aligned 3D transform (z = 0, no roll or pitch).
  Eigen::Isometry3d matrix3() const;
};

class Odometry {
 public:
  Odometry(const OdometrySettings& settings, std::uint64_t seed);
  /// Integrates one step of `dt` [s]: the rolled wheel distance [m] and the true yaw rate about
  /// the vehicle's z axis [rad/s]; the noise is added here.
  void update(double wheel_distance, double yaw_rate, double dt);
  const Pose2& pose() const { return pose_; }
  double distance() const { return distance_; }  ///< [m] odometer: signed distance driven
  double scaleError() const { return scale_error_; }
  double gyroBias() const { return bias_; }

 private:
  OdometrySettings s_;
  Rng rng_;
  double scale_error_ = 0.0, bias_ = 0.0;
  double distance_ = 0.0;
  Pose2 pose_;
};

}  // namespace mineloop::robot
