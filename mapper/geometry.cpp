#include "mapper/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "mapper/settings.hpp"

namespace mineloop::mapper {

double logLoopRatio(const Eigen::Vector2d& place_position, double place_odometer,
                    const Arrival& a, const MapperSettings& s) {
  if (s.loop_sigma_rel <= 0.0 || !a.position.allFinite() || !place_position.allFinite())
    return 0.0;
  const double pi = std::numbers::pi;
  const double sigma =
      std::max(s.loop_sigma_min, s.loop_sigma_rel * std::max(0.0, a.odometer - place_odometer));
  const double r2 = (a.position - place_position).squaredNorm();
  // N2(r; sigma) / (1 / (pi R^2)), then the outlier mixture: log((1 - e) x + e).
  const double log_inlier = -0.5 * r2 / (sigma * sigma) - std::log(2.0 * pi * sigma * sigma) +
                            std::log(pi * s.loop_range * s.loop_range);
  const double e = s.loop_outlier;
  if (e <= 0.0) return log_inlier;
  const double a1 = std::log1p(-e) + log_inlier, a2 = std::log(e);
  const double m = std::max(a1, a2);
  return m + std::log(std::exp(a1 - m) + std::exp(a2 - m));
}

std::vector<LoopSample> loopSamples(const std::vector<Arrival>& arrivals,
                                    const std::vector<int>& junction) {
  std::vector<LoopSample> out;
  std::map<int, std::size_t> last;  // junction -> its latest arrival
  for (std::size_t t = 0; t < arrivals.size() && t < junction.size(); ++t) {
    if (junction[t] < 0) continue;
    const auto it = last.find(junction[t]);
    if (it != last.end()) {
      const Arrival &a = arrivals[it->second], &b = arrivals[t];
      if (a.position.allFinite() && b.position.allFinite())
        out.push_back({(b.position - a.position).norm(), b.odometer - a.odometer});
    }
    last[junction[t]] = t;
  }
  return out;
}

double calibrateLoopDrift(const std::vector<LoopSample>& loops, double min_path) {
  double sum = 0.0;
  int n = 0;
  for (const LoopSample& l : loops) {
    if (l.path < min_path) continue;
    sum += (l.residual / l.path) * (l.residual / l.path);
    ++n;
  }
  return n == 0 ? 0.0 : std::sqrt(sum / (2.0 * n));
}

}  // namespace mineloop::mapper
