#pragma once
/// The matching stage: training per-degree models, matching a data set's pairs, the funnel of
/// the paper's Table 1, and `mineloop run` end to end (test mine, training mines, both
/// protocols).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/dataset.hpp"
#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "matcher/training.hpp"
#include "robot/survey.hpp"

namespace mineloop::app {

struct MatcherConfig {
  matcher::PrepareSettings prepare;
  matcher::MatchSettings match;
  matcher::TrainingSettings training;
};

/// The matcher's settings a scenario implies.
MatcherConfig matcherConfig(const MatcherScenario& scenario);

/// The default scenario's matcher settings with `matcher.*` overrides (key=value); InputError
/// for any other key.
MatcherConfig matcherConfigFromOverrides(const std::vector<std::string>& overrides);

/// model.json: settings, per-degree thresholds and classifiers, and the training data's
/// provenance.
nlohmann::json modelJson(const matcher::TrainingResult& result, const MatcherConfig& config,
                         const nlohmann::json& provenance);

struct LoadedModel {
  matcher::MatcherModel model;
  MatcherConfig config;
};
/// Reads what modelJson writes; InputError names `source` and what is wrong.
LoadedModel modelFromJson(const std::string& text, const std::string& source);

struct TrainRun {
  matcher::TrainingResult result;
  nlohmann::json model;  ///< model.json
  double seconds = 0.0;  ///< [s] wall
};
/// Trains on labelled data sets.
TrainRun trainOn(const std::vector<const Dataset*>& sets, const MatcherConfig& config);

struct MatchRun {
  std::vector<matcher::PairResult> pairs;
  matcher::MatchTiming timing;
  double prepare_seconds = 0.0;
  nlohmann::json funnel;      ///< [{stage, incorrect, correct}] (Table 1's rows)
  nlohmann::json per_degree;  ///< {"3": funnel, ...} by the source node's true degree
  std::string pairs_csv;
};
/// Every ordered pair of the data set through CompareNodes; graded when it is labelled.
MatchRun matchDataset(const Dataset& dataset, const LoadedModel& model);

/// The paper's Table 1 (Bruceton, in sample) as a funnel: [{stage, incorrect, correct}].
nlohmann::json paperFunnel();

/// table1.md: our funnels beside the paper's numbers, then each protocol's per-degree funnels.
std::string table1Markdown(
    const std::string& title, const std::vector<std::pair<std::string, nlohmann::json>>& funnels,
    const std::vector<std::pair<std::string, nlohmann::json>>& per_degree_funnels);

/// `mineloop train DATASET... -o FILE`: model.json staged under FILE's name, with the
/// matcher's settings from `matcher.*` overrides (key=value).
OutputSet runTrainCommand(const std::vector<std::string>& datasets, const std::string& out_file,
                          const std::vector<std::string>& overrides, std::string* report);

/// `mineloop match DATASET --model FILE`: pairs.csv, summary.json, table1.md.
OutputSet runMatchCommand(const std::string& dataset, const std::string& model_file,
                          std::string* report);

/// `mineloop run SCENARIO`: generation and survey of the test mine, surveys of the training
/// mines (training/mine_K/), training, matching under both protocols.
struct RunAll {
  OutputSet files;
  nlohmann::json summary;
};
RunAll runAllCommand(const Scenario& scenario,
                     const std::function<robot::SurveyProgress(const std::string&)>& progress);

}  // namespace mineloop::app
