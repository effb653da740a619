#pragma once
/// Spinning multi-beam lidars: a column of beams at fixed elevations turning about the
/// sensor's z axis, each beam fired at its own time within the rotation. The Velodyne VLP-16
/// fires its 16 lasers one after another (2.304 us apart, a sequence every 55.296 us); the
/// Ouster OS1 fires a whole column at once, `columns` times per rotation. The figures of both
/// presets and their sources: sensors/README.md.
#include <string>
#include <vector>

#include "common/params.hpp"
#include "sensors/range_sensor.hpp"

namespace mineloop::sensors {

struct SpinningLidarSettings {
  std::string model = "vlp16";
  std::vector<double> elevations_deg;       ///< [deg] per beam, in firing order (ring: rank)
  std::vector<double> azimuth_offsets_deg;  ///< [deg] per beam, added to the column's; empty: 0
  double rate_hz = 10.0;                    ///< rotations per second
  /// One column per firing sequence: > 0, beams fired `beam_interval_s` apart within each
  /// sequence of `sequence_period_s` (VLP-16), the rotation then holds period / sequence
  /// columns; 0: `columns` columns per rotation, every beam of a column at once (OS1).
  double sequence_period_s = 55.296e-6;
  double beam_interval_s = 2.304e-6;
  int columns = 0;
  RangeNoise noise;
  Eigen::Isometry3d T_vehicle_sensor = Eigen::Isometry3d::Identity();
};

/// Velodyne VLP-16 (Puck): 16 beams from -15 to +15 deg every 2 deg (fired interleaved), 10 Hz,
/// 1808 sequences (0.199 deg) per rotation.
SpinningLidarSettings vlp16();
/// Ouster OS1-64: 64 beams over 45 deg (+-22.5, uniform), 1024 columns at 10 Hz.
SpinningLidarSettings os1_64();

/// The preset of a model by name ("vlp16", "os1_64"); InputError listing them otherwise.
SpinningLidarSettings spinningLidarPreset(const std::string& model);

/// The models there are presets of, in the order the schema lists them.
const std::vector<std::string>& spinningLidarModels();

/// A model's declared parameters (the scenario's keys lidar.MODEL.NAME), defaults its preset's:
/// rate_hz, range_sigma, dropout, range_resolution, min_range, max_range.
std::vector<ParamDecl> spinningLidarParams(const std::string& model);

/// The preset with the declared values in `values` applied, validated.
SpinningLidarSettings spinningLidarSettings(const std::string& model, const ParamValues& values);

/// Throws InputError naming the field (`spinning lidar vlp16: rate_hz = 0 is outside [1, 50]`).
void validate(const SpinningLidarSettings& s);

class SpinningLidar : public RangeSensor {
 public:
  explicit SpinningLidar(SpinningLidarSettings settings);  ///< validates
  const std::string& model() const override { return s_.model; }
  const Eigen::Isometry3d& T_vehicle_sensor() const override { return s_.T_vehicle_sensor; }
  double scanPeriod() const override { return 1.0 / s_.rate_hz; }
  const std::vector<Firing>& firings() const override { return firings_; }
  const RangeNoise& noise() const override { return s_.noise; }
  const SpinningLidarSettings& settings() const { return s_; }
  int columnsPerRotation() const { return columns_; }
  double azimuthStepDeg() const { return 360.0 / columns_; }  ///< [deg] between columns

 private:
  SpinningLidarSettings s_;
  int columns_ = 0;
  std::vector<Firing> firings_;
};

}  // namespace mineloop::sensors
