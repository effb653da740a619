#include "sensors/lms200.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <numbers>
#include <string>

#include "common/error.hpp"
#include "common/rng.hpp"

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
  if (!(s.tilt_step_deg > 0.0)) fail("sensor.tilt_step_deg = " + str(s.tilt_step_deg) + " must be > 0");
  if (!(s.tilt_max_deg >= s.tilt_min_deg)) fail("sensor.tilt_max_deg must be >= sensor.tilt_min_deg");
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

Lms200::Lms200(LaserSettings settings) : settings_(std::move(settings)) { validate(settings_); }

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
  const LaserNoise& noise = s.noise;
  LaserScan scan;
  scan.lines = static_cast<int>(tilts_deg.size());
  scan.beams = s.beams();
  const std::size_t total = static_cast<std::size_t>(scan.lines) * scan.beams;
  scan.returns.resize(total);

  const double period = s.scanPeriod();
  // The platform may move during a sweep: each line is cast from the pose at the middle of
  // its 180 deg half turn (a quarter period after the line starts).
  std::vector<Eigen::Vector3f> line_origin(scan.lines);
  std::vector<Eigen::Matrix3d> line_R(scan.lines);
  for (int l = 0; l < scan.lines; ++l) {
    const Eigen::Isometry3d T_world_mount =
        T_world_vehicle_at((l + 0.25) * period) * s.T_vehicle_mount;
    line_origin[l] = T_world_mount.translation().cast<float>();
    line_R[l] = T_world_mount.linear();
  }
  const Rng scan_rng = Rng(seed, "sensors.lms200").fork(stream);
  const int sub = noise.divergence_rays;
  const double half_cone = 0.5 * noise.beam_divergence_deg * kDeg;

  // Per-beam and per-line trigonometry, once per scan.
  std::vector<double> cos_beam(scan.beams), sin_beam(scan.beams), cos_tilt(scan.lines),
      sin_tilt(scan.lines);
  for (int i = 0; i < scan.beams; ++i) {
    const double beam = (-0.5 * s.fov_deg + i * s.angular_step_deg) * kDeg;
    cos_beam[i] = std::cos(beam);
    sin_beam[i] = std::sin(beam);
  }
  for (int l = 0; l < scan.lines; ++l) {
    cos_tilt[l] = std::cos(tilts_deg[l] * kDeg);
    sin_tilt[l] = std::sin(tilts_deg[l] * kDeg);
  }
  const double sub_offset = std::tan(0.7 * half_cone);
  const double jitter_sigma = noise.angular_jitter_deg * kDeg;

  std::vector<double> phase_cos(sub, 0.0), phase_sin(sub, 0.0);
  for (int k = 1; k < sub; ++k) {
    const double phase = sub == 3 ? (k == 1 ? 0.0 : std::numbers::pi)
                                  : 2.0 * std::numbers::pi * (k - 1) / (sub - 1);
    phase_cos[k] = std::cos(phase);
    phase_sin[k] = sub == 3 ? 0.0 : std::sin(phase);
  }

  // One random stream per fixed chunk of beams: the same numbers whatever the thread count.
  constexpr std::size_t kChunk = 256;
  auto simulate = [&](std::size_t lo, std::size_t hi) {
    Rng rng = scan_rng.fork(lo / kChunk);
    std::vector<Ray> rays;
    rays.reserve((hi - lo) * sub);
    std::vector<Eigen::Vector3d> nominal(hi - lo);
    std::vector<double> range_z(hi - lo);  // standard normal for each beam's range noise
    for (std::size_t b = lo; b < hi; ++b) {
      const int line = static_cast<int>(b / scan.beams), i = static_cast<int>(b % scan.beams);
      const Eigen::Matrix3d& R_world_mount = line_R[line];
      const Eigen::Vector3f& origin = line_origin[line];
      const double cb = cos_beam[i], sb = sin_beam[i], ct = cos_tilt[line], st = sin_tilt[line];
      nominal[b - lo] = Eigen::Vector3d(cb * ct, sb, cb * st);
      // Direction of increasing beam angle, in the tilted scan plane.
      const Eigen::Vector3d in_plane(-sb * ct, cb, -sb * st);
      // Angular jitter (small angle: a step along the scan plane).
      double z_jitter = 0.0;
      rng.normalPair(z_jitter, range_z[b - lo]);
      const double jitter = jitter_sigma * z_jitter;
      const Eigen::Vector3d d = (nominal[b - lo] + jitter * in_plane).normalized();
      // Sub-rays across the beam cone: along the scan plane for 3 rays (what makes mixed
      // pixels at pillar edges), on a ring for more.
      const Eigen::Vector3d across = sub > 3 ? d.cross(in_plane).normalized() : Eigen::Vector3d::Zero();
      const float tmax = static_cast<float>(1.05 * s.max_range);
      const Eigen::Vector3f d_world = (R_world_mount * d).cast<float>();
      rays.push_back({origin, d_world, tmax});
      if (sub > 1) {
        // Sub-ray offsets rotate with the beam: build them in the world frame directly.
        const Eigen::Vector3f p_world = (R_world_mount * in_plane).cast<float>() * static_cast<float>(sub_offset);
        const Eigen::Vector3f a_world = (R_world_mount * across).cast<float>() * static_cast<float>(sub_offset);
        for (int k = 1; k < sub; ++k) {
          const Eigen::Vector3f dk =
              half_cone > 0.0 ? (d_world + static_cast<float>(phase_cos[k]) * p_world +
                                 static_cast<float>(phase_sin[k]) * a_world)
                                    .normalized()
                              : d_world;
          rays.push_back({origin, dk, tmax});
        }
      }
    }
    std::vector<RayHit> hits;
    scene.castPackets(rays, hits);
    for (std::size_t b = lo; b < hi; ++b) {
      const int line = static_cast<int>(b / scan.beams), i = static_cast<int>(b % scan.beams);
      LaserReturn& out = scan.returns[b];
      out.beam_deg = static_cast<float>(-0.5 * s.fov_deg + i * s.angular_step_deg);
      out.tilt_deg = static_cast<float>(tilts_deg[line]);
      out.time = static_cast<float>(line * period +
                                    0.5 * period * i / std::max(1, scan.beams - 1));
      const RayHit* c = &hits[(b - lo) * sub];
      out.primitive = c[0].primitive;
      double nearest = 1e30, farthest = -1.0, wsum = 0.0, wr = 0.0;
      int n_hit = 0;
      const RayHit* first_hit = nullptr;
      for (int k = 0; k < sub; ++k) {
        if (!c[k].hit()) continue;
        if (!first_hit) first_hit = &c[k];
        const double r = c[k].range;
        nearest = std::min(nearest, r);
        farthest = std::max(farthest, r);
        const double w = 1.0 / std::max(r * r, 1e-6);  // near surfaces return more light
        wsum += w;
        wr += w * r;
        ++n_hit;
      }
      if (n_hit == 0) continue;  // nothing within range
      double range = c[0].hit() ? c[0].range : nearest;
      if (sub > 1 && farthest - nearest > noise.mixed_pixel_gap) {
        // Is the spread one surface seen obliquely, or a depth edge inside the beam? Predict
        // each sub-ray's range on the plane of the first hit.
        const int ref = static_cast<int>(first_hit - c);
        const Eigen::Vector3f& n_ref = first_hit->normal;
        const Eigen::Vector3f p_ref = rays[(b - lo) * sub + ref].direction * first_hit->range;
        bool edge = false;
        for (int k = 0; k < sub && !edge; ++k) {
          if (!c[k].hit()) continue;
          const Eigen::Vector3f& dk = rays[(b - lo) * sub + k].direction;
          const float denom = n_ref.dot(dk);
          const double predicted = std::abs(denom) > 1e-6f ? n_ref.dot(p_ref) / denom : 1e30;
          edge = std::abs(predicted - c[k].range) > noise.mixed_pixel_gap;
        }
        if (edge) {
          // Mixed pixel: the beam straddles a depth edge; the LMS-200 reports a blend.
          range = wr / wsum;
          out.flags |= LaserReturn::kMixed;
        }
      }
      const Eigen::Vector3f ray_dir = rays[(b - lo) * sub].direction;
      const double cos_inc = std::abs(static_cast<double>(first_hit->normal.dot(ray_dir)));
      const double p_drop = noise.dropout +
                            noise.dropout_incidence * (1.0 - cos_inc) * (1.0 - cos_inc) +
                            noise.dropout_range * (range / s.max_range) * (range / s.max_range);
      if (p_drop > 0.0 && rng.bernoulli(std::min(1.0, p_drop))) {
        out.flags |= LaserReturn::kDropout;
        continue;
      }
      if (noise.dust > 0.0 && rng.bernoulli(noise.dust)) {
        range = rng.uniform(s.min_range, std::max(s.min_range, std::min(noise.dust_max_range, range)));
        out.flags |= LaserReturn::kDust;
      }
      const double sigma = noise.range_sigma + noise.range_sigma_per_m * range;
      range += sigma * range_z[b - lo];
      if (s.range_resolution > 0.0 && range > 0.0) {
        range = static_cast<double>(static_cast<std::int64_t>(range / s.range_resolution + 0.5)) *
                s.range_resolution;
      }
      if (range > s.max_range || range < s.min_range) continue;
      out.range = static_cast<float>(range);
      out.point_mount = (range * nominal[b - lo]).cast<float>();
      out.point_vehicle = (s.T_vehicle_mount * (range * nominal[b - lo])).cast<float>();
    }
  };

  const std::size_t chunks = (total + kChunk - 1) / kChunk;
  auto runChunk = [&](std::size_t c) { simulate(c * kChunk, std::min(total, (c + 1) * kChunk)); };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
      for (std::size_t c = r.begin(); c != r.end(); ++c) runChunk(c);
    });
  } else {
    for (std::size_t c = 0; c < chunks; ++c) runChunk(c);
  }
  return scan;
}

}  // namespace mineloop::sensors
