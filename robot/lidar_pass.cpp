#include "robot/lidar_pass.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/geometry.hpp"

namespace mineloop::robot {

Eigen::Isometry3d tiltedOdometry(const Pose2& odom, const Eigen::Isometry3d& T_world_vehicle) {
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(-yawOf(T_world_vehicle.linear()), Eigen::Vector3d::UnitZ())
          .toRotationMatrix() *
      T_world_vehicle.linear();
  Eigen::Isometry3d T = odom.matrix3();
  T.linear() = T.linear() * tilt;
  return T;
}

void PoseHistory::add(double t, const Eigen::Isometry3d& T_world_vehicle,
                      const Eigen::Isometry3d& T_odom_vehicle, double distance) {
  samples_.push_back({t, Eigen::Quaterniond(T_world_vehicle.linear()),
                      Eigen::Quaterniond(T_odom_vehicle.linear()), T_world_vehicle.translation(),
                      T_odom_vehicle.translation(), distance});
}

void PoseHistory::dropBefore(double t) {
  while (samples_.size() > 1 && samples_[1].t <= t) samples_.pop_front();
}

std::pair<const PoseHistory::Sample*, const PoseHistory::Sample*> PoseHistory::around(
    double t, double& w) const {
  const auto after = std::lower_bound(samples_.begin(), samples_.end(), t,
                                      [](const Sample& s, double v) { return s.t < v; });
  if (after == samples_.begin()) {
    w = 0.0;
    return {&samples_.front(), &samples_.front()};
  }
  if (after == samples_.end()) {
    w = 0.0;
    return {&samples_.back(), &samples_.back()};
  }
  const Sample& a = *(after - 1);
  const Sample& b = *after;
  w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  return {&a, &b};
}

namespace {

Eigen::Isometry3d interpolate(const Eigen::Quaterniond& qa, const Eigen::Vector3d& pa,
                              const Eigen::Quaterniond& qb, const Eigen::Vector3d& pb, double w) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (w <= 0.0) {
    T.linear() = qa.toRotationMatrix();
    T.translation() = pa;
    return T;
  }
  // The shorter way round: q and -q are one rotation.
  const double sign = qa.dot(qb) < 0.0 ? -1.0 : 1.0;
  const Eigen::Quaterniond q(((1.0 - w) * qa.coeffs() + sign * w * qb.coeffs()).normalized());
  T.linear() = q.toRotationMatrix();
  T.translation() = (1.0 - w) * pa + w * pb;
  return T;
}

}  // namespace

Eigen::Isometry3d PoseHistory::truthAt(double t) const {
  double w = 0.0;
  const auto [a, b] = around(t, w);
  return interpolate(a->q_world, a->p_world, b->q_world, b->p_world, w);
}

Eigen::Isometry3d PoseHistory::odomAt(double t) const {
  double w = 0.0;
  const auto [a, b] = around(t, w);
  return interpolate(a->q_odom, a->p_odom, b->q_odom, b->p_odom, w);
}

double PoseHistory::distanceAt(double t) const {
  double w = 0.0;
  const auto [a, b] = around(t, w);
  return (1.0 - w) * a->distance + w * b->distance;
}

LidarSweep placeSweep(const sensors::RangeSensor& sensor, const sensors::MovingScan& scan,
                      const PoseHistory& history, double slice_elevation_deg) {
  const std::vector<sensors::Firing>& firings = sensor.firings();
  const Eigen::Isometry3d& T_vs = sensor.T_vehicle_sensor();
  const double mid = scan.t0 + 0.5 * sensor.scanPeriod();
  LidarSweep out;
  out.distance = history.distanceAt(mid);
  out.origin_odom = (history.odomAt(mid) * T_vs).translation();
  out.slice.origin = out.origin_odom.head<2>();
  const float band = static_cast<float>(std::sin(slice_elevation_deg * std::numbers::pi / 180.0));
  std::vector<bool> returned(firings.size(), false);
  out.points_odom.reserve(scan.size());
  // Firings of one column share a time, so one pose serves a run of them.
  double last = std::nan("");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.time[i] != last) {
      last = scan.time[i];
      T = history.odomAt(scan.t0 + last) * T_vs;
    }
    const Eigen::Vector3f p = (T * scan.points[i].cast<double>()).cast<float>();
    out.points_odom.push_back(p);
    const std::uint32_t k = scan.firing[i];
    returned[k] = true;
    if (std::abs(firings[k].direction.z()) <= band) out.slice.points.push_back(p.head<2>().cast<double>());
  }
  const double reach = sensor.noise().max_range;
  for (std::size_t k = 0; k < firings.size(); ++k) {
    if (returned[k] || std::abs(firings[k].direction.z()) > band) continue;
    const Eigen::Isometry3d Tk = history.odomAt(scan.t0 + firings[k].time) * T_vs;
    out.slice.misses.push_back((Tk * (reach * firings[k].direction.cast<double>())).head<2>());
  }
  return out;
}

}  // namespace mineloop::robot
