#include "results/pairs.hpp"

#include <stdexcept>

namespace mineloop::results {

namespace {
bool reachedClassifier(const matcher::PairResult& p) {
  return p.stage == matcher::Stage::kClassifier || p.stage == matcher::Stage::kAccepted;
}
}  // namespace

double rankingScore(const matcher::PairResult& pair) {
  return reachedClassifier(pair) ? pair.probability : -1.0;
}

PairPicks pickPairs(const std::vector<matcher::PairResult>& pairs, const std::vector<bool>& truth) {
  if (pairs.size() != truth.size())
    throw std::invalid_argument("pickPairs: pairs and truth differ in size");
  PairPicks picks;
  const auto P = [&](int k) { return pairs[k].probability; };
  for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
    const matcher::PairResult& p = pairs[k];
    if (!reachedClassifier(p)) continue;
    if (truth[k]) {
      if (p.stage == matcher::Stage::kAccepted &&
          (picks.correct_match < 0 || P(k) > P(picks.correct_match)))
        picks.correct_match = k;
      if (picks.near_miss < 0 || P(k) < P(picks.near_miss)) picks.near_miss = k;
    } else if (picks.hardest_false_positive < 0 || P(k) > P(picks.hardest_false_positive)) {
      picks.hardest_false_positive = k;
    }
  }
  return picks;
}

}  // namespace mineloop::results
