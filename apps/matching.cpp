#include "apps/matching.hpp"

#include <chrono>
#include <filesystem>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/format.hpp"
#include "apps/survey_files.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"

namespace mineloop::app {
namespace {

using matcher::Stage;
constexpr int kFunnelStages = 5;
const char* const kFunnelNames[kFunnelStages] = {"original", "degree", "radius", "mse2d",
                                                 "classifier"};
/// The paper's Table 1 (Bruceton): incorrect and correct pairs remaining after each stage.
const int kPaperIncorrect[kFunnelStages] = {1962, 1002, 588, 173, 23};
const int kPaperCorrect[kFunnelStages] = {108, 108, 108, 108, 108};

/// Does a pair that stopped at `stage` remain after funnel row `row`?
bool remains(Stage stage, int row) {
  switch (row) {
    case 0:
      return true;
    case 1:
      return stage > Stage::kDegree;
    case 2:
      return stage > Stage::kRadius;
    case 3:
      return stage > Stage::kMse2d;
    default:
      return stage == Stage::kAccepted;
  }
}

nlohmann::json funnelJson(const std::vector<int>& incorrect, const std::vector<int>& correct) {
  nlohmann::json f = nlohmann::json::array();
  for (int r = 0; r < kFunnelStages; ++r)
    f.push_back({{"stage", kFunnelNames[r]}, {"incorrect", incorrect[r]}, {"correct", correct[r]}});
  return f;
}

/// Seeds of the training mines: a stream of the scenario's seed, one draw per mine.
std::vector<std::uint64_t> trainingSeeds(std::uint64_t seed, int count) {
  Rng rng(seed, "matcher.training");
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < count; ++k) seeds.push_back(rng.next() >> 1);  // fits the seed's range
  return seeds;
}

void addPrefixed(OutputSet& to, const OutputSet& from, const std::string& prefix) {
  for (const auto& [name, bytes] : from.files()) to.add(prefix + name, bytes);
}

}  // namespace

nlohmann::json paperFunnel() {
  return funnelJson(std::vector<int>(kPaperIncorrect, kPaperIncorrect + kFunnelStages),
                    std::vector<int>(kPaperCorrect, kPaperCorrect + kFunnelStages));
}

MatcherConfig matcherConfig(const MatcherScenario& sc) {
  MatcherConfig c;
  c.match.accept_probability = sc.accept_probability;
  c.match.start_rotations = sc.start_rotations;
  c.match.select_start_by_psi = sc.select_start_by_psi;
  c.training.threshold_factor = sc.threshold_factor;
  c.training.threshold_quantile = sc.threshold_quantile;
  c.training.phi_fit =
      sc.robust_phi ? matcher::GaussianFit::kRobust : matcher::GaussianFit::kMoments;
  c.training.cv_missed_cost = sc.cv_missed_cost;
  c.training.logistic.positive_weight = sc.positive_weight;
  c.prepare.map2d_range = sc.map2d_range;
  c.prepare.scan3d_range = sc.scan3d_range;
  return c;
}

MatcherConfig matcherConfigFromOverrides(const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (o.rfind("matcher.", 0) != 0)
      throw InputError("--set " + o + ": only matcher.* keys apply to training");
  }
  return matcherConfig(parseScenario("{}", "--set", overrides).matcher);
}

nlohmann::json modelJson(const matcher::TrainingResult& result, const MatcherConfig& c,
                         const nlohmann::json& provenance) {
  nlohmann::json j;
  j["format"] = "mineloop.model/1";
  j["settings"] = {
      {"accept_probability", c.match.accept_probability},
      {"start_rotations", c.match.start_rotations},
      {"select_start_by_psi", c.match.select_start_by_psi},
      {"lambda_2d", c.match.icp2d.lambda},
      {"lambda_3d", c.match.icp3d.lambda},
      {"threshold_factor", c.training.threshold_factor},
      {"threshold_quantile", c.training.threshold_quantile},
      {"phi_fit", c.training.phi_fit == matcher::GaussianFit::kRobust ? "robust" : "moments"},
      {"cv_missed_cost", c.training.cv_missed_cost},
      {"positive_weight", c.training.logistic.positive_weight},
      {"map2d_range_m", c.prepare.map2d_range},
      {"scan3d_range_m", c.prepare.scan3d_range}};
  j["training"] = provenance;
  j["degrees"] = nlohmann::json::object();
  for (const matcher::DegreeTrainingReport& rep : result.degrees) {
    nlohmann::json d;
    d["training_pairs"] = rep.pairs;
    d["training_correct"] = rep.correct;
    d["after_radius"] = {{"pairs", rep.after_radius}, {"correct", rep.correct_after_radius}};
    d["after_mse2d"] = {{"pairs", rep.after_mse2d}, {"correct", rep.correct_after_mse2d}};
    d["correct_failed_2d"] = rep.correct_failed_2d;
    d["max_correct_radius_diff_m"] = rep.max_correct_radius_diff;
    d["max_correct_mse2d_m2"] = rep.max_correct_mse2d;
    if (rep.cv_folds > 0)
      d["cross_validation"] = {{"folds", rep.cv_folds},
                               {"pairs", rep.cv_pairs},
                               {"correct", rep.cv_correct},
                               {"kept_incorrect", rep.cv_kept_incorrect},
                               {"kept_correct", rep.cv_kept_correct}};
    const auto found = result.model.degrees.find(rep.degree);
    if (found == result.model.degrees.end()) {
      d["model"] = nullptr;  // no correct training match of this degree
    } else {
      const matcher::DegreeModel& m = found->second;
      nlohmann::json phi = nlohmann::json::array();
      for (std::size_t e = 0; e < m.classifier.phi.size(); ++e) {
        const matcher::GaussianTwoClass& g = m.classifier.phi[e];
        phi.push_back({{"element", matcher::errorName(static_cast<int>(e))},
                       {"mu_pos", g.mu_pos},
                       {"sigma_pos", g.sigma_pos},
                       {"n_pos", g.n_pos},
                       {"mu_neg", g.mu_neg},
                       {"sigma_neg", g.sigma_neg},
                       {"n_neg", g.n_neg}});
      }
      const Eigen::VectorXd& w = m.classifier.logistic.w;
      d["model"] = {
          {"radius_threshold_m", m.radius_threshold},
          {"mse2d_threshold_m2", m.mse2d_threshold},
          {"phi", phi},
          {"weights", std::vector<double>(w.data(), w.data() + w.size())},
          {"accept_probability",
           m.accept_probability ? nlohmann::json(*m.accept_probability) : nlohmann::json(nullptr)},
          {"logistic_converged", rep.logistic_converged},
          {"logistic_iterations", rep.logistic_iterations}};
    }
    j["degrees"][std::to_string(rep.degree)] = d;
  }
  return j;
}

LoadedModel modelFromJson(const std::string& text, const std::string& source) {
  const nlohmann::json j = parseJson(text, source);
  if (!j.is_object() || j.value("format", "") != "mineloop.model/1")
    throw InputError(source + ": not a mineloop model (format mineloop.model/1)");
  LoadedModel out;
  const nlohmann::json& s = jsonField(j, "settings", source);
  const std::string ws = source + ": settings";
  out.config.match.accept_probability = jsonNumber(s, "accept_probability", ws);
  out.config.match.start_rotations = static_cast<int>(jsonNumber(s, "start_rotations", ws));
  const nlohmann::json& psi = jsonField(s, "select_start_by_psi", ws);
  if (!psi.is_boolean()) throw InputError(ws + ": \"select_start_by_psi\" is not true/false");
  out.config.match.select_start_by_psi = psi.get<bool>();
  out.config.match.icp2d.lambda = jsonNumber(s, "lambda_2d", ws);
  out.config.match.icp3d.lambda = jsonNumber(s, "lambda_3d", ws);
  out.config.training.threshold_factor = jsonNumber(s, "threshold_factor", ws);
  out.config.training.threshold_quantile = jsonNumber(s, "threshold_quantile", ws);
  // Model files from before the option have no "phi_fit": theirs was the paper's rule.
  const nlohmann::json phi_fit = s.value("phi_fit", nlohmann::json("moments"));
  if (phi_fit != "moments" && phi_fit != "robust")
    throw InputError(ws + ": \"phi_fit\" is not \"moments\" or \"robust\"");
  out.config.training.phi_fit =
      phi_fit == "robust" ? matcher::GaussianFit::kRobust : matcher::GaussianFit::kMoments;
  if (s.contains("cv_missed_cost"))
    out.config.training.cv_missed_cost = jsonNumber(s, "cv_missed_cost", ws);
  out.config.training.logistic.positive_weight = jsonNumber(s, "positive_weight", ws);
  out.config.prepare.map2d_range = jsonNumber(s, "map2d_range_m", ws);
  out.config.prepare.scan3d_range = jsonNumber(s, "scan3d_range_m", ws);
  if (out.config.match.start_rotations < 1 || out.config.match.accept_probability < 0.0 ||
      out.config.match.accept_probability > 1.0)
    throw InputError(ws + ": start_rotations >= 1 and accept_probability in [0, 1] expected");
  const nlohmann::json& degrees = jsonField(j, "degrees", source);
  if (!degrees.is_object()) throw InputError(source + ": \"degrees\" is not an object");
  for (const auto& [key, d] : degrees.items()) {
    const std::string wd = source + ": degree " + key;
    int degree = 0;
    try {
      degree = std::stoi(key);
    } catch (const std::exception&) {
      throw InputError(wd + ": the key is not a degree");
    }
    const nlohmann::json& m = jsonField(d, "model", wd);
    if (m.is_null()) continue;
    matcher::DegreeModel dm;
    dm.radius_threshold = jsonNumber(m, "radius_threshold_m", wd);
    dm.mse2d_threshold = jsonNumber(m, "mse2d_threshold_m2", wd);
    if (m.contains("accept_probability") && !m["accept_probability"].is_null()) {
      const double t = jsonNumber(m, "accept_probability", wd);
      if (!(t >= 0.0 && t <= 1.0)) throw InputError(wd + ": accept_probability not in [0, 1]");
      dm.accept_probability = t;
    }
    const nlohmann::json& phi = jsonField(m, "phi", wd);
    const nlohmann::json& w = jsonField(m, "weights", wd);
    if (!phi.is_array() || phi.size() != matcher::kErrorElements || !w.is_array() ||
        w.size() != matcher::kErrorElements + 1)
      throw InputError(wd + ": expected " + std::to_string(matcher::kErrorElements) +
                       " Phi entries and " + std::to_string(matcher::kErrorElements + 1) +
                       " weights");
    for (const nlohmann::json& p : phi) {
      matcher::GaussianTwoClass g;
      g.mu_pos = jsonNumber(p, "mu_pos", wd);
      g.sigma_pos = jsonNumber(p, "sigma_pos", wd);
      g.n_pos = static_cast<int>(jsonNumber(p, "n_pos", wd));
      g.mu_neg = jsonNumber(p, "mu_neg", wd);
      g.sigma_neg = jsonNumber(p, "sigma_neg", wd);
      g.n_neg = static_cast<int>(jsonNumber(p, "n_neg", wd));
      if (!(g.sigma_pos > 0.0) || !(g.sigma_neg > 0.0))
        throw InputError(wd + ": a Phi sigma is not positive");
      dm.classifier.phi.push_back(g);
    }
    dm.classifier.logistic.w.resize(static_cast<Eigen::Index>(w.size()));
    for (std::size_t k = 0; k < w.size(); ++k) {
      if (!w[k].is_number()) throw InputError(wd + ": a weight is not a number");
      dm.classifier.logistic.w(static_cast<Eigen::Index>(k)) = w[k].get<double>();
    }
    out.model.degrees[degree] = dm;
  }
  return out;
}

TrainRun trainOn(const std::vector<const Dataset*>& sets, const MatcherConfig& c) {
  const auto t0 = std::chrono::steady_clock::now();
  TrainRun run;
  std::vector<matcher::LabelledSet> labelled;
  nlohmann::json provenance = nlohmann::json::array();
  for (const Dataset* ds : sets) {
    if (!ds->truth.labelled) throw InputError(ds->source + ": no pairs_truth.csv to train on");
    labelled.push_back({matcher::prepareNodes(ds->nodes, c.prepare), ds->truth.correct});
    provenance.push_back(ds->provenance);
  }
  run.result = matcher::train(labelled, c.match, c.training);
  run.model = modelJson(run.result, c, provenance);
  run.seconds = secondsSince(t0);
  return run;
}

MatchRun matchDataset(const Dataset& ds, const LoadedModel& m) {
  MatchRun run;
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<matcher::PreparedNode> nodes =
      matcher::prepareNodes(ds.nodes, m.config.prepare);
  run.prepare_seconds = secondsSince(t0);
  run.pairs = matcher::matchAll(nodes, m.model, m.config.match, &run.timing);
  // Grading: truth only from here on.
  std::vector<int> incorrect(kFunnelStages, 0), correct(kFunnelStages, 0);
  std::map<int, std::pair<std::vector<int>, std::vector<int>>> by_degree;
  std::ostringstream csv;
  csv << "i,j,truth,stage,radius_diff_m,mse2d_m2,mse3d_m2,normal_angle_rad,xi2d,xi3d,"
         "probability,status2d,status3d,x,y,z,roll,pitch,yaw\n";
  const std::size_t n = ds.nodes.size();
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const matcher::PairResult& p = run.pairs[k++];
      const bool labelled = ds.truth.labelled;
      const bool truth = labelled && ds.truth.correct[i][j];
      auto& deg = by_degree[ds.truth.degree[i]];
      if (deg.first.empty())
        deg = {std::vector<int>(kFunnelStages, 0), std::vector<int>(kFunnelStages, 0)};
      for (int r = 0; r < kFunnelStages; ++r) {
        if (!remains(p.stage, r)) continue;
        (truth ? correct : incorrect)[r]++;
        (truth ? deg.second : deg.first)[r]++;
      }
      const Eigen::Vector3d a = rpy(p.T_target_source.linear());
      const Eigen::Vector3d t = p.T_target_source.translation();
      csv << p.i << ',' << p.j << ',' << (labelled ? (truth ? "1" : "0") : "") << ','
          << matcher::toString(p.stage);
      for (int e = 0; e < matcher::kErrorElements; ++e) csv << ',' << fixed(p.errors(e), 6);
      csv << ',' << fixed(p.xi2d, 4) << ',' << fixed(p.xi3d, 4) << ',' << fixed(p.probability, 6)
          << ',' << (p.has2d ? matcher::toString(p.status2d) : "") << ','
          << (p.has3d ? matcher::toString(p.status3d) : "") << ',' << fixed(t.x()) << ','
          << fixed(t.y()) << ',' << fixed(t.z()) << ',' << fixed(a.x(), 5) << ',' << fixed(a.y(), 5)
          << ',' << fixed(a.z(), 5) << '\n';
    }
  }
  run.pairs_csv = csv.str();
  run.funnel = funnelJson(incorrect, correct);
  run.per_degree = nlohmann::json::object();
  for (const auto& [d, f] : by_degree)
    run.per_degree[std::to_string(d)] = funnelJson(f.first, f.second);
  return run;
}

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
  const char* const labels[kFunnelStages] = {"Original data set", "Degree matching",
                                             "Radii difference", "2D MSE", "Logistic regression"};
  for (int r = 0; r < kFunnelStages; ++r) {
    md << "| " << labels[r] << " | " << kPaperIncorrect[r] << " | " << kPaperCorrect[r] << " |";
    for (const auto& [name, f] : funnels)
      md << ' ' << f[r]["incorrect"].get<int>() << " | " << f[r]["correct"].get<int>() << " |";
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
    for (int r = 0; r < kFunnelStages; ++r) {
      md << "| " << labels[r] << " |";
      for (const auto& [d, f] : per_degree.items())
        md << ' ' << f[r]["incorrect"].get<int>() << " / " << f[r]["correct"].get<int>() << " |";
      md << '\n';
    }
  }
  return md.str();
}

namespace {

nlohmann::json protocolJson(const MatchRun& m, const std::string& model) {
  return {{"funnel", m.funnel}, {"per_degree", m.per_degree}, {"model", model}};
}

nlohmann::json timingJson(const MatchRun& m, double train_seconds) {
  return {{"train", train_seconds},
          {"prepare", m.prepare_seconds},
          {"degree_radius", m.timing.topological},
          {"mse2d", m.timing.mse2d},
          {"classifier", m.timing.classifier},
          {"match_total",
           m.prepare_seconds + m.timing.topological + m.timing.mse2d + m.timing.classifier}};
}

}  // namespace

OutputSet runTrainCommand(const std::vector<std::string>& paths, const std::string& out_file,
                          const std::vector<std::string>& overrides, std::string* report) {
  const MatcherConfig config = matcherConfigFromOverrides(overrides);
  std::vector<Dataset> sets;
  for (const std::string& p : paths) sets.push_back(loadDataset(p, true));
  std::vector<const Dataset*> ptrs;
  for (const Dataset& d : sets) ptrs.push_back(&d);
  const TrainRun run = trainOn(ptrs, config);
  OutputSet files;
  files.add(std::filesystem::path(out_file).filename().string(), run.model.dump(2) + "\n");
  if (report) {
    std::ostringstream r;
    r << "trained on " << sets.size() << " data set(s) in " << fixed(run.seconds, 1) << " s:";
    for (const auto& d : run.result.degrees) {
      r << " degree " << d.degree << ": " << d.pairs << " pairs (" << d.correct << " correct), "
        << d.after_mse2d << " for the classifier";
      const auto m = run.result.model.degrees.find(d.degree);
      if (m != run.result.model.degrees.end() && m->second.accept_probability)
        r << ", accept P >= " << fixed(*m->second.accept_probability, 3) << " (cross-validated)";
      r << ";";
    }
    *report = r.str();
  }
  return files;
}

OutputSet runMatchCommand(const std::string& dataset, const std::string& model_file,
                          std::string* report) {
  const LoadedModel model = modelFromJson(readFile(model_file), model_file);
  const Dataset ds = loadDataset(dataset, false);
  const MatchRun m = matchDataset(ds, model);
  nlohmann::json summary;
  summary["format"] = "mineloop.match/1";
  summary["dataset"] = ds.provenance;
  summary["model"] = model_file;
  summary["observations"] = ds.nodes.size();
  summary["pairs"] = m.pairs.size();
  summary["labelled"] = ds.truth.labelled;
  summary["correct_pairs"] = correctPairs(ds.truth);
  summary["model_protocol"] = {{"funnel", m.funnel}, {"per_degree", m.per_degree}};
  summary["timing_s"] = timingJson(m, 0.0);
  OutputSet files;
  files.add("pairs.csv", m.pairs_csv);
  files.add("summary.json", summary.dump(2) + "\n");
  files.add("table1.md", table1Markdown("Data set " + ds.source + ", model " + model_file + ".",
                                        {{"model", m.funnel}}, {{"model", m.per_degree}}));
  if (report) {
    std::ostringstream r;
    const auto& last = m.funnel.back();
    r << "matched " << m.pairs.size() << " ordered pairs in "
      << fixed(m.prepare_seconds + m.timing.topological + m.timing.mse2d + m.timing.classifier, 1)
      << " s: " << last["correct"] << " correct and " << last["incorrect"]
      << " incorrect candidates kept";
    *report = r.str();
  }
  return files;
}

RunAll runAllCommand(const Scenario& scenario,
                     const std::function<robot::SurveyProgress(const std::string&)>& progress) {
  RunAll run;
  nlohmann::json timing;
  // The test mine: generation and survey.
  auto t0 = std::chrono::steady_clock::now();
  GenerateResult g = runGenerate(scenario);
  run.files = std::move(g.files);
  run.summary = std::move(g.summary);
  timing["generation"] = secondsSince(t0);
  const SurveyStage test = runSurveyStage(scenario, g.mine, run.files, progress("survey"));
  run.summary.update(test.summary);
  timing["survey"] = test.wall_time;
  const Dataset test_set = datasetFromFiles(run.files, "dataset/", "dataset");
  const MatcherConfig config = matcherConfig(scenario.matcher);

  // Training mines: the same scenario with seeds derived from its seed.
  t0 = std::chrono::steady_clock::now();
  std::vector<Dataset> training;
  const std::vector<std::uint64_t> seeds =
      trainingSeeds(scenario.seed, scenario.matcher.training_mines);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    Scenario sc = scenario;
    sc.seed = seeds[k];
    const std::string label = "mine_" + std::to_string(k + 1);
    const worldgen::Mine mine = generateForScenario(sc);
    OutputSet files;
    runSurveyStage(
        sc, mine, files,
        progress("survey training " + std::to_string(k + 1) + "/" + std::to_string(seeds.size())));
    files.add("scenario.resolved.yaml", resolvedYaml(sc));
    training.push_back(datasetFromFiles(files, "dataset/", "training/" + label + "/dataset"));
    training.back().provenance["scenario"] = sc.name;
    training.back().provenance["seed"] = sc.seed;
    addPrefixed(run.files, files, "training/" + label + "/");
  }
  timing["training_surveys"] = secondsSince(t0);

  // Both protocols: held out (trained on the training mines) and in sample (on the test mine).
  std::vector<std::pair<std::string, nlohmann::json>> funnels, per_degree;
  run.summary["observations"] = test_set.nodes.size();
  run.summary["pairs"] =
      test_set.nodes.size() * (test_set.nodes.size() - (test_set.nodes.empty() ? 0 : 1));
  run.summary["correct_pairs"] = correctPairs(test_set.truth);
  auto protocol = [&](const std::string& name, const std::vector<const Dataset*>& sets,
                      const std::string& model_file, const std::string& pairs_file) {
    const TrainRun tr = trainOn(sets, config);
    // Matched with the model as written to model.json, so `mineloop match` with that file
    // gives this run's pairs.csv byte for byte.
    const LoadedModel model = modelFromJson(tr.model.dump(), model_file);
    const MatchRun m = matchDataset(test_set, model);
    run.files.add(model_file, tr.model.dump(2) + "\n");
    run.files.add(pairs_file, m.pairs_csv);
    run.summary[name] = protocolJson(m, model_file);
    run.summary[name]["pairs_file"] = pairs_file;
    timing[name] = timingJson(m, tr.seconds);
    funnels.emplace_back(name, m.funnel);
    per_degree.emplace_back(name, m.per_degree);
  };
  if (!training.empty()) {
    std::vector<const Dataset*> ptrs;
    for (const Dataset& d : training) ptrs.push_back(&d);
    protocol("held_out", ptrs, "model.json", "pairs.csv");
  }
  protocol("in_sample", {&test_set}, training.empty() ? "model.json" : "model_in_sample.json",
           training.empty() ? "pairs.csv" : "pairs_in_sample.csv");
  run.summary["timing_s"] = timing;
  run.files.add("table1.md", table1Markdown("Scenario '" + scenario.name + "' (seed " +
                                                std::to_string(scenario.seed) + "), " +
                                                std::to_string(seeds.size()) + " training mine(s).",
                                            funnels, per_degree));
  run.files.add("summary.json", run.summary.dump(2) + "\n");
  return run;
}

}  // namespace mineloop::app
