#pragma once
/// The matcher's say in the mapper: a log likelihood ratio per ordered pair of observations,
/// log p(output | same place) / p(output | different places), from the matcher's calibration.
/// Pairs the matcher never scored carry no evidence (0).
#include <cstdint>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "matcher/calibration.hpp"
#include "matcher/matcher.hpp"

namespace mineloop::mapper {

class PairEvidence {
 public:
  /// Sets log LR(current i, earlier j), clamped to [-max_log_lr, max_log_lr].
  void set(int i, int j, double log_lr);
  double logLr(int i, int j) const;  ///< 0 when unset
  std::size_t size() const { return log_lr_.size(); }
  /// Every set pair (i, j, log LR), ordered by (i, j).
  std::vector<std::tuple<int, int, double>> entries() const;
  double maxLogLr() const { return max_log_lr_; }
  void setMaxLogLr(double m) { max_log_lr_ = m; }

 private:
  static std::uint64_t key(int i, int j) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
  }
  std::unordered_map<std::uint64_t, double> log_lr_;
  double max_log_lr_ = 1e300;
};

/// The evidence of every scored pair through the calibration; `degree_of` gives the detected
/// degree of an observation id (the calibration may be per degree). Pairs stopped before the
/// calibration's first compared stage (the degree gate) carry none: the sensing model weighs
/// a degree difference.
PairEvidence evidenceFromScores(const matcher::PairScores& pairs,
                                const matcher::Calibration& calibration,
                                const std::unordered_map<int, int>& degree_of, double max_log_lr);

}  // namespace mineloop::mapper
