#include "sensors/lms200.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>
#include <string>

#include "common/error.hpp"
#include "common/rng.hpp"
#include "sensors/lms200_chunk.hpp"

namespace mineloop::sensors {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string str(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

int LaserSettings::beams() const {
  return static_cast<int>(std::lround(fov_deg / angular_step_deg)) + 1;
}

int LaserSettings::tiltSteps() const {
  return static_cast<int>(std::lround((tilt_max_deg - tilt_min_deg) / tilt_step_deg)) + 1;
}

double LaserSettings::scanPeriod() const {
  // The LMS-200 mirror turns at 75 Hz; finer steps interlace 2 or 4 turns.
  return (1.0 / 75.0) * std::max(1.0, std::round(1.0 / angular_step_deg));
}

void validate(const LaserSettings& s) {
  auto fail = [](const std::string& m) { throw InputError(m); };
  if (!(s.angular_step_deg == 0.25 || s.angular_step_deg == 0.5 || s.angular_step_deg == 1.0)) {
    fail("sensor.angular_step_deg = " + str(s.angular_step_deg) +
         " is not a step of the LMS-200 (0.25, 0.5 or 1)");
  }
  if (!(s.fov_deg > 0.0 && s.fov_deg <= 180.0)) fail("sensor.fov_deg must be in (0, 180]");
  if (s.beams() < 1) fail("the laser has zero beams");
  if (!(s.max_range > s.min_range && s.min_range >= 0.0)) {
    fail("sensor.max_range must exceed sensor.min_range >= 0");
  }
  if (!(s.tilt_step_deg > 0.0))
    fail("sensor.tilt_step_deg = " + str(s.tilt_step_deg) + " must be > 0");
  if (!(s.tilt_max_deg >= s.tilt_min_deg))
    fail("sensor.tilt_max_deg must be >= sensor.tilt_min_deg");
  const LaserNoise& n = s.noise;
  if (n.range_sigma < 0.0) fail("sensor.range_sigma = " + str(n.range_sigma) + " must be >= 0");
  if (n.range_sigma_per_m < 0.0 || n.angular_jitter_deg < 0.0 || n.beam_divergence_deg < 0.0) {
    fail("sensor noise sigmas must be >= 0");
  }
  for (double p : {n.dropout, n.dropout_incidence, n.dropout_range, n.dust}) {
    if (p < 0.0 || p > 1.0) fail("sensor probabilities must be in [0, 1]");
  }
  if (n.divergence_rays < 1) fail("sensor.divergence_rays must be >= 1");
}

Lms200::Lms200(LaserSettings settings) : settings_(std::move(settings)) {
  validate(settings_);
}

LaserScan Lms200::scan2d(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                         std::uint64_t seed, std::uint64_t stream) const {
  return scanLines(scene, T_world_vehicle, {0.0}, seed, stream);
}

LaserScan Lms200::scan3d(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                         std::uint64_t seed, std::uint64_t stream) const {
  std::vector<double> tilts;
  for (int k = 0; k < settings_.tiltSteps(); ++k) {
    tilts.push_back(settings_.tilt_min_deg + k * settings_.tilt_step_deg);
  }
  return scanLines(scene, T_world_vehicle, tilts, seed, stream);
}

LaserScan Lms200::scanLines(const RaycastScene& scene, const Eigen::Isometry3d& T_world_vehicle,
                            const std::vector<double>& tilts_deg, std::uint64_t seed,
                            std::uint64_t stream, bool parallel) const {
  return scanLinesMoving(
      scene, [&](double) { return T_world_vehicle; }, tilts_deg, seed, stream, parallel);
}

LaserScan Lms200::scanLinesMoving(const RaycastScene& scene, const VehiclePath& T_world_vehicle_at,
                                  const std::vector<double>& tilts_deg, std::uint64_t seed,
                                  std::uint64_t stream, bool parallel) const {
  const LaserSettings& s = settings_;
  LaserScan scan;
  scan.lines = static_cast<int>(tilts_deg.size());
  scan.beams = s.beams();
  const std::size_t total = static_cast<std::size_t>(scan.lines) * scan.beams;
  scan.returns.resize(total);

  const double period = s.scanPeriod();
  // The platform may move during a sweep: each line is cast from the pose at the middle of
  // its 180 deg half turn (a quarter period after the line starts).
  std::vector<detail::ScanLine> lines(scan.lines);
  for (int l = 0; l < scan.lines; ++l) {
    const Eigen::Isometry3d T_world_mount =
        T_world_vehicle_at((l + 0.25) * period) * s.T_vehicle_mount;
    const double tilt = tilts_deg[l] * kDeg;
    const Eigen::Vector3d u =
        T_world_mount.linear() * Eigen::Vector3d(std::cos(tilt), 0.0, std::sin(tilt));
    const Eigen::Vector3d v = T_world_mount.linear().col(1);
    lines[l] = {T_world_mount.translation().cast<float>(),
                u.cast<float>(),
                v.cast<float>(),
                u.cross(v).cast<float>(),
                static_cast<float>(tilts_deg[l]),
                static_cast<float>(l * period),
                static_cast<float>(std::cos(tilt)),
                static_cast<float>(std::sin(tilt))};
  }
  const detail::SweepTables tables(s, std::move(lines),
                                   Rng(seed, "sensors.lms200").fork(stream));

  // One simulator per thread, so its ray and hit buffers are allocated once per thread and
  // sweep, not once per chunk or per task.
  const std::size_t chunks = (total + detail::kChunk - 1) / detail::kChunk;
  tbb::enumerable_thread_specific<detail::ChunkSimulator> simulators(
      [&] { return detail::ChunkSimulator(tables, scene); });
  auto runChunks = [&](std::size_t first, std::size_t last) {
    detail::ChunkSimulator& simulator = simulators.local();
    for (std::size_t c = first; c != last; ++c) {
      simulator.run(c * detail::kChunk, std::min(total, (c + 1) * detail::kChunk),
                    scan.returns.data());
    }
  };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks),
                      [&](const auto& r) { runChunks(r.begin(), r.end()); });
  } else {
    runChunks(0, chunks);
  }
  return scan;
}

}  // namespace mineloop::sensors
