#include "mapper/evidence.hpp"

#include <algorithm>
#include <cmath>

namespace mineloop::mapper {

void PairEvidence::set(int i, int j, double log_lr) {
  log_lr_[key(i, j)] = std::clamp(log_lr, -max_log_lr_, max_log_lr_);
}

double PairEvidence::logLr(int i, int j) const {
  const auto it = log_lr_.find(key(i, j));
  return it == log_lr_.end() ? 0.0 : it->second;
}

std::vector<std::tuple<int, int, double>> PairEvidence::entries() const {
  std::vector<std::tuple<int, int, double>> out;
  for (const auto& [k, v] : log_lr_)
    out.emplace_back(static_cast<std::int32_t>(k >> 32), static_cast<std::int32_t>(k & 0xffffffffu),
                     v);
  std::sort(out.begin(), out.end());
  return out;
}

PairEvidence evidenceFromScores(const matcher::PairScores& pairs,
                                const matcher::Calibration& calibration,
                                const std::unordered_map<int, int>& degree_of, double max_log_lr) {
  PairEvidence e;
  e.setMaxLogLr(max_log_lr);
  for (const matcher::PairScore& p : pairs) {
    // A pair the matcher's degree gate stopped (detected degrees differ) carries no evidence:
    // whether one place was seen with two degrees is the sensing model's to weigh (eq. 1),
    // and the gate's "never" would count a detection error as proof of two places.
    if (p.stage < calibration.first_compared) continue;
    const auto d = degree_of.find(p.i);
    const double lr =
        matcher::logLikelihoodRatio(calibration, p, d == degree_of.end() ? 0 : d->second);
    e.set(p.i, p.j, lr);
  }
  return e;
}

}  // namespace mineloop::mapper
