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

/// Median of the values (0 when empty).
double median(std::vector<double> values);

}  // namespace mineloop::app
