#include "results/curves.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace mineloop::results {

RankingCurves rankingCurves(const std::vector<double>& scores, const std::vector<bool>& labels) {
  if (scores.size() != labels.size())
    throw std::invalid_argument("rankingCurves: scores and labels differ in size");
  RankingCurves c;
  for (const bool l : labels) (l ? c.positives : c.negatives)++;
  if (c.positives == 0 || c.negatives == 0) return c;

  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Descending score; the index breaks ties so that the order does not depend on the sort.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scores[a] != scores[b] ? scores[a] > scores[b] : a < b;
  });

  const double P = c.positives, N = c.negatives;
  int tp = 0, fp = 0;
  c.roc.push_back({scores[order.front()], 0.0, 0.0});
  double prev_recall = 0.0;
  for (std::size_t k = 0; k < order.size();) {
    const double s = scores[order[k]];
    for (; k < order.size() && scores[order[k]] == s; ++k) (labels[order[k]] ? tp : fp)++;
    const double tpr = tp / P, fpr = fp / N;
    const CurvePoint& last = c.roc.back();
    c.roc_auc += (fpr - last.x) * (tpr + last.y) / 2.0;
    c.roc.push_back({s, fpr, tpr});
    const double precision = static_cast<double>(tp) / (tp + fp);
    c.pr_auc += (tpr - prev_recall) * precision;
    prev_recall = tpr;
    c.pr.push_back({s, tpr, precision});
  }
  return c;
}

}  // namespace mineloop::results
