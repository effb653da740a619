#pragma once
/// A spinning lidar on a robot that does not stop (the drive-through survey): the vehicle's
/// poses over the last scan period, one per physics step; each finished rotation cast with the
/// true poses and placed in the odometry frame with the believed ones (de-skewed and
/// accumulated with odometry, as a driver and a mapping stack do); then cut into what a node
/// observation takes: a horizontal slice for the 2D local map, every return for the 3D cloud.
#include <Eigen/Geometry>
#include <deque>
#include <vector>

#include "robot/node_detection.hpp"
#include "robot/odometry.hpp"
#include "sensors/moving_scan.hpp"

namespace mineloop::robot {

/// The odometry pose with the chassis tilt an inclinometer gives: planar odometry
/// (x, y, yaw) times the roll and pitch of the true pose, R = Rz(yaw_odom) Rz(-yaw_true) R_true.
Eigen::Isometry3d tiltedOdometry(const Pose2& odom, const Eigen::Isometry3d& T_world_vehicle);

/// The poses of the last seconds, one sample per physics step, interpolated between samples:
/// translation linearly, rotation by normalized quaternion lerp (within one 1/120 s step the
/// vehicle turns a few milliradians, where nlerp and slerp differ by less than 1e-9 rad).
class PoseHistory {
 public:
  void add(double t, const Eigen::Isometry3d& T_world_vehicle,
           const Eigen::Isometry3d& T_odom_vehicle, double distance);
  Eigen::Isometry3d truthAt(double t) const;  ///< what the lidar is cast from
  Eigen::Isometry3d odomAt(double t) const;   ///< what the robot believes
  double distanceAt(double t) const;          ///< [m] odometer
  void dropBefore(double t);                  ///< keeps the last sample at or before t
  bool empty() const { return samples_.empty(); }

 private:
  struct Sample {
    double t = 0.0;
    Eigen::Quaterniond q_world, q_odom;
    Eigen::Vector3d p_world, p_odom;
    double distance = 0.0;
  };
  /// The samples around t and the weight of the later one.
  std::pair<const Sample*, const Sample*> around(double t, double& w) const;
  std::deque<Sample> samples_;
};

/// One rotation in the odometry frame.
struct LidarSweep {
  double distance = 0.0;                                 ///< [m] odometer at mid-rotation
  Eigen::Vector3d origin_odom = Eigen::Vector3d::Zero();  ///< sensor at mid-rotation
  std::vector<Eigen::Vector3f> points_odom;              ///< every return
  /// The beams within the slice's elevation band, projected on the floor: returns as points,
  /// beams without a return as misses at the maximum range (ScanSlice's convention).
  ScanSlice slice;
};

/// p_odom = T_odom_vehicle(t0 + t_i) T_vehicle_sensor p_i for every return of `scan`; the beams
/// with |elevation| <= slice_elevation_deg [deg] also go to the slice.
LidarSweep placeSweep(const sensors::RangeSensor& sensor, const sensors::MovingScan& scan,
                      const PoseHistory& history, double slice_elevation_deg);

}  // namespace mineloop::robot
