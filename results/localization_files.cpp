#include "results/localization_files.hpp"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "common/fixed.hpp"

namespace mineloop::results {

const std::vector<std::string>& localizationColumns() {
  static const std::vector<std::string> c = {
      "arrival",        "id",         "degree",       "live_hypotheses", "branches",
      "contradictions", "pruned",     "edge_dropped", "truth_rank",      "truth_posterior",
      "top_place",      "true_place", "top_right",    "final_place"};
  return c;
}

std::string localizationCsv(const LocalizationGrade& g) {
  std::ostringstream out;
  const std::vector<std::string>& cols = localizationColumns();
  for (std::size_t k = 0; k < cols.size(); ++k) out << (k ? "," : "") << cols[k];
  out << '\n';
  for (const LocalizationRow& r : g.rows)
    out << r.arrival << ',' << r.id << ',' << r.degree << ',' << r.step.live << ','
        << r.step.branches << ',' << r.step.contradictions << ','
        << r.step.pruned_ratio + r.step.pruned_count << ',' << (r.step.edge_dropped ? 1 : 0) << ','
        << r.truth_rank << ',' << fixed(r.truth_posterior, 9) << ',' << r.top_place << ','
        << r.true_place << ',' << (r.top_right ? 1 : 0) << ',' << r.final_place << '\n';
  return out.str();
}

namespace {

nlohmann::json idOrNull(const LocalizationGrade& g, int arrival) {
  return arrival < 0 ? nlohmann::json() : nlohmann::json(g.rows[arrival].id);
}

}  // namespace

nlohmann::json localizationJson(const LocalizationGrade& g) {
  std::vector<int> delays;
  nlohmann::json per_closure = nlohmann::json::array();
  for (const ClosureDelay& c : g.closures) {
    per_closure.push_back({c.id, c.delay() < 0 ? nlohmann::json() : nlohmann::json(c.delay())});
    if (c.delay() >= 0) delays.push_back(c.delay());
  }
  std::sort(delays.begin(), delays.end());
  nlohmann::json settle = nlohmann::json::object();
  if (!delays.empty()) {
    settle["mean"] =
        std::accumulate(delays.begin(), delays.end(), 0.0) / static_cast<double>(delays.size());
    settle["median"] = delays[delays.size() / 2];
    settle["max"] = delays.back();
  }
  int right = 0, dropped = 0, max_live = 0;
  for (const LocalizationRow& r : g.rows) {
    right += r.top_right;
    dropped += r.step.edge_dropped;
    max_live = std::max(max_live, r.step.live);
  }
  return {{"arrivals", g.rows.size()},
          {"truth_on_top", g.truth_on_top},
          {"truth_rank", g.truth_rank},
          {"truth_posterior", g.truth_posterior},
          {"truth_lost_at", idOrNull(g, g.truth_lost_at)},
          {"truth_contradicted_at", idOrNull(g, g.truth_contradicted_at)},
          {"false_merges", g.false_merges},
          {"missed_merges", g.missed_merges},
          {"places", g.places},
          {"true_places", g.true_places},
          {"arrivals_placed_right", right},
          {"edges_dropped", dropped},
          {"max_live_hypotheses", max_live},
          {"closures", g.closures.size()},
          {"closures_settled", delays.size()},
          {"arrivals_to_settle", settle},
          {"closure_delays", per_closure}};
}

nlohmann::json localizationTimingJson(const std::vector<double>& seconds) {
  const double total = std::accumulate(seconds.begin(), seconds.end(), 0.0);
  const double mx = seconds.empty() ? 0.0 : *std::max_element(seconds.begin(), seconds.end());
  return {{"total", total},
          {"per_arrival_mean", seconds.empty() ? 0.0 : total / static_cast<double>(seconds.size())},
          {"per_arrival_max", mx}};
}

}  // namespace mineloop::results
