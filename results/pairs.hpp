#pragma once
/// The pairs a report shows as overlays: a correct match, the hardest false positive and a
/// near miss, picked from the pipeline's results and the truth.
#include <vector>

#include "matcher/compare.hpp"

namespace mineloop::results {

struct PairPicks {
  int correct_match = -1;           ///< accepted true match with the highest P (-1: none)
  int hardest_false_positive = -1;  ///< non-match with the highest P among those that reached
                                    ///< the classifier (accepted or not)
  int near_miss = -1;               ///< true match with the lowest P among those that reached
                                    ///< the classifier (the first one it drops, if any)
};

/// Indices into `pairs`; `truth[k]` labels pairs[k]. Ties go to the lower index.
PairPicks pickPairs(const std::vector<matcher::PairResult>& pairs, const std::vector<bool>& truth);

/// The score a pair gets in the ranking curves: P for pairs that reached the classifier, -1
/// (below every P) for pairs an earlier stage rejected.
double rankingScore(const matcher::PairResult& pair);

}  // namespace mineloop::results
