#include "apps/experiment.hpp"

#include <chrono>
#include <optional>

#include "apps/commands.hpp"
#include "apps/format.hpp"
#include "apps/localization.hpp"
#include "apps/resources.hpp"
#include "apps/survey_files.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "matcher/registry.hpp"

namespace mineloop::app {
namespace {

/// Seeds of the training mines: a stream of the scenario's seed, one draw per mine.
std::vector<std::uint64_t> trainingSeeds(std::uint64_t seed, int count) {
  Rng rng(seed, "matcher.training");
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < count; ++k) seeds.push_back(rng.next() >> 1);  // fits the seed's range
  return seeds;
}

/// One training mine: the scenario with a derived seed, generated and surveyed. Its
/// undrivable legs, if any, join `undrivable` with the mine's label.
Dataset surveyTrainingMine(const Scenario& scenario, std::uint64_t seed, const std::string& label,
                           const robot::SurveyProgress& progress, OutputSet& out,
                           nlohmann::json& undrivable) {
  Scenario sc = scenario;
  sc.seed = seed;
  if (sc.matcher.training_rows > 0) sc.mine.rows = sc.matcher.training_rows;
  if (sc.matcher.training_cols > 0) sc.mine.cols = sc.matcher.training_cols;
  const worldgen::Mine mine = generateForScenario(sc);
  OutputSet files;
  const SurveyStage stage = runSurveyStage(sc, mine, files, progress);
  if (stage.summary["survey"].contains("undrivable_legs")) {
    for (nlohmann::json leg : stage.summary["survey"]["undrivable_legs"]) {
      leg["mine"] = label;
      undrivable.push_back(std::move(leg));
    }
  }
  files.add("scenario.resolved.yaml", resolvedYaml(sc));
  Dataset ds = datasetFromFiles(files, "dataset/", "training/" + label + "/dataset");
  ds.provenance["scenario"] = sc.name;
  ds.provenance["seed"] = sc.seed;
  out.addAll(files, "training/" + label + "/");
  return ds;
}

ProtocolRun runProtocol(const std::string& kind, const matcher::ParamValues& params,
                        const std::string& protocol, const std::vector<const Dataset*>& sets,
                        const Dataset& test, const std::string& prefix, const std::string& suffix) {
  ProtocolRun p;
  p.protocol = protocol;
  p.model_file = prefix + "model" + suffix + ".json";
  p.pairs_file = prefix + "pairs" + suffix + ".csv";
  p.scores_file = prefix + "scores" + suffix + ".csv";
  TrainedMatcher trained = trainMatcher(kind, params, sets);
  p.model = std::move(trained.model);
  p.train_seconds = trained.seconds;
  p.run = runMatcher(*trained.matcher, test);
  return p;
}

/// The mapper fed by every graded matcher's held-out pairs (the first one's files at the top
/// level, the others' under matchers/NAME/).
/// The mapper's sensing model learnt from the training mines (mapper_model.json).
void localizeMatchers(const Scenario& scenario, RunAll& run, const Surveys& surveys,
                      nlohmann::json& timing) {
  const Dataset& test = surveys.test;
  if (test.stops.empty() || test.nodes.empty()) return;
  const std::string trajectory =
      run.files.contains("dataset/trajectory.csv") ? run.files.read("dataset/trajectory.csv") : "";
  const std::vector<mapper::OdometrySample> odometry =
      parseOdometryCsv(trajectory, "dataset/trajectory.csv");
  const mapper::MapperSettings declared = mapper::mapperSettings(scenario.mapper);
  MapperTraining training;
  for (const Dataset& d : surveys.training) {
    const std::string file = d.source + "/trajectory.csv";
    const std::string text = run.files.contains(file) ? run.files.read(file) : "";
    addTrainingMine(d, text.empty() ? std::vector<mapper::OdometrySample>{}
                                    : parseOdometryCsv(text, file),
                    declared.departure_distance, training);
  }
  const mapper::MapperSettings settings = calibratedMapperSettings(declared, training);
  const nlohmann::json model = mapperModelJson(declared, settings, training);
  run.files.add("mapper_model.json", model.dump(2) + "\n");
  run.summary["mapper_model"] = model;
  for (std::size_t m = 0; m < run.matchers.size(); ++m) {
    const MatcherResult& r = run.matchers[m];
    for (const ProtocolRun& p : r.protocols) {
      if (p.protocol != kHeldOut) continue;
      const matcher::Calibration calibration =
          matcher::matcherFromModel(p.model, p.model_file)->calibration();
      const Localization loc =
          localizeDataset(test, odometry, p.run.scores.pairs, calibration, settings);
      const std::string prefix = m == 0 ? "" : "matchers/" + r.matcher + "/";
      run.files.add(prefix + "localization.csv", loc.csv);
      nlohmann::json entry = loc.summary;
      entry["file"] = prefix + "localization.csv";
      run.summary["matchers"][r.matcher][kHeldOut]["localization"] = entry;
      if (m == 0) run.summary["localization"] = entry;
      timing["localization"][r.matcher] = loc.timing;
    }
  }
}

}  // namespace

Surveys runSurveys(const Scenario& scenario, const ProgressFactory& progress,
                   const std::filesystem::path& spool) {
  Surveys s;
  std::optional<StageMeter> meter(std::in_place);
  GenerateResult g = runGenerate(scenario);
  if (spool.empty()) {
    s.files = std::move(g.files);
  } else {
    s.files = OutputSet(spool);
    s.files.addAll(g.files);
  }
  s.summary = std::move(g.summary);
  s.timing["generation"] = meter->seconds();
  s.peak_mb["generation"] = meter->peakMb();
  meter.emplace();
  const SurveyStage test = runSurveyStage(scenario, g.mine, s.files, progress("survey"));
  s.summary.update(test.summary);
  s.timing["survey"] = test.wall_time;
  // Spooling: the test mine's clouds stay on disk, read again by the matcher when it needs them.
  s.test = datasetFromFiles(s.files, "dataset/", "dataset", !spool.empty());
  s.peak_mb["survey"] = meter->peakMb();
  meter.emplace();
  const std::vector<std::uint64_t> seeds =
      trainingSeeds(scenario.seed, scenario.matcher.training_mines);
  nlohmann::json undrivable = nlohmann::json::array();
  for (std::size_t k = 0; k < seeds.size(); ++k)
    s.training.push_back(surveyTrainingMine(
        scenario, seeds[k], "mine_" + std::to_string(k + 1),
        progress("survey training " + std::to_string(k + 1) + "/" + std::to_string(seeds.size())),
        s.files, undrivable));
  if (!undrivable.empty()) s.summary["training_undrivable_legs"] = std::move(undrivable);
  s.timing["training_surveys"] = meter->seconds();
  s.peak_mb["training_surveys"] = meter->peakMb();
  return s;
}

std::vector<MatcherResult> gradeMatchers(const Scenario& scenario, const Surveys& surveys,
                                         const std::vector<std::string>& matchers) {
  std::vector<MatcherResult> out;
  std::vector<const Dataset*> training;
  for (const Dataset& d : surveys.training) training.push_back(&d);
  for (std::size_t m = 0; m < matchers.size(); ++m) {
    const std::string& kind = matchers[m];
    const matcher::ParamValues& params = scenario.matcher.params.at(matcher::matcherInfo(kind).name);
    const std::string prefix = m == 0 ? "" : "matchers/" + kind + "/";
    MatcherResult r{kind, {}};
    // Held out names the plain files; with no training mines in sample does.
    if (!training.empty())
      r.protocols.push_back(
          runProtocol(kind, params, kHeldOut, training, surveys.test, prefix, ""));
    if (scenario.matcher.in_sample)
      r.protocols.push_back(runProtocol(kind, params, kInSample, {&surveys.test}, surveys.test,
                                        prefix, training.empty() ? "" : "_in_sample"));
    out.push_back(std::move(r));
  }
  return out;
}

RunAll runAllCommand(const Scenario& scenario, const std::vector<std::string>& names,
                     const ProgressFactory& progress, const std::filesystem::path& spool) {
  std::vector<std::string> matchers = names.empty() ? std::vector<std::string>{scenario.matcher.kind}
                                                    : names;
  for (std::size_t a = 0; a < matchers.size(); ++a) {
    matcher::matcherInfo(matchers[a]);  // InputError for an unknown name, before any work
    for (std::size_t b = 0; b < a; ++b)
      if (matchers[a] == matchers[b])
        throw InputError("--matchers: \"" + matchers[a] + "\" given twice");
  }
  Surveys surveys = runSurveys(scenario, progress, spool);
  RunAll run;
  run.files = std::move(surveys.files);
  run.summary = std::move(surveys.summary);
  nlohmann::json timing = surveys.timing, peak = surveys.peak_mb;
  std::optional<StageMeter> meter(std::in_place);
  run.matchers = gradeMatchers(scenario, surveys, matchers);
  timing["matching"] = meter->seconds();
  peak["matching"] = meter->peakMb();
  const Dataset& test = surveys.test;
  run.summary["observations"] = test.nodes.size();
  run.summary["pairs"] = test.nodes.size() * (test.nodes.size() - (test.nodes.empty() ? 0 : 1));
  run.summary["correct_pairs"] = correctPairs(test.truth);
  run.summary["matcher"] = matchers.front();
  std::vector<std::pair<std::string, nlohmann::json>> funnels, per_degree;
  for (std::size_t m = 0; m < run.matchers.size(); ++m) {
    const MatcherResult& r = run.matchers[m];
    for (const ProtocolRun& p : r.protocols) {
      run.files.add(p.model_file, p.model.dump(2) + "\n");
      run.files.addWritten(p.pairs_file, [&](std::ostream& out) { p.run.writePairsCsv(out); });
      run.files.addWritten(p.scores_file, [&](std::ostream& out) { p.run.writeScoresCsv(out); });
      nlohmann::json entry = p.run.summary;
      entry["model"] = p.model_file;
      entry["pairs_file"] = p.pairs_file;
      entry["scores_file"] = p.scores_file;
      run.summary["matchers"][r.matcher][p.protocol] = entry;
      timing["matchers"][r.matcher][p.protocol] = p.run.timing();
      if (m != 0) continue;
      // The first matcher keeps the keys summary.json has always had.
      run.summary[p.protocol] = {{"funnel", entry["funnel"]},
                                 {"per_degree", entry["per_degree"]},
                                 {"model", p.model_file},
                                 {"pairs_file", p.pairs_file}};
      timing[p.protocol] = timingJson(p.run, p.train_seconds);
      funnels.emplace_back(p.protocol, entry["funnel"]);
      per_degree.emplace_back(p.protocol, entry["per_degree"]);
    }
  }
  meter.emplace();
  localizeMatchers(scenario, run, surveys, timing);
  timing["localization_total"] = meter->seconds();
  peak["localization"] = meter->peakMb();
  timing["peak_rss_mb"] = peak;  // not reproducible either: with the wall times
  run.summary["timing_s"] = timing;
  if (matchers.front() == "paper")
    run.files.add("table1.md",
                  table1Markdown("Scenario '" + scenario.name + "' (seed " +
                                     std::to_string(scenario.seed) + "), " +
                                     std::to_string(surveys.training.size()) +
                                     " training mine(s).",
                                 funnels, per_degree));
  run.files.add("summary.json", run.summary.dump(2) + "\n");
  return run;
}

}  // namespace mineloop::app
