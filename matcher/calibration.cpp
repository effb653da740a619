#include "matcher/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "common/json_fields.hpp"
#include "matcher/matcher.hpp"

namespace mineloop::matcher {
namespace {

double logit(double p) {
  return std::log(p) - std::log1p(-p);
}

/// log of p(category | correct) / p(category | incorrect), each smoothed by 1/2 per category.
double countsLogLr(const StageCounts& in, const StageCounts& total, int categories) {
  const double half = 0.5;
  return std::log((in.correct + half) / (total.correct + half * categories)) -
         std::log((in.incorrect + half) / (total.incorrect + half * categories));
}

}  // namespace

double logLikelihoodRatio(const Calibration& c, const PairScore& pair, int degree) {
  if (pair.stage < c.first_compared) return -std::numeric_limits<double>::infinity();
  auto it = c.degrees.find(degree);
  if (it == c.degrees.end()) it = c.degrees.find(0);
  if (it == c.degrees.end()) return 0.0;
  const DegreeCalibration& d = it->second;
  StageCounts total = d.scored;
  for (const StageCounts& s : d.stopped) {
    total.correct += s.correct;
    total.incorrect += s.incorrect;
  }
  const int categories = static_cast<int>(d.stopped.size()) + 1;
  const int k = pair.stage - c.first_compared;
  if (pair.stage < c.scored_from && k < static_cast<int>(d.stopped.size()))
    return countsLogLr(d.stopped[k], total, categories);
  // A scored pair: LR(category "scored") x LR(score | scored).
  const double reached = countsLogLr(d.scored, total, categories);
  if (!(d.base_rate > 0.0 && d.base_rate < 1.0)) return reached;  // one class only: no say
  if (d.platt) return reached + d.a * pair.score + d.b - logit(d.base_rate);
  const double eps = 1e-12;
  const double p = std::min(1.0 - eps, std::max(eps, pair.score));
  return reached + logit(p) - logit(d.base_rate);
}

std::pair<double, double> fitPlatt(const std::vector<std::pair<double, bool>>& scored) {
  double n_pos = 0.0, n_neg = 0.0;
  for (const auto& s : scored) (s.second ? n_pos : n_neg) += 1.0;
  if (n_pos < 1.0 || n_neg < 1.0) {
    const double p = (n_pos + 0.5) / (n_pos + n_neg + 1.0);
    return {0.0, logit(p)};
  }
  const double t_pos = (n_pos + 1.0) / (n_pos + 2.0), t_neg = 1.0 / (n_neg + 2.0);
  double a = 0.0, b = logit((n_pos + 1.0) / (n_pos + n_neg + 2.0));
  for (int it = 0; it < 100; ++it) {
    // Gradient and Hessian of the negative log likelihood in (a, b).
    double g_a = 0.0, g_b = 0.0, h_aa = 1e-12, h_ab = 0.0, h_bb = 1e-12;
    for (const auto& [s, correct] : scored) {
      const double p = 1.0 / (1.0 + std::exp(-(a * s + b)));
      const double r = p - (correct ? t_pos : t_neg), w = p * (1.0 - p);
      g_a += r * s;
      g_b += r;
      h_aa += w * s * s;
      h_ab += w * s;
      h_bb += w;
    }
    const double det = h_aa * h_bb - h_ab * h_ab;
    if (!(std::abs(det) > 1e-300)) break;
    const double da = (h_bb * g_a - h_ab * g_b) / det, db = (h_aa * g_b - h_ab * g_a) / det;
    a -= da;
    b -= db;
    if (std::abs(da) + std::abs(db) < 1e-12) break;
  }
  return {a, b};
}

Calibration plattCalibration(const std::vector<std::pair<double, bool>>& scored, int scored_from) {
  Calibration c;
  c.first_compared = c.scored_from = scored_from;
  DegreeCalibration d;
  for (const auto& s : scored) (s.second ? d.scored.correct : d.scored.incorrect) += 1.0;
  const double n = d.scored.correct + d.scored.incorrect;
  d.base_rate = n > 0.0 ? d.scored.correct / n : 0.0;
  d.platt = true;
  std::tie(d.a, d.b) = fitPlatt(scored);
  c.degrees[0] = d;
  return c;
}

Calibration outsideCalibration(const std::vector<std::pair<double, bool>>& pairs) {
  std::vector<std::pair<double, bool>> scored;
  StageCounts not_compared;
  for (const auto& [score, correct] : pairs) {
    if (std::isfinite(score)) scored.emplace_back(score, correct);
    else (correct ? not_compared.correct : not_compared.incorrect) += 1.0;
  }
  Calibration c = plattCalibration(scored, 1);
  c.first_compared = 0;
  c.degrees[0].stopped = {not_compared};
  return c;
}

nlohmann::json calibrationJson(const Calibration& c) {
  nlohmann::json degrees = nlohmann::json::object();
  for (const auto& [degree, d] : c.degrees) {
    nlohmann::json stopped = nlohmann::json::array();
    for (const StageCounts& s : d.stopped) stopped.push_back({s.correct, s.incorrect});
    nlohmann::json j = {{"stopped", stopped},
                        {"scored", {d.scored.correct, d.scored.incorrect}},
                        {"base_rate", d.base_rate}};
    if (d.platt) j["platt"] = {d.a, d.b};
    degrees[std::to_string(degree)] = j;
  }
  return {
      {"first_compared", c.first_compared}, {"scored_from", c.scored_from}, {"degrees", degrees}};
}

namespace {

StageCounts countsFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    throw InputError(where + ": not [correct, incorrect]");
  return {j[0].get<double>(), j[1].get<double>()};
}

}  // namespace

Calibration calibrationFromJson(const nlohmann::json& j, const std::string& source) {
  Calibration c;
  c.first_compared = static_cast<int>(jsonNumber(j, "first_compared", source));
  c.scored_from = static_cast<int>(jsonNumber(j, "scored_from", source));
  const nlohmann::json& degrees = jsonField(j, "degrees", source);
  if (!degrees.is_object()) throw InputError(source + ": \"degrees\" is not an object");
  for (const auto& [key, dj] : degrees.items()) {
    const std::string where = source + ": degrees." + key;
    DegreeCalibration d;
    const nlohmann::json& stopped = jsonField(dj, "stopped", where);
    if (!stopped.is_array()) throw InputError(where + ": \"stopped\" is not a list");
    for (const nlohmann::json& s : stopped)
      d.stopped.push_back(countsFromJson(s, where + ".stopped"));
    d.scored = countsFromJson(jsonField(dj, "scored", where), where + ".scored");
    d.base_rate = jsonNumber(dj, "base_rate", where);
    if (dj.contains("platt")) {
      const StageCounts ab = countsFromJson(dj["platt"], where + ".platt");
      d.platt = true;
      d.a = ab.correct;
      d.b = ab.incorrect;
    }
    int degree = 0;
    try {
      degree = std::stoi(key);
    } catch (const std::exception&) {
      throw InputError(where + ": the key is not a degree");
    }
    c.degrees[degree] = d;
  }
  return c;
}

}  // namespace mineloop::matcher
