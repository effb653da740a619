#include "results/grade_json.hpp"

namespace mineloop::results {

nlohmann::json funnelJson(const Funnel& funnel) {
  nlohmann::json f = nlohmann::json::array();
  for (const FunnelRow& r : funnel)
    f.push_back({{"stage", r.stage}, {"incorrect", r.incorrect}, {"correct", r.correct}});
  return f;
}

nlohmann::json perDegreeJson(const std::map<int, Funnel>& per_degree) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [d, f] : per_degree) j[std::to_string(d)] = funnelJson(f);
  return j;
}

nlohmann::json gradeJson(const Grade& g, bool has_operating_point) {
  nlohmann::json j;
  j["funnel"] = funnelJson(g.funnel);
  j["per_degree"] = perDegreeJson(g.per_degree);
  j["positives"] = g.curves.positives;
  j["negatives"] = g.curves.negatives;
  j["positive_ratio"] = g.positive_ratio;
  j["roc_auc"] = g.curves.roc_auc;
  j["pr_auc"] = g.curves.pr_auc;
  j["max_f1"] = g.max_f1;
  j["max_f1_threshold"] = g.max_f1_threshold;
  j["recall_at_100_precision"] = g.recall_at_full_precision;
  j["precision_at_100_recall"] = g.precision_at_full_recall;
  j["recall_at_1"] = g.recall_at_1;
  j["queries"] = g.queries;
  const OperatingPoint& o = g.operating_point;
  j["operating_point"] = has_operating_point
                             ? nlohmann::json{{"tp", o.tp},
                                              {"fp", o.fp},
                                              {"fn", o.fn},
                                              {"tn", o.tn},
                                              {"precision", o.precision},
                                              {"recall", o.recall}}
                             : nlohmann::json();
  if (g.transform) {
    const TransformError& t = *g.transform;
    j["transform_error"] = {{"pairs", t.pairs},
                            {"translation_median_m", t.translation_median_m},
                            {"translation_p95_m", t.translation_p95_m},
                            {"rotation_median_deg", t.rotation_median_deg},
                            {"rotation_p95_deg", t.rotation_p95_deg}};
  } else {
    j["transform_error"] = nullptr;
  }
  return j;
}

nlohmann::json timePerPairJson(double seconds, std::size_t pairs, std::size_t queries) {
  return {{"total", seconds},
          {"per_pair", pairs > 0 ? seconds / pairs : 0.0},
          {"per_query", queries > 0 ? seconds / queries : 0.0}};
}

}  // namespace mineloop::results
