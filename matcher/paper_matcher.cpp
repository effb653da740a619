#include "matcher/paper_matcher.hpp"

#include "matcher/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "common/json_fields.hpp"
#include "common/stopwatch.hpp"

namespace mineloop::matcher {
namespace {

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

std::vector<Stage> paperStages(bool retrieval) {
  std::vector<Stage> s = {Stage::kDegree, Stage::kRadius, Stage::kMse2d, Stage::kClassifier};
  if (retrieval) s.insert(s.begin() + 2, Stage::kRetrieval);
  return s;
}

int paperStageIndex(Stage stage, bool retrieval) {
  const int index = static_cast<int>(stage);
  if (retrieval || stage < Stage::kRetrieval) return index;
  if (stage == Stage::kRetrieval)
    throw std::logic_error("a pair stopped at retrieval, with the stage off");
  return index - 1;
}

std::vector<std::string> PaperMatcher::stages() const {
  std::vector<std::string> s;
  for (const Stage st : paperStages(retrievalOn())) s.emplace_back(toString(st));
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

PairScore toPairScore(const PairResult& p, bool retrieval) {
  PairScore s;
  s.i = p.i;
  s.j = p.j;
  s.stage = paperStageIndex(p.stage, retrieval);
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
  const TrainingResult trained =
      matcher::train(labelled, model_.config.match, model_.config.training);
  model_json_ = paperModelJson(trained, model_.config);
  if (retrievalOn()) addRetrievalCounts(sets, trained.model);
  // Scored with the model as written, so a model file read back gives the same pairs.
  model_ = paperModelFromJson(model_json_, "trained model");
}

// Per degree, the training pairs within T_r^d and of them those retrieval keeps: the counts
// its calibration needs (k is the same on every mine, so on a small training mine it keeps a
// larger share than on a large test mine; see matcher/README.md).
void PaperMatcher::addRetrievalCounts(const std::vector<LabelledNodes>& sets,
                                      const MatcherModel& model) {
  std::map<int, std::pair<int, int>> kept;  // degree -> (pairs, correct) after retrieval
  for (const LabelledNodes& set : sets) {
    const std::vector<NodeRecord>& nodes = *set.nodes;
    const RetrievalSet r = retrieveNodes(nodes, model_.config.retrieval);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (std::size_t j = 0; j < nodes.size(); ++j) {
        const auto m = model.degrees.find(nodes[i].degree);
        if (i == j || nodes[i].degree != nodes[j].degree || m == model.degrees.end() ||
            std::abs(nodes[i].radius - nodes[j].radius) > m->second.radius_threshold ||
            !r.kept(static_cast<int>(i), static_cast<int>(j)))
          continue;
        ++kept[nodes[i].degree].first;
        kept[nodes[i].degree].second += (*set.correct)[i][j] ? 1 : 0;
      }
  }
  for (auto& [key, d] : model_json_["degrees"].items()) {
    const std::pair<int, int> k = kept[std::stoi(key)];
    d["after_retrieval"] = {{"pairs", k.first}, {"correct", k.second}};
  }
}

Calibration PaperMatcher::calibration() const {
  const bool retrieval = retrievalOn();
  Calibration c;
  c.first_compared = paperStageIndex(Stage::kRadius, retrieval);
  c.scored_from = paperStageIndex(Stage::kClassifier, retrieval);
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
    if (retrieval) {
      // Stopped by retrieval: within T_r but not kept. The 2D stage's counts are training's
      // without retrieval (the two stages are taken as independent).
      const nlohmann::json& at = jsonField(d, "after_retrieval", where);
      const double nt = jsonNumber(at, "pairs", where), kt = jsonNumber(at, "correct", where);
      dc.stopped.insert(dc.stopped.begin() + 1, StageCounts{kr - kt, (nr - kr) - (nt - kt)});
    }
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

ScoreRun PaperMatcher::scoreSources(const NodeSource& source, SourceRange sources) const {
  // Each record is loaded twice at most: once to prepare its node (without the 3D target) and
  // its retrieval signature, once more as a 3D target if a pair reaches 3D with it. So only
  // the light part of every node is resident at once, whatever the size of the mine.
  ScoreRun run;
  const PrepareSettings& prepare_settings = model_.config.prepare;
  const std::vector<NodeRecord>* resident = source.resident();
  auto withRecord = [&](std::size_t k, const auto& f) {
    if (resident) return f((*resident)[k]);
    return f(source.load(k));
  };
  const bool retrieval = retrievalOn();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PreparedNode> nodes(source.size());
  std::vector<Eigen::VectorXd> signatures(retrieval ? source.size() : 0);
  parallelFor(source.size(), [&](std::size_t k) {
    withRecord(k, [&](const NodeRecord& r) {
      nodes[k] = prepareNode(r, prepare_settings, false);
      if (retrieval) signatures[k] = radiusSignature(r, model_.config.retrieval);
      return 0;
    });
  });
  const double prepare = secondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  std::optional<RetrievalSet> kept;
  if (retrieval) {
    std::vector<int> degrees;
    for (const PreparedNode& p : nodes) degrees.push_back(p.degree);
    kept = retrieve(signatures, degrees, model_.config.retrieval.k);
  }
  const double retrieve_s = secondsSince(t1);
  const Target3dLoader targets = [&](std::size_t k) {
    return withRecord(k, [&](const NodeRecord& r) { return prepareTarget3d(r, prepare_settings); });
  };
  MatchTiming timing;
  const std::size_t first = std::min(sources.first, nodes.size()),
                    last = std::max(first, std::min(sources.last, nodes.size()));
  run.pairs.reserve((last - first) * (nodes.empty() ? 0 : nodes.size() - 1), features().size());
  matchAll(
      nodes, model_.model, model_.config.match,
      [&](const PairResult& p) { run.pairs.push_back(toPairScore(p, retrieval)); }, &timing,
      kept ? &*kept : nullptr, &targets, first, last);
  run.timing = {{"prepare", prepare}, {"degree_radius", timing.topological}};
  if (retrieval) run.timing.emplace_back("retrieval", retrieve_s);
  run.timing.insert(run.timing.end(), {{"mse2d", timing.mse2d}, {"classifier", timing.classifier}});
  return run;
}

MatcherInfo paperInfo() {
  return {"paper",
          "Silver, Carsten and Thayer: degree, Voronoi radius, 2D and 3D trimmed ICP, the error "
          "vector and a per-degree classifier",
          paperParams(), [](const ParamValues& p) { return std::make_unique<PaperMatcher>(p); }};
}

}  // namespace mineloop::matcher
