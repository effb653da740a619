#pragma once
/// The stages behind the CLI's subcommands. Each computes everything in memory first and
/// returns the files to write, so a failure leaves nothing behind.
#include <nlohmann/json.hpp>
#include <string>

#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::app {

struct GenerateResult {
  worldgen::Mine mine;
  OutputSet files;             ///< scenario.resolved.yaml, plan.json, mine.ply, map.png, summary.json
  nlohmann::json timing;       ///< seconds per step (not in summary.json: it is not deterministic)
};

/// The generation stage (worldgen): plan, truth topology, mesh, picture.
GenerateResult runGenerate(const Scenario& scenario);

/// Loads a scenario file with overrides; InputError on any problem.
Scenario loadScenarioFile(const std::string& path, const std::vector<std::string>& overrides,
                          std::optional<std::uint64_t> seed_override);

}  // namespace mineloop::app
