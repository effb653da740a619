#include "results/grading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "results/pair_files.hpp"

namespace mineloop::results {
namespace {

/// Nearest-rank quantile q of `v` (0 when empty).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(std::ceil(q * v.size()));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

/// Max F1, recall at precision 1 and precision at recall 1, from the PR curve's steps.
void prFigures(const RankingCurves& c, Grade& g) {
  for (const CurvePoint& p : c.pr) {
    const double f1 = p.x + p.y > 0.0 ? 2.0 * p.x * p.y / (p.x + p.y) : 0.0;
    if (f1 > g.max_f1) g.max_f1 = f1, g.max_f1_threshold = p.threshold;
    if (p.y == 1.0) g.recall_at_full_precision = std::max(g.recall_at_full_precision, p.x);
    if (p.x == 1.0 && g.precision_at_full_recall == 0.0) g.precision_at_full_recall = p.y;
  }
}

/// Recall@1: for each source with a true match, is its top-scored target one? Tied top scores
/// count as a hit only when every tied target is a true match (no credit for luck).
void recallAtOne(const std::vector<std::vector<double>>& score, const PairTruth& t, Grade& g) {
  const std::size_t n = t.ids.size();
  int hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bool any = false;
    double top = -INFINITY;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      any = any || t.correct[i][j];
      top = std::max(top, score[i][j]);
    }
    if (!any) continue;
    ++g.queries;
    bool hit = true;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && score[i][j] == top && !t.correct[i][j]) hit = false;
    hits += hit;
  }
  g.recall_at_1 = g.queries > 0 ? static_cast<double>(hits) / g.queries : 0.0;
}

}  // namespace

Eigen::Isometry3d trueTransform(const PairTruth& truth, std::size_t i, std::size_t j) {
  return truth.T_world_node.at(j).inverse(Eigen::Isometry) * truth.T_world_node.at(i);
}

Funnel funnelOf(const std::vector<int>& stopped, const std::vector<std::string>& stages,
                const std::vector<bool>& labels) {
  Funnel f(stages.size() + 1);
  f[0].stage = "original";
  for (std::size_t r = 0; r < stages.size(); ++r) f[r + 1].stage = stages[r];
  for (std::size_t k = 0; k < stopped.size(); ++k) {
    // A pair that stopped at stage s remains after the rows 0..s (row r is stage r - 1).
    const int last = std::min<int>(stopped[k], static_cast<int>(stages.size()));
    for (int r = 0; r <= last; ++r) (labels[k] ? f[r].correct : f[r].incorrect)++;
  }
  return f;
}

Grade gradePairs(const matcher::PairScores& pairs, const std::vector<std::string>& stages,
                 const PairTruth& t, bool transforms_as_written) {
  const std::size_t n = t.ids.size();
  std::map<int, std::size_t> pos;
  for (std::size_t k = 0; k < n; ++k) pos[t.ids[k]] = k;
  Grade g;
  std::vector<double> scores;
  std::vector<bool> labels;
  std::vector<int> stopped;
  scores.reserve(pairs.size());
  stopped.reserve(pairs.size());
  std::vector<std::vector<double>> by_query(n, std::vector<double>(n, -INFINITY));
  std::map<int, std::pair<std::vector<int>, std::vector<bool>>> by_degree;
  std::vector<double> dt, dr;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t i = pos.at(pairs.i(k)), j = pos.at(pairs.j(k));
    const bool truth = t.correct[i][j] != 0, accepted = pairs.accepted(k);
    scores.push_back(pairs.score(k));
    labels.push_back(truth);
    stopped.push_back(pairs.stage(k));
    by_query[i][j] = pairs.score(k);
    auto& d = by_degree[t.degree.at(i)];
    d.first.push_back(pairs.stage(k));
    d.second.push_back(truth);
    OperatingPoint& o = g.operating_point;
    (accepted ? (truth ? o.tp : o.fp) : (truth ? o.fn : o.tn))++;
    if (accepted && truth && pairs.hasTransform(k) && !t.T_world_node.empty()) {
      // Where the source node lands in the target's frame, against where it is; the angle of
      // R_true^T R_estimated.
      const Eigen::Isometry3d T = transforms_as_written
                                      ? asWrittenInScores(*pairs[k].T_target_source)
                                      : *pairs[k].T_target_source;
      const Eigen::Isometry3d T_true = trueTransform(t, i, j);
      dt.push_back((T.translation() - T_true.translation()).norm());
      const Eigen::Matrix3d R = T_true.linear().transpose() * T.linear();
      dr.push_back(Eigen::AngleAxisd(R).angle() * 180.0 / std::numbers::pi);
    }
  }
  g.funnel = funnelOf(stopped, stages, labels);
  for (const auto& [degree, d] : by_degree) g.per_degree[degree] = funnelOf(d.first, stages, d.second);
  g.curves = rankingCurves(scores, labels);
  prFigures(g.curves, g);
  recallAtOne(by_query, t, g);
  OperatingPoint& o = g.operating_point;
  o.precision = o.tp + o.fp > 0 ? static_cast<double>(o.tp) / (o.tp + o.fp) : 0.0;
  o.recall = o.tp + o.fn > 0 ? static_cast<double>(o.tp) / (o.tp + o.fn) : 0.0;
  g.positive_ratio =
      g.curves.negatives > 0 ? static_cast<double>(g.curves.positives) / g.curves.negatives : 0.0;
  if (!dt.empty())
    g.transform = TransformError{static_cast<int>(dt.size()), quantile(dt, 0.5),
                                 quantile(dt, 0.95), quantile(dr, 0.5), quantile(dr, 0.95)};
  return g;
}

}  // namespace mineloop::results
