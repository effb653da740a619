#include "robot/controller.hpp"

#include <algorithm>
#include <cmath>

namespace mineloop::robot {

PathFollower::PathFollower(std::vector<Vec2> path, const ControllerSettings& settings,
                           bool reverse)
    : path_(std::move(path)), reverse_(reverse), s_(settings) {
  cum_.assign(path_.size(), 0.0);
  for (std::size_t k = 1; k < path_.size(); ++k)
    cum_[k] = cum_[k - 1] + (path_[k] - path_[k - 1]).norm();
  length_ = cum_.empty() ? 0.0 : cum_.back();
}

Vec2 PathFollower::at(double s) const {
  if (path_.size() == 1) return path_.front();
  if (s >= length_) {
    const Vec2 d = (path_.back() - path_[path_.size() - 2]).normalized();
    return path_.back() + (s - length_) * d;
  }
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(cum_.begin(), cum_.end(), s) - cum_.begin());
  const std::size_t i = std::max<std::size_t>(1, k);
  const double seg = cum_[i] - cum_[i - 1];
  const double t = seg > 0 ? (s - cum_[i - 1]) / seg : 0.0;
  return path_[i - 1] + t * (path_[i] - path_[i - 1]);
}

double PathFollower::distanceTo(const Vec2& p) const {
  double best = 1e30;
  for (std::size_t k = 1; k < path_.size(); ++k) {
    best = std::min(best, distanceToSegment(p, path_[k - 1], path_[k]));
  }
  return path_.size() == 1 ? (p - path_.front()).norm() : best;
}

bool PathFollower::arrived(double speed) const {
  return (blocked_at_end_ || remaining() < s_.stop_tolerance) && std::abs(speed) < 0.05;
}

ControlCommand PathFollower::update(const Eigen::Isometry3d& T_world_vehicle, double speed,
                                    double max_curvature, double dt) {
  if (!reverse_) return forward(T_world_vehicle, speed, max_curvature, dt);
  // Backwards: the vehicle turned round by half a turn about z drives forwards at -speed;
  // both axles steer, so the same steering angle turns the other way when backing.
  Eigen::Isometry3d T_turned = T_world_vehicle;
  T_turned.linear() = T_world_vehicle.linear() *
                      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ControlCommand cmd = forward(T_turned, -speed, max_curvature, dt);
  cmd.steer = -cmd.steer;
  cmd.throttle = -cmd.throttle;
  return cmd;
}

ControlCommand PathFollower::forward(const Eigen::Isometry3d& T_world_vehicle, double speed,
                                     double max_curvature, double dt) {
  if (blocked_at_end_) return {0.0, 0.0, 1.0};
  if (recovering_ > 0.0) {
    recovering_ -= dt;
    return {-last_steer_, -0.5, 0.0};
  }
  const Vec2 p = T_world_vehicle.translation().head<2>();
  const double yaw = yawOf(T_world_vehicle.linear());
  // Progress: the nearest point of the path ahead of the current progress (monotone, so a
  // path that passes near itself is not skipped).
  double best = 1e30, best_s = progress_;
  for (std::size_t k = 1; k < path_.size(); ++k) {
    if (cum_[k] < progress_ - 1e-9) continue;
    const Vec2 a = path_[k - 1], d = path_[k] - a;
    double t = d.squaredNorm() > 0 ? (p - a).dot(d) / d.squaredNorm() : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double s = std::max(progress_, cum_[k - 1] + t * (cum_[k] - cum_[k - 1]));
    const double dist = (at(s) - p).norm();
    if (dist < best - 1e-9) {
      best = dist;
      best_s = s;
    }
    if (cum_[k - 1] > progress_ + 5.0) break;  // only look a little ahead
  }
  progress_ = std::min(length_, best_s);

  // Pure pursuit: curvature to the point one lookahead ahead, kappa = 2 sin(alpha) / L.
  double L = s_.lookahead + s_.lookahead_gain * std::abs(speed);
  if (recoveries_ >= s_.tight_after) L = std::min(L, s_.tight_lookahead);
  const Vec2 goal = at(progress_ + L) - p;
  const double alpha = std::remainder(std::atan2(goal.y(), goal.x()) - yaw, 2.0 * M_PI);
  // A goal behind the vehicle (a U-turn) gets the tightest turn towards it.
  const double kappa = std::abs(alpha) > 0.5 * M_PI
                           ? std::copysign(max_curvature, alpha)
                           : 2.0 * std::sin(alpha) / std::max(goal.norm(), 0.5);
  ControlCommand cmd;
  cmd.steer = std::clamp(kappa / max_curvature, -1.0, 1.0);

  // Speed: cruise, slower through turns and while the heading error is large, and a planned
  // deceleration into the stop at the end.
  const Vec2 d0 = at(progress_ + 0.5) - at(progress_);
  const Vec2 d1 = at(progress_ + 4.0) - at(progress_ + 3.5);
  const double turn =
      std::abs(std::remainder(std::atan2(d1.y(), d1.x()) - std::atan2(d0.y(), d0.x()), 2.0 * M_PI));
  double target = s_.cruise_speed;
  if (turn > 0.5 || std::abs(alpha) > 0.5) target = std::min(target, s_.turn_speed);
  target = std::min(target, std::sqrt(2.0 * s_.decel * std::max(0.0, remaining() - 0.05)));
  const double error = target - speed;
  cmd.throttle = std::clamp(s_.speed_gain * error, -1.0, 1.0);
  if (target < 0.02) {
    cmd.throttle = 0.0;
    cmd.brake = 1.0;
  } else if (error < -0.2) {
    cmd.brake = std::clamp(-error, 0.0, 1.0);
  }
  pushing_ = cmd.throttle > 0.3 && std::abs(speed) < 0.03 ? pushing_ + dt : 0.0;
  if (pushing_ > s_.stuck_time && remaining() < s_.blocked_stop_distance) {
    // Blocked on the last stretch (a steep rubble pile on the stop): backing off and trying
    // again would meet the same pile, so the vehicle stops where it is.
    blocked_at_end_ = true;
    return {0.0, 0.0, 1.0};
  }
  if (pushing_ > s_.stuck_time) {
    pushing_ = 0.0;
    recovering_ = s_.recovery_time;
    last_steer_ = cmd.steer;
    ++recoveries_;
  }
  return cmd;
}

}  // namespace mineloop::robot
