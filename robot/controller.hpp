#pragma once
/// Path following for the survey: pure pursuit on a corridor centre line (Coulter 1992) and a
/// speed controller that stops at the end of the path (Groundhog's stop-and-go, the paper,
/// Sec. 2.1). It steers with the vehicle's true pose, as a reactive corridor follower would;
/// nothing it reads reaches node detection or the matcher.
#include <Eigen/Geometry>
#include <vector>

#include "common/geometry.hpp"

namespace mineloop::robot {

struct ControllerSettings {
  double cruise_speed = 1.0;    ///< [m/s]
  double turn_speed = 0.5;      ///< [m/s] through sharp turns
  double lookahead = 2.0;       ///< [m] pure-pursuit distance at rest
  double lookahead_gain = 0.5;  ///< [s] lookahead grows by this times the speed
  double decel = 0.5;           ///< [m/s^2] planned deceleration into a stop
  double speed_gain = 1.5;      ///< throttle per m/s of speed error
  double stop_tolerance = 0.2;  ///< [m] arrived when this close to the end and at rest
  double stuck_time = 2.0;      ///< [s] pushing without moving this long starts a recovery
  double recovery_time = 2.5;   ///< [s] backing up with the wheels turned the other way
  /// [m] a vehicle blocked this close to the end (a rubble pile on the stop) stops there
  /// instead of backing off: arrived, short of the end
  double blocked_stop_distance = 0.75;
  /// After this many back-offs on one path the vehicle tries again tracking the path more
  /// tightly: a pursuit distance of at most tight_lookahead (a turn that cut a corner into a
  /// rubble pile beside a crib is then driven round it)
  int tight_after = 3;
  double tight_lookahead = 1.2;  ///< [m]
};

struct ControlCommand {
  double steer = 0.0, throttle = 0.0, brake = 0.0;
};

class PathFollower {
 public:
  /// `reverse`: the vehicle drives the path backwards (backing out of a corridor it cannot
  /// drive); the same pursuit, speeds and recoveries, as seen from the vehicle turned round.
  PathFollower(std::vector<Vec2> path, const ControllerSettings& settings, bool reverse = false);
  /// One control step of `dt` [s] from the true pose; `max_curvature` is the path curvature
  /// of a full steering command [1/m] (from the vehicle). A vehicle that pushes without moving
  /// (a corner cut into a crib) backs up with its wheels turned the other way, then goes on;
  /// after tight_after back-offs it pursues a point at most tight_lookahead ahead.
  ControlCommand update(const Eigen::Isometry3d& T_world_vehicle, double speed,
                        double max_curvature, double dt);
  int recoveries() const { return recoveries_; }  ///< times the vehicle backed off an obstacle
  bool blockedAtEnd() const { return blocked_at_end_; }     ///< stopped short of the end
  double remaining() const { return length_ - progress_; }  ///< [m] along the path
  double progress() const { return progress_; }             ///< [m] along the path
  double length() const { return length_; }
  bool arrived(double speed) const;
  /// Distance from p to the path [m].
  double distanceTo(const Vec2& p) const;

 private:
  Vec2 at(double s) const;  ///< point at arclength s (extrapolated past the end)
  /// update() for a vehicle facing the way it drives (every path when not reversing).
  ControlCommand forward(const Eigen::Isometry3d& T_world_vehicle, double speed,
                         double max_curvature, double dt);
  std::vector<Vec2> path_;
  std::vector<double> cum_;
  double length_ = 0.0, progress_ = 0.0;
  double pushing_ = 0.0, recovering_ = 0.0, last_steer_ = 0.0;
  int recoveries_ = 0;
  bool blocked_at_end_ = false;
  bool reverse_ = false;
  ControllerSettings s_;
};

}  // namespace mineloop::robot
