#include "sensors/spinning_lidar.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>

#include "common/error.hpp"

namespace mineloop::sensors {
namespace {

void within(const SpinningLidarSettings& s, const char* field, double v, double lo, double hi) {
  if (v >= lo && v <= hi) return;
  std::ostringstream what;
  what << "spinning lidar " << s.model << ": " << field << " = " << v << " is outside [" << lo
       << ", " << hi << "]";
  throw InputError(what.str());
}

}  // namespace

SpinningLidarSettings vlp16() {
  SpinningLidarSettings s;
  s.model = "vlp16";
  // Laser ids 0..15 in firing order; elevations interleaved (VLP-16 user manual, Table 9-1).
  s.elevations_deg = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  s.rate_hz = 10.0;
  s.sequence_period_s = 55.296e-6;
  s.beam_interval_s = 2.304e-6;
  s.noise.range_sigma = 0.015;  // "typical accuracy +-3 cm": taken as 2 sigma
  s.noise.range_resolution = 0.002;
  s.noise.dropout = 0.001;
  s.noise.min_range = 0.5;
  s.noise.max_range = 100.0;
  return s;
}

SpinningLidarSettings os1_64() {
  SpinningLidarSettings s;
  s.model = "os1_64";
  for (int k = 0; k < 64; ++k) s.elevations_deg.push_back(-22.5 + 45.0 * k / 63.0);
  s.rate_hz = 10.0;
  s.sequence_period_s = 0.0;
  s.beam_interval_s = 0.0;
  s.columns = 1024;
  s.noise.range_sigma = 0.015;  // "precision +-1.5 to 5 cm" at short range: 1.5 cm 1-sigma
  s.noise.range_resolution = 0.001;
  s.noise.dropout = 0.001;
  s.noise.min_range = 0.3;
  s.noise.max_range = 120.0;
  return s;
}

SpinningLidarSettings spinningLidarPreset(const std::string& model) {
  if (model == "vlp16") return vlp16();
  if (model == "os1_64") return os1_64();
  throw InputError("unknown spinning lidar '" + model + "' (known: vlp16, os1_64)");
}

const std::vector<std::string>& spinningLidarModels() {
  static const std::vector<std::string> models = {"vlp16", "os1_64"};
  return models;
}

std::vector<ParamDecl> spinningLidarParams(const std::string& model) {
  using T = ParamDecl::Type;
  const SpinningLidarSettings p = spinningLidarPreset(model);
  return {
      {"rate_hz", T::kFloat, "Hz", p.rate_hz, 5.0, 20.0, "Rotations per second"},
      {"range_sigma", T::kFloat, "m", p.noise.range_sigma, 0.0, 0.5,
       "1-sigma Gaussian range noise (0: off)"},
      {"dropout", T::kFloat, "", p.noise.dropout, 0.0, 1.0, "Probability of no return"},
      {"range_resolution", T::kFloat, "m", p.noise.range_resolution, 0.0, 0.1,
       "Range quantization (0: none)"},
      {"min_range", T::kFloat, "m", p.noise.min_range, 0.0, 10.0, "Nearer returns are dropped"},
      {"max_range", T::kFloat, "m", p.noise.max_range, 1.0, 300.0,
       "Farther surfaces give no return"},
  };
}

SpinningLidarSettings spinningLidarSettings(const std::string& model, const ParamValues& v) {
  SpinningLidarSettings s = spinningLidarPreset(model);
  s.rate_hz = v.get("rate_hz");
  s.noise.range_sigma = v.get("range_sigma");
  s.noise.dropout = v.get("dropout");
  s.noise.range_resolution = v.get("range_resolution");
  s.noise.min_range = v.get("min_range");
  s.noise.max_range = v.get("max_range");
  validate(s);
  return s;
}

void validate(const SpinningLidarSettings& s) {
  if (s.elevations_deg.empty() || s.elevations_deg.size() > 256)
    throw InputError("spinning lidar " + s.model + ": elevations_deg needs 1 to 256 beams");
  for (double e : s.elevations_deg) within(s, "elevations_deg", e, -90.0, 90.0);
  if (!s.azimuth_offsets_deg.empty() && s.azimuth_offsets_deg.size() != s.elevations_deg.size())
    throw InputError("spinning lidar " + s.model +
                     ": azimuth_offsets_deg needs one value per beam or none");
  within(s, "rate_hz", s.rate_hz, 1.0, 50.0);
  within(s, "noise.range_sigma", s.noise.range_sigma, 0.0, 1.0);
  within(s, "noise.dropout", s.noise.dropout, 0.0, 1.0);
  within(s, "noise.range_resolution", s.noise.range_resolution, 0.0, 0.1);
  within(s, "noise.min_range", s.noise.min_range, 0.0, 10.0);
  within(s, "noise.max_range", s.noise.max_range, s.noise.min_range + 0.1, 1000.0);
  if (s.sequence_period_s > 0.0) {
    within(s, "sequence_period_s", s.sequence_period_s, 1e-7, 0.01);
    within(s, "beam_interval_s", s.beam_interval_s, 0.0,
           s.sequence_period_s / static_cast<double>(s.elevations_deg.size()));
  } else {
    within(s, "columns", s.columns, 16, 65536);
  }
}

SpinningLidar::SpinningLidar(SpinningLidarSettings settings) : s_(std::move(settings)) {
  validate(s_);
  const double period = 1.0 / s_.rate_hz, deg = std::numbers::pi / 180.0;
  const bool sequential = s_.sequence_period_s > 0.0;
  columns_ = sequential ? static_cast<int>(std::floor(period / s_.sequence_period_s + 1e-9))
                        : s_.columns;
  const double column_period = sequential ? s_.sequence_period_s : period / columns_;
  const std::size_t beams = s_.elevations_deg.size();
  std::vector<std::uint16_t> ring(beams, 0);  // rank by elevation (ties by firing order)
  for (std::size_t b = 0; b < beams; ++b) {
    for (std::size_t o = 0; o < beams; ++o) {
      const double eb = s_.elevations_deg[b], eo = s_.elevations_deg[o];
      ring[b] = static_cast<std::uint16_t>(ring[b] + (eo < eb || (eo == eb && o < b)));
    }
  }
  firings_.reserve(static_cast<std::size_t>(columns_) * beams);
  for (int c = 0; c < columns_; ++c) {
    for (std::size_t b = 0; b < beams; ++b) {
      // A beam's azimuth is where the head points when it fires: the rotation is continuous,
      // so the VLP-16's beams of one sequence fan out by 2.304 us of turn each.
      const double t = c * column_period + (sequential ? b * s_.beam_interval_s : 0.0);
      const double offset = s_.azimuth_offsets_deg.empty() ? 0.0 : s_.azimuth_offsets_deg[b];
      const double az = 2.0 * std::numbers::pi * s_.rate_hz * t + offset * deg;
      const double el = s_.elevations_deg[b] * deg;
      firings_.push_back({t,
                          Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)),
                                          static_cast<float>(std::cos(el) * std::sin(az)),
                                          static_cast<float>(std::sin(el))),
                          ring[b]});
    }
  }
}

}  // namespace mineloop::sensors
