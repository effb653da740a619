#pragma once
/// Scenario configuration: parsed once, here, into plain structs with defaults. Every key is
/// declared once (path, type, unit, default, bounds, description) in scenario.cpp; unknown
/// keys, wrong types and out-of-range values are refused with an InputError naming the key.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "worldgen/mesh.hpp"
#include "worldgen/plan.hpp"

namespace mineloop::app {

struct VehicleSettings {
  double width = 1.5;      ///< Groundhog's width [m]
  double clearance = 0.45; ///< margin the vehicle keeps from a rib on each side [m]
};

struct Scenario {
  std::string name = "unnamed";
  std::uint64_t seed = 1;
  worldgen::MineSettings mine;
  worldgen::MeshSettings mesh;
  VehicleSettings vehicle;
};

/// One declared key.
struct ParamInfo {
  std::string key;          ///< dotted path, e.g. "mine.entry_width"
  std::string type;         ///< "int", "float", "bool", "string"
  std::string unit;         ///< e.g. "m", "deg", "" for none
  std::string default_value;
  std::string range;        ///< human-readable allowed range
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
