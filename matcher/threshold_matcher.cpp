#include "matcher/threshold_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/json_fields.hpp"

namespace mineloop::matcher {

double maxF1Threshold(std::vector<std::pair<double, bool>> scored) {
  std::sort(scored.begin(), scored.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  int positives = 0;
  for (const auto& s : scored) positives += s.second;
  double best_t = std::numeric_limits<double>::infinity(), best_f1 = 0.0;
  int tp = 0, fp = 0;
  for (std::size_t k = 0; k < scored.size(); ++k) {
    (scored[k].second ? tp : fp)++;
    if (k + 1 < scored.size() && scored[k + 1].first == scored[k].first) continue;  // one step
    const double f1 = 2.0 * tp / (2.0 * tp + fp + (positives - tp));
    if (tp > 0 && f1 >= best_f1) {  // >=: the lower threshold on ties
      best_f1 = f1;
      best_t = scored[k].first;
    }
  }
  return best_t;
}

ThresholdMatcher::ThresholdMatcher(std::string name, std::string threshold_stage,
                                   ParamValues params)
    : name_(std::move(name)),
      threshold_stage_(std::move(threshold_stage)),
      params_(std::move(params)),
      threshold_(std::numeric_limits<double>::infinity()) {}

void ThresholdMatcher::train(const std::vector<LabelledNodes>& sets) {
  std::vector<std::pair<double, bool>> scored;
  training_pairs_ = training_correct_ = 0;
  for (const LabelledNodes& set : sets) {
    const ScoreRun run = scorePairs(*set.nodes);
    const std::size_t n = set.nodes->size();
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        if (i == j) continue;
        const PairScore& p = run.pairs[k++];
        if (p.stage == 0) continue;  // not compared: no say in the operating point
        const bool correct = (*set.correct)[i][j] != 0;
        scored.emplace_back(p.score, correct);
        ++training_pairs_;
        training_correct_ += correct;
      }
    }
  }
  calibration_ = plattCalibration(scored, 1);
  threshold_ = maxF1Threshold(std::move(scored));
}

nlohmann::json ThresholdMatcher::modelJson() const {
  nlohmann::json settings = nlohmann::json::object();
  for (const ParamDecl& d : params_.decls()) {
    const double v = params_.get(d.name);
    if (d.type == ParamDecl::Type::kBool)
      settings[d.name] = v != 0.0;
    else if (d.type == ParamDecl::Type::kInt)
      settings[d.name] = static_cast<long long>(v);
    else
      settings[d.name] = v;
  }
  return {{"format", "mineloop.model/1"},
          {"matcher", name_},
          {"settings", settings},
          {"threshold", std::isfinite(threshold_) ? nlohmann::json(threshold_) : nlohmann::json()},
          {"training_pairs", training_pairs_},
          {"training_correct", training_correct_},
          {"calibration", matcher::calibrationJson(calibration_)}};
}

void ThresholdMatcher::loadModel(const nlohmann::json& m, const std::string& source) {
  if (!m.is_object() || m.value("format", "") != "mineloop.model/1")
    throw InputError(source + ": not a mineloop model (format mineloop.model/1)");
  if (m.value("matcher", "") != name_)
    throw InputError(source + ": a model of \"" + m.value("matcher", "paper") + "\", not \"" +
                     name_ + "\"");
  const nlohmann::json& s = jsonField(m, "settings", source);
  for (const ParamDecl& d : params_.decls()) {
    const std::string where = source + ": settings";
    const nlohmann::json& v = jsonField(s, d.name.c_str(), where);
    double x = 0.0;
    if (d.type == ParamDecl::Type::kBool) {
      if (!v.is_boolean()) throw InputError(where + ": \"" + d.name + "\" is not true/false");
      x = v.get<bool>() ? 1.0 : 0.0;
    } else {
      x = jsonNumber(s, d.name.c_str(), where);
    }
    try {
      params_.set(d.name, x);
    } catch (const std::invalid_argument& e) {
      throw InputError(where + ": " + e.what());
    }
  }
  const nlohmann::json& t = jsonField(m, "threshold", source);
  threshold_ = t.is_null() ? std::numeric_limits<double>::infinity()
                           : jsonNumber(m, "threshold", source);
  training_pairs_ = static_cast<int>(jsonNumber(m, "training_pairs", source));
  training_correct_ = static_cast<int>(jsonNumber(m, "training_correct", source));
  // Models written before the mapper had no calibration: no evidence (no degrees).
  calibration_ = m.contains("calibration")
                     ? calibrationFromJson(m["calibration"], source + ": calibration")
                     : Calibration{};
}

ScoreRun ThresholdMatcher::scoreAll(const NodeSource& source) const {
  std::vector<NodeRecord> storage;
  ScoreRun run = scorePairs(allRecords(source, storage));
  for (std::size_t k = 0; k < run.pairs.size(); ++k) {
    if (run.pairs.stage(k) == 0) continue;
    const bool accepted = run.pairs.score(k) >= threshold_;
    run.pairs.setDecision(k, accepted, accepted ? 2 : 1);
  }
  return run;
}

}  // namespace mineloop::matcher
