#pragma once
/// The multi-hypothesis topological mapper (Tully et al. 2009; Ranganathan and Dellaert 2006
/// for the posterior over maps): at each arrival every live hypothesis is expanded into "a new
/// place" and every consistent "place p, arrival corridor matched to corridor c of p"; the
/// branches of all hypotheses are weighed (prior, matcher, odometry, headings), normalised
/// together, pruned to a ratio of the best and to at most K, best first, ties broken by the map
/// itself. Simulator-free: it sees arrivals and the matcher's evidence only.
#include <vector>

#include "mapper/arrival.hpp"
#include "mapper/evidence.hpp"
#include "mapper/hypothesis.hpp"
#include "mapper/settings.hpp"

namespace mineloop::mapper {

/// What one arrival did to the hypothesis set (all counts, reproducible).
struct StepReport {
  int expanded = 0;        ///< hypotheses expanded
  int branches = 0;        ///< consistent branches weighed
  int contradictions = 0;  ///< (place, explanation) options dropped as inconsistent
  int merged = 0;          ///< branches that were a map already held (summed into it)
  int pruned_ratio = 0, pruned_count = 0;
  int live = 0;  ///< hypotheses kept
  /// No hypothesis had a consistent branch: the corridor left by was dropped for this
  /// arrival (no edge recorded), as a robot must go on mapping.
  bool edge_dropped = false;
};

class Mapper {
 public:
  /// `evidence` must outlive the mapper. std::invalid_argument when the sensing rates are
  /// not calibrated (negative).
  Mapper(const MapperSettings& settings, const PairEvidence& evidence);

  StepReport add(const Arrival& arrival);  ///< arrivals in time order

  /// Live hypotheses, best first; posteriors sum to 1.
  const std::vector<Hypothesis>& hypotheses() const { return hypotheses_; }
  const std::vector<Arrival>& arrivals() const { return arrivals_; }
  const MapperSettings& settings() const { return settings_; }

 private:
  MapperSettings settings_;
  const PairEvidence* evidence_;
  std::vector<Arrival> arrivals_;
  std::vector<Hypothesis> hypotheses_;
};

/// Orders hypotheses best first: higher posterior, then the smaller (place, code) sequence.
bool betterHypothesis(const Hypothesis& a, const Hypothesis& b);

}  // namespace mineloop::mapper
