#pragma once
/// The matching stage for any matcher of the registry: training on labelled data sets into a
/// model file, scoring a data set's ordered pairs, grading them when it is labelled, and the
/// files of each (model.json, scores.csv, pairs.csv); the paper's Table 1; the `train`,
/// `match` and `grade` commands.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "apps/dataset.hpp"
#include "apps/output.hpp"
#include "matcher/registry.hpp"
#include "results/grading.hpp"

namespace mineloop::app {

/// Declared values of `kind` with `matcher.*` overrides (key=value, the scenario's keys:
/// matcher.NAME for the paper, matcher.KIND.NAME for the others); InputError for any other key.
matcher::ParamValues matcherParamsFromOverrides(const std::string& kind,
                                                const std::vector<std::string>& overrides);

struct TrainedMatcher {
  std::unique_ptr<matcher::Matcher> matcher;  ///< loaded from `model`, as a model file would be
  nlohmann::json model;                       ///< model.json, with the training provenance
  double seconds = 0.0;                       ///< [s] wall
};
/// Builds `kind` with `params` and trains it on labelled data sets.
TrainedMatcher trainMatcher(const std::string& kind, const matcher::ParamValues& params,
                            const std::vector<const Dataset*>& sets);

/// The truth grading needs, from a labelled data set.
results::PairTruth pairTruth(const Dataset& dataset);

/// One matcher on one data set: every ordered pair scored, graded when the set is labelled.
struct MatcherRun {
  std::string matcher;
  std::vector<std::string> stages;
  matcher::ScoreRun scores;
  double seconds = 0.0;                 ///< [s] wall of scoreAll
  std::size_t observations = 0;         ///< the queries
  std::optional<results::Grade> grade;  ///< labelled data sets only
  std::vector<matcher::FeatureDecl> features;  ///< the matcher's, pairs.csv's columns
  std::vector<std::vector<char>> correct;      ///< the truth pairs.csv carries (none: unlabelled)
  bool with_transform = false;                 ///< scores.csv has the transform columns
  /// pairs.csv and scores.csv, written as they are staged: N^2 rows, gigabytes at a mine's size.
  void writePairsCsv(std::ostream& out) const;
  void writeScoresCsv(std::ostream& out) const;
  /// summary.json's entry: the grade's figures (reproducible; the wall time is in timing()).
  nlohmann::json summary;
  /// The wall time of scoring, per pair and per query [s] (summary.json's timing_s).
  nlohmann::json timing() const;
};
MatcherRun runMatcher(const matcher::Matcher& matcher, const Dataset& dataset);
/// runMatcher's grading and files of pairs already scored (every ordered pair, in order);
/// `seconds` [s] is the scoring's wall time.
MatcherRun gradeScores(const matcher::Matcher& matcher, const Dataset& dataset,
                       matcher::ScoreRun scores, double seconds);

/// {train, <each step of the matcher>, match_total} [s].
nlohmann::json timingJson(const MatcherRun& run, double train_seconds);

/// The paper's Table 1 (Bruceton, in sample) as a funnel: [{stage, incorrect, correct}].
nlohmann::json paperFunnel();

/// table1.md: our funnels beside the paper's numbers, then each protocol's per-degree funnels.
std::string table1Markdown(
    const std::string& title, const std::vector<std::pair<std::string, nlohmann::json>>& funnels,
    const std::vector<std::pair<std::string, nlohmann::json>>& per_degree_funnels);

/// `mineloop train DATASET... -o FILE [--matcher NAME]`: model.json staged under FILE's name,
/// with the matcher's settings from `matcher.*` overrides (key=value).
OutputSet runTrainCommand(const std::vector<std::string>& datasets, const std::string& out_file,
                          const std::string& kind, const std::vector<std::string>& overrides,
                          std::string* report);

/// `mineloop match DATASET --model FILE [--matcher NAME]`: pairs.csv, scores.csv,
/// summary.json, and for the paper table1.md. The model file says which matcher it is;
/// `kind`, when not empty, must agree (InputError otherwise).
/// With a `spool` directory (OutputSet), the data set's clouds are read when the matcher asks
/// and the pair files are staged on disk.
OutputSet runMatchCommand(const std::string& dataset, const std::string& model_file,
                          const std::string& kind, std::string* report,
                          const std::filesystem::path& spool = {});
/// The files `match` writes of a graded run on `dataset` with `model_file`.
OutputSet matchFiles(const MatcherRun& run, const Dataset& dataset, const std::string& model_file,
                     std::string* report, const std::filesystem::path& spool = {});

/// `mineloop grade DATASET --scores FILE.csv`: an outside program's scores graded exactly
/// like a built-in matcher's (summary.json with the same keys). With `training_scores` (the
/// same program's scores of a run's training mines, files named after them: mine_K.csv, or
/// directories holding such files), DATASET is that run's directory, the scores are
/// calibrated on them and the mapper runs on the test mine's pairs (localization.csv and
/// the "localization" key, as a built-in matcher's).
OutputSet runGradeCommand(const std::string& dataset, const std::string& scores_file,
                          const std::string& name, std::string* report,
                          const std::vector<std::string>& training_scores = {});

}  // namespace mineloop::app
