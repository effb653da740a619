#include "apps/matching.hpp"

#include <chrono>
#include <filesystem>
#include <sstream>

#include "apps/format.hpp"
#include "apps/localization.hpp"
#include "apps/report.hpp"
#include "apps/scenario.hpp"
#include "common/error.hpp"
#include "common/stopwatch.hpp"
#include "results/grade_json.hpp"
#include "results/pair_files.hpp"

namespace mineloop::app {
namespace {

constexpr int kFunnelStages = 5;
/// The paper's Table 1 (Bruceton): incorrect and correct pairs remaining after each stage.
const int kPaperIncorrect[kFunnelStages] = {1962, 1002, 588, 173, 23};
const int kPaperCorrect[kFunnelStages] = {108, 108, 108, 108, 108};
const char* const kFunnelNames[kFunnelStages] = {"original", "degree", "radius", "mse2d",
                                                 "classifier"};

/// The pairs of a ScoreRun must be every ordered pair of the data set, i major, j minor.
void checkOrder(const matcher::ScoreRun& run, const Dataset& ds, const std::string& name) {
  const std::size_t n = ds.nodes.size();
  bool ok = run.pairs.size() == (n > 0 ? n * (n - 1) : 0);
  std::size_t k = 0;
  for (std::size_t i = 0; ok && i < n; ++i)
    for (std::size_t j = 0; ok && j < n; ++j) {
      if (i == j) continue;
      ok = run.pairs.i(k) == ds.nodes[i].id && run.pairs.j(k) == ds.nodes[j].id;
      ++k;
    }
  if (!ok) throw std::logic_error("matcher " + name + " did not score every ordered pair in order");
}

}  // namespace

matcher::ParamValues matcherParamsFromOverrides(const std::string& kind,
                                                const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (o.rfind("matcher.", 0) != 0)
      throw InputError("--set " + o + ": only matcher.* keys apply to training");
  }
  matcher::matcherInfo(kind);  // an unknown name is an InputError naming the known ones
  return parseScenario("{}", "--set", overrides).matcher.params.at(kind);
}

TrainedMatcher trainMatcher(const std::string& kind, const matcher::ParamValues& params,
                            const std::vector<const Dataset*>& sets) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<matcher::Matcher> m = matcher::makeMatcher(kind, params);
  std::vector<matcher::LabelledNodes> labelled;
  std::vector<std::vector<matcher::NodeRecord>> loaded(sets.size());  // of lazy sets
  nlohmann::json provenance = nlohmann::json::array();
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const Dataset* ds = sets[s];
    if (!ds->truth.labelled) throw InputError(ds->source + ": no pairs_truth.csv to train on");
    labelled.push_back({&matcher::allRecords(*nodeSource(*ds), loaded[s]), &ds->truth.correct});
    provenance.push_back(ds->provenance);
  }
  m->train(labelled);
  TrainedMatcher out;
  out.model = m->modelJson();
  out.model["training"] = provenance;
  // Scored with the model as written to model.json, so `mineloop match` with that file gives
  // the same pairs byte for byte.
  out.matcher = matcher::matcherFromModel(out.model, "the trained " + kind + " model");
  out.seconds = secondsSince(t0);
  return out;
}

results::PairTruth pairTruth(const Dataset& ds) {
  results::PairTruth t;
  for (const matcher::NodeRecord& n : ds.nodes) t.ids.push_back(n.id);
  const std::size_t n = ds.nodes.size();
  t.correct = ds.truth.labelled ? ds.truth.correct
                                : std::vector<std::vector<char>>(n, std::vector<char>(n, 0));
  t.degree = ds.truth.degree;
  if (ds.truth.poses) t.T_world_node = ds.truth.T_world_node;
  return t;
}

MatcherRun runMatcher(const matcher::Matcher& m, const Dataset& ds) {
  const auto t0 = std::chrono::steady_clock::now();
  matcher::ScoreRun scores = m.scoreAll(*nodeSource(ds));
  return gradeScores(m, ds, std::move(scores), secondsSince(t0));
}

MatcherRun gradeScores(const matcher::Matcher& m, const Dataset& ds, matcher::ScoreRun scores,
                       double seconds) {
  MatcherRun r;
  r.matcher = m.name();
  r.stages = m.stages();
  r.scores = std::move(scores);
  r.seconds = seconds;
  r.observations = ds.nodes.size();
  checkOrder(r.scores, ds, r.matcher);
  const matcher::PairScores& pairs = r.scores.pairs;
  r.features = m.features();
  if (ds.truth.labelled) r.correct = ds.truth.correct;
  for (std::size_t k = 0; k < pairs.size() && !r.with_transform; ++k)
    r.with_transform = pairs.hasTransform(k);
  // Grading: truth only from here on, of the pairs as scores.csv holds them (the transforms
  // through its Euler angles), so that `mineloop grade` of that file gives the same figures to
  // the last bit. An unlabelled set gets its funnel (every pair counted as not a match) only.
  const results::PairTruth truth = pairTruth(ds);
  const results::Grade g = results::gradePairs(pairs, r.stages, truth, true);
  if (ds.truth.labelled) {
    r.grade = g;
    r.summary = results::gradeJson(g);
  } else {
    r.summary = {{"funnel", results::funnelJson(g.funnel)},
                 {"per_degree", results::perDegreeJson(g.per_degree)}};
  }
  return r;
}

void MatcherRun::writePairsCsv(std::ostream& out) const {
  results::writePairsCsv(out, scores.pairs, stages, features, correct.empty() ? nullptr : &correct);
}

void MatcherRun::writeScoresCsv(std::ostream& out) const {
  results::writeScoresCsv(out, scores.pairs, with_transform);
}

nlohmann::json MatcherRun::timing() const {
  return results::timePerPairJson(seconds, scores.pairs.size(), observations);
}

nlohmann::json timingJson(const MatcherRun& run, double train_seconds) {
  nlohmann::json t = {{"train", train_seconds}};
  double total = 0.0;
  for (const auto& [step, seconds] : run.scores.timing) {
    t[step] = seconds;
    total += seconds;
  }
  t["match_total"] = total;
  return t;
}

nlohmann::json paperFunnel() {
  nlohmann::json f = nlohmann::json::array();
  for (int r = 0; r < kFunnelStages; ++r)
    f.push_back({{"stage", kFunnelNames[r]},
                 {"incorrect", kPaperIncorrect[r]},
                 {"correct", kPaperCorrect[r]}});
  return f;
}

namespace {

/// Table 1's rows: the paper's stages, and the retrieval stage after the radius test when a
/// funnel has it (the paper has none: its cells are "-").
struct Table1Row {
  const char* stage;
  const char* label;
  int paper;  ///< index into the paper's funnel; -1: not a stage of the paper
};

std::vector<Table1Row> table1Rows(const std::vector<std::pair<std::string, nlohmann::json>>& f) {
  std::vector<Table1Row> rows;
  const char* const labels[kFunnelStages] = {"Original data set", "Degree matching",
                                             "Radii difference", "2D MSE", "Logistic regression"};
  bool retrieval = false;
  for (const auto& [name, funnel] : f)
    for (const nlohmann::json& row : funnel) retrieval = retrieval || row["stage"] == "retrieval";
  for (int r = 0; r < kFunnelStages; ++r) {
    rows.push_back({kFunnelNames[r], labels[r], r});
    if (retrieval && std::string(kFunnelNames[r]) == "radius")
      rows.push_back({"retrieval", "Retrieval (k nearest)", -1});
  }
  return rows;
}

/// The funnel's row of `stage`, or null.
const nlohmann::json* funnelRow(const nlohmann::json& funnel, const std::string& stage) {
  for (const nlohmann::json& row : funnel)
    if (row["stage"] == stage) return &row;
  return nullptr;
}

std::string cells(const nlohmann::json* row, const char* between) {
  if (!row) return std::string("-") + between + "-";
  return std::to_string((*row)["incorrect"].get<int>()) + between +
         std::to_string((*row)["correct"].get<int>());
}

}  // namespace

std::string table1Markdown(
    const std::string& title, const std::vector<std::pair<std::string, nlohmann::json>>& funnels,
    const std::vector<std::pair<std::string, nlohmann::json>>& per_degree_funnels) {
  std::ostringstream md;
  md << "# Table 1: pairs remaining after each stage\n\n" << title << "\n\n";
  md << "| stage | paper: incorrect | paper: correct |";
  for (const auto& [name, f] : funnels)
    md << ' ' << name << ": incorrect | " << name << ": correct |";
  md << "\n|---|---:|---:|";
  for (std::size_t k = 0; k < funnels.size(); ++k) md << "---:|---:|";
  md << '\n';
  const std::vector<Table1Row> rows = table1Rows(funnels);
  for (const Table1Row& r : rows) {
    md << "| " << r.label << " | ";
    if (r.paper >= 0)
      md << kPaperIncorrect[r.paper] << " | " << kPaperCorrect[r.paper] << " |";
    else
      md << "- | - |";
    for (const auto& [name, f] : funnels) md << ' ' << cells(funnelRow(f, r.stage), " | ") << " |";
    md << '\n';
  }
  md << "\nThe paper's numbers are from the Bruceton research mine (46 observations, 2070 ordered "
        "pairs, 108 correct), trained and tested on the same data (our `in_sample`). "
        "`held_out` is trained on other mines and is the number that counts.\n";
  // Per degree (of the source observation's true junction), incorrect / correct.
  for (const auto& [name, per_degree] : per_degree_funnels) {
    if (!per_degree.is_object() || per_degree.empty()) continue;
    md << "\n## " << name << ", per degree (incorrect / correct)\n\n| stage |";
    for (const auto& [d, f] : per_degree.items()) md << " degree " << d << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < per_degree.size(); ++k) md << "---:|";
    md << '\n';
    for (const Table1Row& r : rows) {
      md << "| " << r.label << " |";
      for (const auto& [d, f] : per_degree.items()) md << ' ' << cells(funnelRow(f, r.stage), " / ") << " |";
      md << '\n';
    }
  }
  return md.str();
}

namespace {

/// What a model file says it learnt, one line: per degree for the paper, the threshold for a
/// baseline.
std::string trainingReport(const nlohmann::json& model) {
  std::ostringstream r;
  if (model.contains("degrees")) {
    for (const auto& [degree, d] : model["degrees"].items()) {
      r << " degree " << degree << ": " << d.value("training_pairs", 0) << " pairs ("
        << d.value("training_correct", 0) << " correct), "
        << d["after_mse2d"].value("pairs", 0) << " for the classifier";
      const nlohmann::json& m = d["model"];
      if (m.is_object() && m.contains("accept_probability") && m["accept_probability"].is_number())
        r << ", accept P >= " << fixed(m["accept_probability"].get<double>(), 3)
          << " (cross-validated)";
      r << ";";
    }
  } else if (model.contains("threshold")) {
    r << " " << model.value("training_pairs", 0) << " pairs compared ("
      << model.value("training_correct", 0) << " correct), accept score >= "
      << (model["threshold"].is_number() ? fixed(model["threshold"].get<double>(), 6)
                                         : std::string("(none: no correct pair)"));
  }
  return r.str();
}

/// The head of a `match` or `grade` summary.json.
nlohmann::json datasetSummary(const char* format, const Dataset& ds) {
  nlohmann::json s;
  s["format"] = format;
  s["dataset"] = ds.provenance;
  s["observations"] = ds.nodes.size();
  s["pairs"] = ds.nodes.size() * (ds.nodes.empty() ? 0 : ds.nodes.size() - 1);
  s["labelled"] = ds.truth.labelled;
  s["correct_pairs"] = correctPairs(ds.truth);
  return s;
}

}  // namespace

OutputSet runTrainCommand(const std::vector<std::string>& paths, const std::string& out_file,
                          const std::string& kind, const std::vector<std::string>& overrides,
                          std::string* report) {
  const matcher::ParamValues params = matcherParamsFromOverrides(kind, overrides);
  std::vector<Dataset> sets;
  for (const std::string& p : paths) sets.push_back(loadDataset(p, true));
  std::vector<const Dataset*> ptrs;
  for (const Dataset& d : sets) ptrs.push_back(&d);
  const TrainedMatcher run = trainMatcher(kind, params, ptrs);
  OutputSet files;
  files.add(std::filesystem::path(out_file).filename().string(), run.model.dump(2) + "\n");
  if (report) {
    std::ostringstream r;
    r << "trained " << kind << " on " << sets.size() << " data set(s) in "
      << fixed(run.seconds, 1) << " s:" << trainingReport(run.model);
    *report = r.str();
  }
  return files;
}

OutputSet runMatchCommand(const std::string& dataset, const std::string& model_file,
                          const std::string& kind, std::string* report,
                          const std::filesystem::path& spool) {
  const std::unique_ptr<matcher::Matcher> m =
      matcher::matcherFromModel(parseJson(readFile(model_file), model_file), model_file);
  if (!kind.empty() && kind != m->name())
    throw InputError(model_file + ": a model of \"" + m->name() + "\", not of --matcher " + kind);
  // Spooling: the clouds stay on disk until the matcher asks, the pair files go to disk.
  const Dataset ds = loadDataset(dataset, false, !spool.empty());
  return matchFiles(runMatcher(*m, ds), ds, model_file, report, spool);
}

OutputSet matchFiles(const MatcherRun& run, const Dataset& ds, const std::string& model_file,
                     std::string* report, const std::filesystem::path& spool) {
  nlohmann::json summary = datasetSummary("mineloop.match/1", ds);
  summary["model"] = model_file;
  summary["matcher"] = run.matcher;
  summary["model_protocol"] = {{"funnel", run.summary["funnel"]},
                               {"per_degree", run.summary["per_degree"]}};
  summary["matchers"][run.matcher]["model"] = run.summary;
  summary["timing_s"] = timingJson(run, 0.0);
  summary["timing_s"]["matchers"][run.matcher]["model"] = run.timing();
  OutputSet files = spool.empty() ? OutputSet() : OutputSet(spool);
  files.addWritten("pairs.csv", [&](std::ostream& out) { run.writePairsCsv(out); });
  files.addWritten("scores.csv", [&](std::ostream& out) { run.writeScoresCsv(out); });
  files.add("summary.json", summary.dump(2) + "\n");
  if (run.matcher == "paper")
    files.add("table1.md", table1Markdown("Data set " + ds.source + ", model " + model_file + ".",
                                          {{"model", run.summary["funnel"]}},
                                          {{"model", run.summary["per_degree"]}}));
  if (report) {
    std::ostringstream r;
    const auto& last = run.summary["funnel"].back();
    r << "matched " << run.scores.pairs.size() << " ordered pairs with " << run.matcher << " in "
      << fixed(run.seconds, 1) << " s: " << last["correct"] << " correct and "
      << last["incorrect"] << " incorrect candidates kept";
    *report = r.str();
  }
  return files;
}

OutputSet runGradeCommand(const std::string& dataset, const std::string& scores_file,
                          const std::string& name, std::string* report,
                          const std::vector<std::string>& training_scores) {
  const Dataset ds = loadDataset(dataset, true);
  const results::PairTruth truth = pairTruth(ds);
  const results::ScoresFile scores =
      results::parseScoresCsv(readFile(scores_file), scores_file, truth.ids);
  const results::Grade g = results::gradePairs(scores.pairs, {"accepted"}, truth);
  nlohmann::json summary = datasetSummary("mineloop.grade/1", ds);
  summary["scores"] = scores_file;
  summary["matcher"] = name;
  nlohmann::json entry = results::gradeJson(g, scores.has_accepted);
  entry["scores_file"] = "scores.csv";
  summary["matchers"][name]["scores"] = entry;
  OutputSet files;
  std::string map_text;
  if (!training_scores.empty()) {
    const OutsideLocalization loc = localizeOutsideScores(dataset, ds, scores.pairs,
                                                          training_scores);
    files.add("localization.csv", loc.result.csv);
    summary["matchers"][name]["scores"]["localization"] = loc.result.summary;
    summary["matchers"][name]["scores"]["localization"]["file"] = "localization.csv";
    summary["matchers"][name]["scores"]["calibration"] = loc.calibration;
    const nlohmann::json& l = loc.result.summary;
    map_text = std::string("; the mapper: true map ") +
               (l["truth_on_top"].get<bool>() ? "on top" : "not on top") + ", " +
               l["false_merges"].dump() + " false and " + l["missed_merges"].dump() +
               " missed merges (calibrated on " + std::to_string(loc.training_pairs) +
               " training pairs)";
  }
  files.add("scores.csv", results::scoresCsv(scores.pairs, scores.has_transform));
  files.add("summary.json", summary.dump(2) + "\n");
  files.addAll(matcherReport({{name, "scores", g, scores.has_accepted}}));
  if (report) {
    std::ostringstream r;
    r << "graded " << scores.pairs.size() << " ordered pairs of " << name << ": ROC AUC "
      << fixed(g.curves.roc_auc, 4) << ", PR AUC " << fixed(g.curves.pr_auc, 4) << ", max F1 "
      << fixed(g.max_f1, 4) << ", Recall@1 " << fixed(g.recall_at_1, 4);
    if (scores.has_accepted)
      r << "; accepted " << g.operating_point.tp << " correct and " << g.operating_point.fp
        << " incorrect";
    r << map_text;
    *report = r.str();
  }
  return files;
}

}  // namespace mineloop::app
