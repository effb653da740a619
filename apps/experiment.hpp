#pragma once
/// The experiment of `mineloop run`: generation and survey of the test mine, surveys of the
/// training mines, then for each matcher both protocols (held out: trained on the training
/// mines; in sample: trained on the test mine, as the paper did), graded against the truth.
/// One typed result; the CLI, sweeps and the regression suite read it.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/dataset.hpp"
#include "apps/matching.hpp"
#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "robot/survey.hpp"

namespace mineloop::app {

/// The protocol names, in the order they run (one definition for writers and readers).
inline constexpr const char* kHeldOut = "held_out";
inline constexpr const char* kInSample = "in_sample";

using ProgressFactory = std::function<robot::SurveyProgress(const std::string& stage)>;

/// The surveyed mines: the test mine's files and summary so far, its data set, the training
/// mines' data sets (their files staged under training/mine_K/ in `files`).
struct Surveys {
  OutputSet files;
  nlohmann::json summary;
  Dataset test;
  std::vector<Dataset> training;
  nlohmann::json timing;  ///< [s] generation, survey, training_surveys
  nlohmann::json peak_mb;  ///< [MB] each of those stages' peak resident memory
};
/// With a `spool` directory, the files are staged there as they are made (OutputSet).
Surveys runSurveys(const Scenario& scenario, const ProgressFactory& progress,
                   const std::filesystem::path& spool = {});

/// One matcher under one protocol.
struct ProtocolRun {
  std::string protocol;  ///< kHeldOut or kInSample
  std::string model_file, pairs_file, scores_file;  ///< where run writes them
  nlohmann::json model;
  double train_seconds = 0.0;
  MatcherRun run;
};

struct MatcherResult {
  std::string matcher;
  std::vector<ProtocolRun> protocols;
};

/// Every matcher of `matchers` (registry names, the first one's files at the top level, the
/// others' under matchers/NAME/) trained and graded under both protocols.
std::vector<MatcherResult> gradeMatchers(const Scenario& scenario, const Surveys& surveys,
                                         const std::vector<std::string>& matchers);

struct RunAll {
  OutputSet files;
  nlohmann::json summary;
  std::vector<MatcherResult> matchers;
};
/// `mineloop run SCENARIO [--matchers a,b,...]`: matchers empty means the scenario's
/// matcher.kind alone. With a `spool` directory, large files are staged there as they are made
/// instead of in memory (OutputSet; best inside the directory the files will be committed to).
RunAll runAllCommand(const Scenario& scenario, const std::vector<std::string>& matchers,
                     const ProgressFactory& progress, const std::filesystem::path& spool = {});

}  // namespace mineloop::app
