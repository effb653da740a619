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
  const LaserNoise& noise = s.noise;
  LaserScan scan;
  scan.lines = static_cast<int>(tilts_deg.size());
  scan.beams = s.beams();
  const std::size_t total = static_cast<std::size_t>(scan.lines) * scan.beams;
  scan.returns.resize(total);

  const double period = s.scanPeriod();
  // The platform may move during a sweep: each line is cast from the pose at the middle of
  // its 180 deg half turn (a quarter period after the line starts). Per line, in the world
  // frame: the origin, the tilted scan plane's axes u (beam 0 deg) and v (beam +90 deg), and
  // its normal w = u x v. A beam at angle b points along cos(b) u + sin(b) v.
  struct Line {
    Eigen::Vector3f origin, u, v, w;
    float tilt_deg, time;
    float cos_tilt, sin_tilt;  ///< for points in the mount frame
  };
  std::vector<Line> lines(scan.lines);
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
  std::vector<float> cos_beam(scan.beams), sin_beam(scan.beams), beam_deg(scan.beams),
      beam_time(scan.beams);
  for (int i = 0; i < scan.beams; ++i) {
    const double deg = -0.5 * s.fov_deg + i * s.angular_step_deg;
    cos_beam[i] = static_cast<float>(std::cos(deg * kDeg));
    sin_beam[i] = static_cast<float>(std::sin(deg * kDeg));
    beam_deg[i] = static_cast<float>(deg);
    beam_time[i] = static_cast<float>(0.5 * period * i / std::max(1, scan.beams - 1));
  }
  const Rng scan_rng = Rng(seed, "sensors.lms200").fork(stream);
  const int sub = noise.divergence_rays;
  const double half_cone = 0.5 * noise.beam_divergence_deg * kDeg;
  // Sub-rays across the beam cone: along the scan plane for 3 rays (what makes mixed pixels
  // at pillar edges), on a ring for more. Offsets are (along v-ish, along w) per sub-ray.
  const float sub_offset = half_cone > 0.0 ? static_cast<float>(std::tan(0.7 * half_cone)) : 0.0f;
  std::vector<float> sub_p(sub, 0.0f), sub_a(sub, 0.0f);
  for (int k = 1; k < sub; ++k) {
    const double phase =
        sub == 3 ? (k == 1 ? 0.0 : std::numbers::pi) : 2.0 * std::numbers::pi * (k - 1) / (sub - 1);
    sub_p[k] = sub_offset * static_cast<float>(std::cos(phase));
    sub_a[k] = sub == 3 ? 0.0f : sub_offset * static_cast<float>(std::sin(phase));
  }
  const double jitter_sigma = noise.angular_jitter_deg * kDeg;
  const float tmax = static_cast<float>(1.05 * s.max_range);
  const double inv_max_range = 1.0 / s.max_range;
  const double inv_resolution = s.range_resolution > 0.0 ? 1.0 / s.range_resolution : 0.0;
  const Eigen::Matrix3f R_vehicle_mount = s.T_vehicle_mount.linear().cast<float>();
  const Eigen::Vector3f t_vehicle_mount = s.T_vehicle_mount.translation().cast<float>();

  // One random stream per fixed chunk of beams: the same numbers whatever the thread count.
  constexpr std::size_t kChunk = 256;
  auto simulate = [&](std::size_t lo, std::size_t hi) {
    Rng rng = scan_rng.fork(lo / kChunk);
    const std::size_t n = hi - lo;
    std::vector<Ray> rays(n * sub);
    // Two standard normals per beam, drawn in bulk: angular jitter, then range noise.
    std::vector<float> z(2 * n);
    rng.normals(z.data(), z.size());
    const float* range_z = z.data() + n;
    // Directions first, then one vectorised normalisation of all of them.
    Eigen::ArrayXf norm2(n * sub);
    int line = static_cast<int>(lo / scan.beams), i = static_cast<int>(lo % scan.beams);
    for (std::size_t j = 0; j < n; ++j) {
      const Line& L = lines[line];
      const float cb = cos_beam[i], sb = sin_beam[i];
      const Eigen::Vector3f nominal = cb * L.u + sb * L.v;
      const Eigen::Vector3f in_plane = cb * L.v - sb * L.u;  // direction of increasing angle
      // Angular jitter (small angle: a step along the scan plane).
      const float jitter = static_cast<float>(jitter_sigma) * z[j];
      const Eigen::Vector3f d = nominal + jitter * in_plane;
      Ray* r = &rays[j * sub];
      r[0] = {L.origin, d, tmax};
      norm2[static_cast<Eigen::Index>(j * sub)] = d.squaredNorm();
      for (int k = 1; k < sub; ++k) {
        r[k] = {L.origin, d + sub_p[k] * in_plane + sub_a[k] * L.w, tmax};
        norm2[static_cast<Eigen::Index>(j * sub + k)] = r[k].direction.squaredNorm();
      }
      if (++i == scan.beams) {
        i = 0;
        ++line;
      }
    }
    // sqrt and division are exact IEEE operations (rsqrt approximations differ between CPUs).
    const Eigen::ArrayXf inv_norm = norm2.sqrt().inverse();
    for (std::size_t k = 0; k < rays.size(); ++k)
      rays[k].direction *= inv_norm[static_cast<Eigen::Index>(k)];
    std::vector<RayHit> hits;
    scene.castPackets(rays, hits);
    line = static_cast<int>(lo / scan.beams);
    i = static_cast<int>(lo % scan.beams);
    for (std::size_t j = 0; j < n; ++j) {
      LaserReturn& out = scan.returns[lo + j];
      const Line& L = lines[line];
      const int beam = i;
      if (++i == scan.beams) {
        i = 0;
        ++line;
      }
      out.beam_deg = beam_deg[beam];
      out.tilt_deg = L.tilt_deg;
      out.time = L.time + beam_time[beam];
      const RayHit* c = &hits[j * sub];
      const Ray* r = &rays[j * sub];
      out.primitive = c[0].primitive;
      float nearest = RayHit::kNoHit, farthest = -1.0f;
      int first = -1;
      for (int k = 0; k < sub; ++k) {
        if (!c[k].hit()) continue;
        if (first < 0) first = k;
        nearest = std::min(nearest, c[k].range);
        farthest = std::max(farthest, c[k].range);
      }
      if (first < 0) continue;  // nothing within range
      double range = c[0].hit() ? c[0].range : nearest;
      if (sub > 1 && farthest - nearest > noise.mixed_pixel_gap) {
        // Is the spread one surface seen obliquely, or a depth edge inside the beam? Predict
        // each sub-ray's range on the plane of the first hit.
        const Eigen::Vector3f& n_ref = c[first].normal;
        const float plane = n_ref.dot(r[first].direction) * c[first].range;
        bool edge = false;
        for (int k = 0; k < sub && !edge; ++k) {
          if (!c[k].hit()) continue;
          const float denom = n_ref.dot(r[k].direction);
          const double predicted = std::abs(denom) > 1e-6f ? plane / denom : 1e30;
          edge = std::abs(predicted - c[k].range) > noise.mixed_pixel_gap;
        }
        if (edge) {
          // Mixed pixel: the beam straddles a depth edge; the LMS-200 reports a blend
          // weighted by returned light, which falls off with the square of range.
          double wsum = 0.0, wr = 0.0;
          for (int k = 0; k < sub; ++k) {
            if (!c[k].hit()) continue;
            const double rk = c[k].range, w = 1.0 / std::max(rk * rk, 1e-6);
            wsum += w;
            wr += w * rk;
          }
          range = wr / wsum;
          out.flags |= LaserReturn::kMixed;
        }
      }
      const double cos_inc = std::abs(static_cast<double>(c[first].normal.dot(r[0].direction)));
      const double range_frac = range * inv_max_range;
      const double p_drop = std::min(
          1.0, noise.dropout + noise.dropout_incidence * (1.0 - cos_inc) * (1.0 - cos_inc) +
                   noise.dropout_range * range_frac * range_frac);
      // One uniform decides dropout (u < p_drop) and dust (u in the top dust * (1 - p_drop)):
      // the same probabilities as two independent draws, with one draw.
      if (p_drop > 0.0 || noise.dust > 0.0) {
        const double u = rng.uniform();
        if (u < p_drop) {
          out.flags |= LaserReturn::kDropout;
          continue;
        }
        if (u >= 1.0 - noise.dust * (1.0 - p_drop)) {
          range = rng.uniform(s.min_range,
                              std::max(s.min_range, std::min(noise.dust_max_range, range)));
          out.flags |= LaserReturn::kDust;
        }
      }
      const double sigma = noise.range_sigma + noise.range_sigma_per_m * range;
      range += sigma * range_z[j];
      if (inv_resolution > 0.0 && range > 0.0) {
        range = static_cast<double>(static_cast<std::int64_t>(range * inv_resolution + 0.5)) *
                s.range_resolution;
      }
      if (range > s.max_range || range < s.min_range) continue;
      out.range = static_cast<float>(range);
      // The point lies along the nominal beam: the jitter is the sensor's error.
      const float rf = out.range;
      const float cb = cos_beam[beam], sb = sin_beam[beam];
      out.point_mount = rf * Eigen::Vector3f(cb * L.cos_tilt, sb, cb * L.sin_tilt);
      out.point_vehicle = R_vehicle_mount * out.point_mount + t_vehicle_mount;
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
