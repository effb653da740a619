#pragma once
/// Global localization end to end: a data set's arrivals (sensed stops and odometry), one
/// matcher's pairs and calibration, the mapper, and the grade against the true map. `run`
/// calls it for every graded matcher; `mineloop localize` on a finished run's files.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/dataset.hpp"
#include "mapper/arrival.hpp"
#include "mapper/geometry.hpp"
#include "mapper/input_json.hpp"
#include "mapper/settings.hpp"
#include "matcher/calibration.hpp"
#include "matcher/matcher.hpp"
#include "results/map_grading.hpp"

namespace mineloop::app {

/// The odometry columns of trajectory.csv (t, odom_x, odom_y, odom_yaw, found by name; the
/// truth columns beside them are not read). InputError naming `source` and the line.
std::vector<mapper::OdometrySample> parseOdometryCsv(const std::string& text,
                                                     const std::string& source);

/// The stage of each pair from a pairs.csv (column "stage", names of `stages` or
/// "accepted"), keyed like PairEvidence: InputError naming `source` and the line.
void readPairStages(const std::string& text, const std::string& source,
                    const std::vector<std::string>& stages, std::vector<matcher::PairScore>& pairs);

struct Localization {
  mapper::MapperInput input;  ///< what the mapper saw (mapper_input.json), truth apart
  results::LocalizationGrade grade;
  std::vector<double> seconds;  ///< wall time per arrival [s]
  std::string csv;              ///< localization.csv
  nlohmann::json summary;       ///< summary.json's "localization"
  nlohmann::json timing;        ///< timing_s
};

/// What the mapper learns from the training mines' labelled surveys (training only; the test
/// mine's truth is never read here): the (true, detected) degree of every observation and the
/// loops between consecutive visits of a junction.
struct MapperTraining {
  mapper::DegreePairs degrees;
  std::vector<mapper::LoopSample> loops;
};

/// One training mine's share (its odometry from its trajectory.csv).
void addTrainingMine(const Dataset& mine, const std::vector<mapper::OdometrySample>& odometry,
                     double departure_distance, MapperTraining& out);

/// `settings` with each rate the scenario left to calibration (negative) learnt from
/// `training` (mapper::calibrateSensing, mapper::calibrateLoopDrift).
mapper::MapperSettings calibratedMapperSettings(mapper::MapperSettings settings,
                                                const MapperTraining& training);

/// mapper_model.json (format mineloop.mapper_model/1): the rates the mapper ran with, where
/// they came from, and the training mines' degree confusion and loops they were learnt from.
nlohmann::json mapperModelJson(const mapper::MapperSettings& declared,
                               const mapper::MapperSettings& calibrated,
                               const MapperTraining& training);

/// The rates of a mapper_model.json into `settings` where the scenario left them to
/// calibration and the model has them; InputError naming `source` and the key.
mapper::MapperSettings settingsFromMapperModel(mapper::MapperSettings settings,
                                               const nlohmann::json& model,
                                               const std::string& source);

/// The mapper over `dataset`'s arrivals (its stops and `odometry`), fed with `pairs` through
/// `calibration`, graded against the data set's true junctions. InputError when the data set
/// has no stops (observations without time_s, branch_headings_rad, arrival_heading_rad or
/// odom_local) or no truth.
Localization localizeDataset(const Dataset& dataset,
                             const std::vector<mapper::OdometrySample>& odometry,
                             const matcher::PairScores& pairs,
                             const matcher::Calibration& calibration,
                             const mapper::MapperSettings& settings);

/// The mapper on an outside program's scores of a run's test mine (`grade RUN --scores F
/// --training-scores ...`), calibrated on the same program's scores of the run's training
/// mines (matcher::outsideCalibration; the training mines' labels read for that only).
struct OutsideLocalization {
  Localization result;
  nlohmann::json calibration;  ///< matcher::calibrationJson
  std::size_t training_pairs = 0;
};
/// `training_scores`: files named after the run's training mines (mine_K.csv) or directories
/// of such files. InputError naming the file when a name is no training mine of the run, a
/// score file is bad, or `run_dir` is no run directory.
OutsideLocalization localizeOutsideScores(const std::filesystem::path& run_dir, const Dataset& test,
                                          const std::vector<matcher::PairScore>& scores,
                                          const std::vector<std::string>& training_scores);

/// The matcher name of `localize` that feeds the mapper no pairs at all: odometry, corridors
/// and the prior alone (what a matcher adds is measured against it).
inline constexpr const char* kNoMatcher = "none";

/// `mineloop localize RUN_DIR [--matcher NAME] [--set mapper.KEY=VALUE]`: the held-out model,
/// pairs and scores of a finished run's matcher (the run's first when `name` is empty;
/// kNoMatcher: no pairs).
struct LocalizeCommand {
  std::string matcher;
  Localization result;
};
LocalizeCommand runLocalizeCommand(const std::filesystem::path& run_dir, const std::string& name,
                                   const std::vector<std::string>& overrides);

}  // namespace mineloop::app
