#pragma once
/// A SICK LMS-200 on a tilt unit, as Groundhog carries two of them (the paper, Sec. 2.1):
/// 180 deg field of view, 0.25/0.5/1 deg steps, a 60 deg tilt range, and the noise of a
/// real unit in a coal mine. Figures and their sources: sensors/README.md.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

#include "sensors/raycast_scene.hpp"

namespace mineloop::sensors {

/// Each effect can be switched off on its own (0 disables it).
struct LaserNoise {
  double range_sigma = 0.01;           ///< [m] 1-sigma range noise at 0 m
  double range_sigma_per_m = 0.0;      ///< [m/m] growth of sigma with range
  double angular_jitter_deg = 0.02;    ///< [deg] 1-sigma jitter of the beam angle
  double beam_divergence_deg = 0.7;    ///< [deg] full cone angle of the beam
  int divergence_rays = 3;             ///< sub-rays across the cone (1 = a thin ray)
  double mixed_pixel_gap = 0.25;       ///< [m] depth spread across the beam that mixes returns
  double dropout = 0.002;              ///< base probability of no return
  double dropout_incidence = 0.3;      ///< added probability at grazing incidence
  double dropout_range = 0.1;          ///< added probability at max range
  double dust = 0.0005;                ///< probability of a spurious short return
  double dust_max_range = 3.0;         ///< [m] dust returns lie before this range
};

struct LaserSettings {
  double fov_deg = 180.0;         ///< [deg] field of view, centred on the sensor's x axis
  double angular_step_deg = 0.5;  ///< [deg] 0.25, 0.5 or 1
  double max_range = 30.0;        ///< [m] on dark coal (80 m on bright targets)
  double min_range = 0.1;         ///< [m] returns closer than this are dropped
  double range_resolution = 0.01; ///< [m] range quantization (cm mode)
  double tilt_min_deg = -30.0;    ///< [deg] tilt unit range (60 deg)
  double tilt_max_deg = 30.0;     ///< [deg]
  double tilt_step_deg = 0.5;     ///< [deg] tilt increment of a 3D sweep
  LaserNoise noise;
  /// Mount of the tilt unit on the vehicle (x forward, y left, z up). The sensor frame is the
  /// tilt unit's frame rotated by the tilt angle about its y axis (positive tilt: nose up).
  Eigen::Isometry3d T_vehicle_mount = Eigen::Isometry3d::Identity();

  int beams() const;            ///< beams per scan line
  int tiltSteps() const;        ///< scan lines of a 3D sweep
  double scanPeriod() const;    ///< [s] one line: 13.3 ms at 1 deg, 26.7 at 0.5, 53.3 at 0.25
};

/// One return of one beam. Misses and dropouts have range = kNoReturn.
struct LaserReturn {
  static constexpr float kNoReturn = RayHit::kNoHit;
  enum Flag : std::uint8_t { kNone = 0, kMixed = 1, kDust = 2, kDropout = 4 };
  float range = kNoReturn;          ///< [m] as reported (noisy, quantized)
  float beam_deg = 0.0f;            ///< [deg] nominal beam angle in the scan plane
  float tilt_deg = 0.0f;            ///< [deg] tilt of the line
  float time = 0.0f;                ///< [s] since the start of the scan
  std::uint8_t flags = kNone;
  std::uint32_t primitive = RayHit::kNoPrimitive;  ///< triangle of the centre ray
  Eigen::Vector3f point_mount = Eigen::Vector3f::Zero();    ///< in the tilt unit frame [m]
  Eigen::Vector3f point_vehicle = Eigen::Vector3f::Zero();  ///< in the vehicle frame [m]
  bool valid() const { return range != kNoReturn; }
};

struct LaserScan {
  std::vector<LaserReturn> returns;  ///< line-major: tiltSteps() x beams()
  int lines = 0;
  int beams = 0;
};

/// Validates the settings; throws InputError naming the problem.
void validate(const LaserSettings& settings);

class Lms200 {
 public:
  explicit Lms200(LaserSettings settings);
  const LaserSettings& settings() const { return settings_; }

  /// A 2D scan at tilt 0 from a stationary vehicle at T_world_vehicle. `stream` picks the
  /// independent random sub-stream of this scan (e.g. the scan's index in a survey).
  LaserScan scan2d(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                   std::uint64_t seed, std::uint64_t stream) const;

  /// A 3D sweep over the tilt range from a stationary vehicle (static sweep).
  LaserScan scan3d(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                   std::uint64_t seed, std::uint64_t stream) const;

  /// The vehicle's pose as a function of time since the start of the scan [s].
  using VehiclePath = std::function<Eigen::Isometry3d(double)>;

  /// Lines at the given tilts from a moving vehicle: each line is cast from the pose at its
  /// own time (line k starts at k * scanPeriod()). Points are in the vehicle frame of their
  /// line's time.
  LaserScan scanLinesMoving(const RaycastScene& scene, const VehiclePath& T_world_vehicle_at,
                            const std::vector<double>& tilts_deg, std::uint64_t seed,
                            std::uint64_t stream, bool parallel = true) const;

  /// Lines at the given tilts; `parallel` spreads beams over TBB threads (same result).
  LaserScan scanLines(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                      const std::vector<double>& tilts_deg, std::uint64_t seed,
                      std::uint64_t stream, bool parallel = true) const;

 private:
  LaserSettings settings_;
};

}  // namespace mineloop::sensors
