#include "matcher/paper_matcher.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "common/json_fields.hpp"

namespace mineloop::matcher {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::string> icpStatusNames() {
  std::vector<std::string> names;
  for (int s = 0; s <= static_cast<int>(IcpStatus::kNonFinite); ++s)
    names.emplace_back(toString(static_cast<IcpStatus>(s)));
  return names;
}

}  // namespace

PaperMatcher::PaperMatcher(const ParamValues& params) {
  model_.config = paperConfig(params);
  model_json_ = paperModelJson({}, model_.config);
}

std::vector<std::string> PaperMatcher::stages() const {
  std::vector<std::string> s;
  for (const Stage st : {Stage::kDegree, Stage::kRadius, Stage::kMse2d, Stage::kClassifier})
    s.emplace_back(toString(st));
  return s;
}

std::vector<FeatureDecl> PaperMatcher::features() const {
  std::vector<FeatureDecl> f;
  for (const char* e : {"radius_diff_m", "mse2d_m2", "mse3d_m2", "normal_angle_rad"})
    f.push_back({e, 6, {}});  // the error vector E, in ErrorElement order
  const std::vector<std::string> status = icpStatusNames();
  f.insert(f.end(), {{"xi2d", 4, {}}, {"xi3d", 4, {}}, {"probability", 6, {}},
                     {"status2d", 0, status}, {"status3d", 0, status}});
  return f;
}

PairScore toPairScore(const PairResult& p) {
  PairScore s;
  s.i = p.i;
  s.j = p.j;
  s.stage = static_cast<int>(p.stage);
  s.accepted = p.stage == Stage::kAccepted;
  const bool classified = p.stage == Stage::kClassifier || p.stage == Stage::kAccepted;
  s.score = classified ? p.probability : -1.0;
  // The node frames coincide before any alignment (the paper's initial guess, Sec. 3.2).
  s.T_target_source = p.T_target_source;
  const double none = std::numeric_limits<double>::quiet_NaN();
  s.features.resize(kErrorElements);
  for (int e = 0; e < kErrorElements; ++e) s.features[e] = p.errors(e);
  for (const double v : {p.xi2d, p.xi3d, p.probability,
                         p.has2d ? static_cast<double>(p.status2d) : none,
                         p.has3d ? static_cast<double>(p.status3d) : none})
    s.features.push_back(v);
  return s;
}

void PaperMatcher::train(const std::vector<LabelledNodes>& sets) {
  std::vector<LabelledSet> labelled;
  for (const LabelledNodes& s : sets)
    labelled.push_back({prepareNodes(*s.nodes, model_.config.prepare), *s.correct});
  model_json_ = paperModelJson(
      matcher::train(labelled, model_.config.match, model_.config.training), model_.config);
  // Scored with the model as written, so a model file read back gives the same pairs.
  model_ = paperModelFromJson(model_json_, "trained model");
}

Calibration PaperMatcher::calibration() const {
  Calibration c;
  c.first_compared = static_cast<int>(Stage::kRadius);
  c.scored_from = static_cast<int>(Stage::kClassifier);
  const std::string src = "model";
  const double w = jsonNumber(jsonField(model_json_, "settings", src), "positive_weight", src);
  if (!model_json_.contains("degrees")) return c;
  for (const auto& [key, d] : model_json_["degrees"].items()) {
    const std::string where = src + ": degrees." + key;
    const double n = jsonNumber(d, "training_pairs", where), k = jsonNumber(d, "training_correct", where);
    const nlohmann::json& ar = jsonField(d, "after_radius", where);
    const nlohmann::json& am = jsonField(d, "after_mse2d", where);
    const double nr = jsonNumber(ar, "pairs", where), kr = jsonNumber(ar, "correct", where);
    const double nm = jsonNumber(am, "pairs", where), km = jsonNumber(am, "correct", where);
    DegreeCalibration dc;
    dc.stopped = {{k - kr, (n - k) - (nr - kr)}, {kr - km, (nr - kr) - (nm - km)}};
    dc.scored = {km, nm - km};
    dc.base_rate = nm > 0.0 ? w * km / (w * km + nm - km) : 0.0;
    c.degrees[std::stoi(key)] = dc;
  }
  return c;
}

void PaperMatcher::loadModel(const nlohmann::json& model, const std::string& source) {
  model_ = paperModelFromJson(model, source);
  model_json_ = model;
}

ScoreRun PaperMatcher::scoreAll(const std::vector<NodeRecord>& records) const {
  ScoreRun run;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<PreparedNode> nodes = prepareNodes(records, model_.config.prepare);
  const double prepare = secondsSince(t0);
  MatchTiming timing;
  const std::vector<PairResult> pairs = matchAll(nodes, model_.model, model_.config.match, &timing);
  run.pairs.reserve(pairs.size());
  for (const PairResult& p : pairs) run.pairs.push_back(toPairScore(p));
  run.timing = {{"prepare", prepare},
                {"degree_radius", timing.topological},
                {"mse2d", timing.mse2d},
                {"classifier", timing.classifier}};
  return run;
}

MatcherInfo paperInfo() {
  return {"paper",
          "Silver, Carsten and Thayer: degree, Voronoi radius, 2D and 3D trimmed ICP, the error "
          "vector and a per-degree classifier",
          paperParams(), [](const ParamValues& p) { return std::make_unique<PaperMatcher>(p); }};
}

}  // namespace mineloop::matcher
