// From a chunk's hits to its returns: mixed pixels, dropout and dust, range noise and
// quantization, points. Each pass runs over every beam of the chunk; only the random draws,
// whose order defines the stream, are sequential. The arithmetic of every beam is the same,
// operation for operation, as evaluating the noise model (README.md) on that beam alone.
#include <algorithm>
#include <cmath>

#include "sensors/lms200_chunk.hpp"

namespace mineloop::sensors::detail {

void ChunkSimulator::reduce(std::size_t lo, Eigen::Index n, Rng& rng, LaserReturn* returns) {
  baseRanges(n);
  dropoutProbabilities(n);
  drawNoise(n, rng);
  writeReturns(lo, n, returns);
}

void ChunkSimulator::baseRanges(Eigen::Index n) {
  std::fill_n(flags_.begin(), n, LaserReturn::kNone);
  const int sub = t_.sub;
  const float *range = hits_.range.data(), *nearest = nearest_.data();
  const std::uint32_t* primitive = hits_.primitive.data();
  const float *nx = n_ref_[0].data(), *ny = n_ref_[1].data(), *nz = n_ref_[2].data();
  const float *dx = rays_.dir_x.data(), *dy = rays_.dir_y.data(), *dz = rays_.dir_z.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index q0 = j * sub;
    // The centre ray's range, or the nearest sub-ray's when the centre ray missed.
    range_[j] = primitive[q0] != RayHit::kNoPrimitive ? range[q0] : nearest[j];
    const Eigen::Vector3f n_ref(nx[j], ny[j], nz[j]), centre(dx[q0], dy[q0], dz[q0]);
    cos_inc_[j] = std::abs(static_cast<double>(n_ref.dot(centre)));
  }
  if (t_.sub == 1) return;
  const double gap = t_.s.noise.mixed_pixel_gap;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (first_[static_cast<std::size_t>(j)] < 0 || !(farthest_[j] - nearest_[j] > gap)) continue;
    if (!straddlesEdge(j)) continue;
    range_[j] = blendedRange(j);
    flags_[static_cast<std::size_t>(j)] |= LaserReturn::kMixed;
  }
}

bool ChunkSimulator::straddlesEdge(Eigen::Index j) const {
  // Is the spread one surface seen obliquely, or a depth edge inside the beam? Predict each
  // sub-ray's range on the plane of the first hit.
  const Eigen::Vector3f n_ref(n_ref_[0][j], n_ref_[1][j], n_ref_[2][j]);
  const Eigen::Index q0 = j * t_.sub, qf = q0 + first_[static_cast<std::size_t>(j)];
  const float plane = n_ref.dot(rays_.direction(qf)) * hits_.range[qf];
  for (Eigen::Index q = q0; q < q0 + t_.sub; ++q) {
    if (!hits_.hit(q)) continue;
    const float denom = n_ref.dot(rays_.direction(q));
    const double predicted = std::abs(denom) > 1e-6f ? plane / denom : 1e30;
    if (std::abs(predicted - hits_.range[q]) > t_.s.noise.mixed_pixel_gap) return true;
  }
  return false;
}

double ChunkSimulator::blendedRange(Eigen::Index j) const {
  // Mixed pixel: the beam straddles a depth edge; the LMS-200 reports a blend weighted by
  // returned light, which falls off with the square of range (Ye & Borenstein 2002).
  double wsum = 0.0, wr = 0.0;
  for (Eigen::Index q = j * t_.sub; q < (j + 1) * t_.sub; ++q) {
    if (!hits_.hit(q)) continue;
    const double rk = hits_.range[q], w = 1.0 / std::max(rk * rk, 1e-6);
    wsum += w;
    wr += w * rk;
  }
  return wr / wsum;
}

void ChunkSimulator::dropoutProbabilities(Eigen::Index n) {
  // Dark, wet coal returns little light at grazing incidence and at long range.
  const LaserNoise& noise = t_.s.noise;
  const double base = noise.dropout, incidence = noise.dropout_incidence;
  const double at_range = noise.dropout_range, inv_max_range = t_.inv_max_range;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double c = cos_inc_[j], range_frac = range_[j] * inv_max_range;
    p_drop_[j] = std::min(
        1.0, base + incidence * (1.0 - c) * (1.0 - c) + at_range * range_frac * range_frac);
  }
}

void ChunkSimulator::drawNoise(Eigen::Index n, Rng& rng) {
  // Settings and arrays in locals: the uint8 stores below may alias anything.
  const LaserSettings& s = t_.s;
  const double dust = s.noise.dust, dust_max_range = s.noise.dust_max_range;
  const double sigma0 = s.noise.range_sigma, sigma_per_m = s.noise.range_sigma_per_m;
  const double inv_resolution = t_.inv_resolution, resolution = s.range_resolution;
  const double min_range = s.min_range, max_range = s.max_range;
  const int* first = first_.data();
  const double *ranges = range_.data(), *p_drops = p_drop_.data();
  const float* range_z = z_.data() + n;  // the second normal of each beam
  std::uint8_t *flags = flags_.data(), *valid = valid_.data();
  float* rf = rf_.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    valid[j] = 0;
    rf[j] = 0.0f;
    if (first[j] < 0) continue;  // nothing within range: no draw
    double range = ranges[j];
    const double p_drop = p_drops[j];
    // One uniform decides dropout (u < p_drop) and dust (u in the top dust * (1 - p_drop)):
    // the same probabilities as two independent draws, with one draw.
    if (p_drop > 0.0 || dust > 0.0) {
      const double u = rng.uniform();
      if (u < p_drop) {
        flags[j] |= LaserReturn::kDropout;
        continue;
      }
      if (u >= 1.0 - dust * (1.0 - p_drop)) {
        range = rng.uniform(min_range, std::max(min_range, std::min(dust_max_range, range)));
        flags[j] |= LaserReturn::kDust;
      }
    }
    const double sigma = sigma0 + sigma_per_m * range;
    range += sigma * range_z[j];
    if (inv_resolution > 0.0 && range > 0.0) {
      range =
          static_cast<double>(static_cast<std::int64_t>(range * inv_resolution + 0.5)) * resolution;
    }
    if (range > max_range || range < min_range) continue;
    valid[j] = 1;
    rf[j] = static_cast<float>(range);
  }
}

void ChunkSimulator::points(const ScanLine& L, int beam, Eigen::Index j, Eigen::Index len) {
  // The point lies along the nominal beam (the jitter is the sensor's error):
  //   mount = rf (cb cos_tilt, sb, cb sin_tilt), vehicle = R mount + t,
  // with Eigen's order for the 3x3 product: R(i,0) x + (R(i,1) y + R(i,2) z).
  const Eigen::Map<const Eigen::ArrayXf> cb(t_.cos_beam.data() + beam, len);
  const Eigen::Map<const Eigen::ArrayXf> sb(t_.sin_beam.data() + beam, len);
  const auto rf = rf_.segment(j, len);
  auto x = pm_[0].segment(j, len), y = pm_[1].segment(j, len), z = pm_[2].segment(j, len);
  x = rf * (cb * L.cos_tilt);
  y = rf * sb;
  z = rf * (cb * L.sin_tilt);
  const Eigen::Matrix3f& R = t_.R_vehicle_mount;
  for (int i = 0; i < 3; ++i) {
    pv_[i].segment(j, len) = (R(i, 0) * x + (R(i, 1) * y + R(i, 2) * z)) + t_.t_vehicle_mount[i];
  }
}

void ChunkSimulator::writeReturns(std::size_t lo, Eigen::Index n, LaserReturn* returns) {
  // Plain pointers, read once: a store of the uint8 flags may alias anything, and the
  // compiler would reload every array's address after it.
  const std::uint8_t* flags = flags_.data();
  const std::uint8_t* valid = valid_.data();
  const std::uint32_t* primitive = hits_.primitive.data();
  const float *rf = rf_.data(), *pm[3], *pv[3];
  for (int a = 0; a < 3; ++a) {
    pm[a] = pm_[a].data();
    pv[a] = pv_[a].data();
  }
  const int sub = t_.sub;
  Eigen::Index j = 0;
  int line = static_cast<int>(lo / t_.beams), beam = static_cast<int>(lo % t_.beams);
  while (j < n) {  // line by line: the points need the line's tilt
    const Eigen::Index len = std::min<Eigen::Index>(n - j, t_.beams - beam);
    const ScanLine& L = t_.lines[line];
    points(L, beam, j, len);
    const float* beam_deg = t_.beam_deg.data() + beam;
    const float* beam_time = t_.beam_time.data() + beam;
    for (Eigen::Index i = 0; i < len; ++i, ++j) {
      LaserReturn r;
      r.beam_deg = beam_deg[i];
      r.tilt_deg = L.tilt_deg;
      r.time = L.time + beam_time[i];
      r.flags = flags[j];
      r.primitive = primitive[j * sub];
      if (valid[j]) {
        r.range = rf[j];
        r.point_mount = {pm[0][j], pm[1][j], pm[2][j]};
        r.point_vehicle = {pv[0][j], pv[1][j], pv[2][j]};
      }
      returns[lo + static_cast<std::size_t>(j)] = r;
    }
    beam = 0;
    ++line;
  }
}

}  // namespace mineloop::sensors::detail
