#pragma once
/// Scenario configuration: parsed once, here, into plain structs with defaults. Every key is
/// declared once (path, type, unit, default, bounds, description) in scenario.cpp; unknown
/// keys, wrong types and out-of-range values are refused with an InputError naming the key.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mapper/settings.hpp"
#include "matcher/params.hpp"
#include "apps/sensor_list.hpp"
#include "robot/controller.hpp"
#include "robot/survey.hpp"
#include "robot/odometry.hpp"
#include "sensors/lms200.hpp"
#include "sensors/spinning_lidar.hpp"
#include "worldgen/changes.hpp"
#include "worldgen/mesh.hpp"
#include "worldgen/plan.hpp"

namespace mineloop::app {

struct VehicleSettings {
  double width = 1.5;       ///< Groundhog's width [m]
  double clearance = 0.45;  ///< margin the vehicle keeps from a rib on each side [m]
};

/// The sensors the vehicle carries (key `sensors`, Groundhog's two LMS-200s by default) and
/// the settings every LMS-200 of them shares (keys sensor.*).
struct SensorSettings {
  SensorSettings();
  sensors::LaserSettings laser;
  std::vector<MountedSensor> mounted = groundhogSensors();
  /// Every spinning lidar model's declared parameters (sensors/spinning_lidar.hpp), by model:
  /// keys lidar.MODEL.NAME.
  std::map<std::string, ParamValues> lidar_params;
  /// The settings of one laser with its mount pose filled in.
  sensors::LaserSettings at(const LaserMount& mount) const;
  /// A spinning lidar's preset with its declared values and mount pose; InputError if invalid.
  sensors::SpinningLidarSettings lidarAt(const MountedSensor& sensor) const;
};

/// The survey's settings that a scenario sets (the rest keep robot/'s defaults).
struct RobotSettings {
  double mass = 700.0;  ///< [kg]
  robot::OdometrySettings odometry;
  robot::ControllerSettings controller;
  double approach = 10.0, depart = 4.0, scan_spacing = 0.25;  ///< [m]
  double octomap_resolution = 0.2;                            ///< [m]
  int max_legs = 0;
  bool drive_through = robot::SurveySettings{}.drive_through;
  double slice_elevation_deg = robot::SurveySettings{}.slice_elevation_deg;  ///< [deg]
  double cloud_radius = robot::SurveySettings{}.cloud_radius;                ///< [m]
  double cloud_range = robot::SurveySettings{}.cloud_range;                  ///< [m]
};

/// The matching stage of `mineloop run`: which matcher, how many training mines, and the
/// declared parameters of every registered matcher (matcher/registry.hpp; the schema's
/// matcher.* keys are built from those declarations).
struct MatcherScenario {
  MatcherScenario();
  std::string kind = "paper";  ///< the matcher `run` grades (first, with --matchers)
  int training_mines = 4;      ///< surveyed mines to train on (held-out protocol)
  /// Pillar rows and columns of the training mines; 0: the test mine's (a large test mine
  /// can train on mines of the size a matcher is trained on in practice).
  int training_rows = 0, training_cols = 0;
  bool in_sample = true;  ///< also train on the test mine and grade that (the paper's protocol)
  std::map<std::string, matcher::ParamValues> params;  ///< by matcher name, every one declared
};

struct Scenario {
  std::string name = "unnamed";
  std::uint64_t seed = 1;
  worldgen::MineSettings mine;
  worldgen::ChangeSettings changes;  ///< keys mine.changes.*: what changes between passes
  worldgen::MeshSettings mesh;
  VehicleSettings vehicle;
  SensorSettings sensor;
  RobotSettings robot;
  MatcherScenario matcher;
  /// The mapper's declared parameters (mapper/settings.hpp), keys mapper.NAME.
  matcher::ParamValues mapper{mapper::mapperParams()};
  /// The directory the scenario's relative paths (mine.plan.file) are read from: the scenario
  /// file's own. Not a key.
  std::string base_dir;
};

/// One declared key.
struct ParamInfo {
  std::string key;   ///< dotted path, e.g. "mine.entry_width"
  std::string type;  ///< "int", "float", "bool", "string"
  std::string unit;  ///< e.g. "m", "deg", "" for none
  std::string default_value;
  std::string range;  ///< human-readable allowed range
  std::string description;
};

/// Every key of the schema, in declaration order.
std::vector<ParamInfo> scenarioSchema();

/// Parses a scenario from YAML text, then applies `--set key=value` overrides and the
/// `--seed` override. `source` names the text in error messages. Derived fields are filled
/// (mine.min_passage from the vehicle) and `mine.uniform` is applied, so the result is what
/// the stages use.
Scenario parseScenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides = {},
                       std::optional<std::uint64_t> seed_override = std::nullopt);

/// The fully resolved scenario as YAML (every key, in schema order).
std::string resolvedYaml(const Scenario& scenario);

/// The schema as a Markdown table (scenarios/README.md embeds it).
std::string schemaMarkdown();

}  // namespace mineloop::app
