#pragma once
/// Groundhog as a Bullet `btRaycastVehicle` on the mine mesh (the paper, Sec. 2.1: a ~700 kg
/// four-wheeled ATV-type vehicle). Bullet lives behind a pImpl: this header shows no Bullet
/// type. The vehicle frame is x forward, y left, z up, on the ground under the chassis centre.
#include <Eigen/Geometry>
#include <memory>

#include "common/geometry.hpp"

namespace mineloop::robot {

struct VehicleSettings {
  double mass = 700.0;               ///< [kg]
  double length = 2.4;               ///< chassis box [m]
  double width = 1.5;                ///< chassis box [m]
  double chassis_height = 0.6;       ///< chassis box [m]
  double wheelbase = 1.6;            ///< [m]
  double track = 1.3;                ///< [m]
  double wheel_radius = 0.35;        ///< [m]
  double suspension_rest = 0.25;     ///< [m]
  double suspension_stiffness = 60;  ///< [N/m per kg of chassis] (Bullet's convention)
  double max_steer_deg = 30.0;       ///< [deg] both axles steer (Groundhog steers front and back)
  double max_engine_force = 400.0;   ///< [N] per wheel (four-wheel drive)
  double max_brake = 20.0;    ///< [N s] Bullet's cap on the braking impulse per wheel and step
  double step = 1.0 / 120.0;  ///< [s] fixed physics step
};

/// What the wheels and the chassis did during one step.
struct VehicleStep {
  double wheel_distance = 0.0;  ///< [m] mean rolled distance of the four wheels (signed)
  double yaw_rate = 0.0;        ///< [rad/s] about the chassis z axis (what a gyro measures)
  int wheels_in_contact = 0;
};

class Vehicle {
 public:
  /// Puts the vehicle on the mesh at `T_world_start` (its z is ignored: the vehicle is dropped
  /// on the floor under that point). Throws InputError if no floor is found there.
  Vehicle(const TriMesh& mesh, const Eigen::Isometry3d& T_world_start,
          const VehicleSettings& settings = {});
  ~Vehicle();
  Vehicle(const Vehicle&) = delete;
  Vehicle& operator=(const Vehicle&) = delete;

  /// One fixed step. `steer` in [-1, 1] (positive turns left), `throttle` in [-1, 1]
  /// (negative drives backwards), `brake` in [0, 1].
  VehicleStep step(double steer, double throttle, double brake);

  Eigen::Isometry3d pose() const;  ///< T_world_vehicle (true; for grading and sensing)
  double speed() const;            ///< [m/s] along the vehicle's x axis
  double time() const;             ///< [s] simulated since construction
  const VehicleSettings& settings() const;
  /// Curvature [1/m] of the path the centre follows at a steering command (skid-free
  /// Ackermann on both axles: kappa = 2 tan(delta) / wheelbase).
  double curvature(double steer) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mineloop::robot
