#pragma once
/// The survey stage: drive the route, record the data set, grade node detection.
#include <nlohmann/json.hpp>

#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "robot/survey.hpp"

namespace mineloop::app {

/// The survey settings a scenario implies (both lasers with their mounts, vehicle, odometry).
robot::SurveySettings surveySettings(const Scenario& scenario);

struct SurveyStage {
  robot::SurveyResult survey;
  double wall_time = 0.0;  ///< [s] of the survey itself (route, driving, sensing, detection)
  nlohmann::json summary;  ///< "survey", "detection", "sim" sections of summary.json
};

/// Runs the survey on a generated mine and stages its files under `dataset/` plus survey.png.
SurveyStage runSurveyStage(const Scenario& scenario, const worldgen::Mine& mine, OutputSet& files,
                           const robot::SurveyProgress& progress = {});

struct SurveyRun {
  SurveyStage stage;
  OutputSet files;  ///< dataset/, survey.png, summary.json, scenario.resolved.yaml (and the
                    ///< generation's files when asked for)
};

/// `mineloop survey` (with_generation = false) and `mineloop run` (generation, then survey):
/// everything computed in memory, nothing written.
SurveyRun runSurveyCommand(const Scenario& scenario, bool with_generation,
                           const robot::SurveyProgress& progress = {});

}  // namespace mineloop::app
