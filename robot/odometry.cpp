#include "robot/odometry.hpp"

#include <cmath>

namespace mineloop::robot {

Pose2 Pose2::planar(const Eigen::Isometry3d& T) {
  return {T.translation().x(), T.translation().y(), yawOf(T.linear())};
}

Eigen::Isometry2d Pose2::matrix() const {
  Eigen::Isometry2d T = Eigen::Isometry2d::Identity();
  T.linear() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  T.translation() = Eigen::Vector2d(x, y);
  return T;
}

Eigen::Isometry3d Pose2::matrix3() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

Odometry::Odometry(const OdometrySettings& settings, std::uint64_t seed)
    : s_(settings), rng_(seed, "robot.odometry") {
  scale_error_ = s_.distance_error * rng_.normal();
  bias_ = s_.gyro_bias * rng_.normal();
}

void Odometry::update(double wheel_distance, double yaw_rate, double dt) {
  double a = 0.0, b = 0.0;
  rng_.normalPair(a, b);
  const double d = (1.0 + scale_error_) * wheel_distance +
                   s_.distance_noise * std::sqrt(std::abs(wheel_distance)) * a;
  // A white-noise density sigma / sqrt(Hz) integrates to sigma * sqrt(dt) of yaw per step.
  const double dyaw = (yaw_rate + bias_) * dt + s_.gyro_noise * std::sqrt(dt) * b;
  // Midpoint integration of the unicycle.
  const double mid = pose_.yaw + 0.5 * dyaw;
  pose_.x += d * std::cos(mid);
  pose_.y += d * std::sin(mid);
  pose_.yaw += dyaw;
  distance_ += d;
}

}  // namespace mineloop::robot
