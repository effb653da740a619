#pragma once
/// One scan of any RangeSensor while the vehicle moves: every firing is cast from the
/// sensor's pose at its own time, so the raw cloud is skewed as a real one is; `deskew` moves
/// it into one frame with the poses the robot believes (odometry), as drivers do.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "sensors/range_sensor.hpp"
#include "sensors/raycast_scene.hpp"

namespace mineloop::sensors {

/// The vehicle's pose at a time [s]: the truth for casting, odometry for de-skewing.
using PoseAt = std::function<Eigen::Isometry3d(double)>;

/// The returns of one scan (misses and dropouts left out), in firing order.
struct MovingScan {
  double t0 = 0.0;                      ///< [s] the scan's start
  std::vector<Eigen::Vector3f> points;  ///< [m] each in the sensor frame at its firing time
  std::vector<float> time;              ///< [s] since t0
  std::vector<float> range;             ///< [m] as reported (noisy, quantized)
  std::vector<std::uint16_t> ring;
  std::vector<std::uint32_t> firing;    ///< index into the sensor's firings()
  std::size_t rays = 0;                 ///< firings cast
  std::size_t size() const { return points.size(); }
};

/// The firings [lo, hi) of the scan that starts at t0 as world rays, each from the sensor's
/// pose at its firing time (what scanMoving casts, block by block). The pose is evaluated at
/// the block's first and last firing and is linear in time in between (second-order error).
void firingRays(const RangeSensor& sensor, const PoseAt& T_world_vehicle, double t0,
                std::size_t lo, std::size_t hi, RayBatch& rays);

/// Casts the scan that starts at t0 with the vehicle on T_world_vehicle(t). Noise comes from
/// Rng(seed, "sensors." + model) forked per block of 1024 firings and `stream`, so the bytes do
/// not depend on the thread count. Firings are cast in parallel blocks (TBB).
MovingScan scanMoving(const RangeSensor& sensor, const RaycastScene& scene,
                      const PoseAt& T_world_vehicle, double t0, std::uint64_t seed,
                      std::uint64_t stream);

/// The raw points in the sensor frame at t0 + t_ref, moved with T_odom_vehicle(t):
/// p' = (T_odom_vehicle(t0 + t_ref) T_vehicle_sensor)^-1 T_odom_vehicle(t0 + t_i) T_vehicle_sensor p_i.
std::vector<Eigen::Vector3f> deskew(const MovingScan& scan, const Eigen::Isometry3d& T_vehicle_sensor,
                                    const PoseAt& T_odom_vehicle, double t_ref);

}  // namespace mineloop::sensors
