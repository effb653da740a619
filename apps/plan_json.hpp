#pragma once
/// The plan and its truth topology as JSON (DIR/plan.json) and the generation summary.
#include <nlohmann/json.hpp>

#include "apps/scenario.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::app {

/// plan.json: geometry at the top level, ground truth under "truth" (grading only).
nlohmann::json planJson(const Scenario& scenario, const worldgen::Mine& mine);

/// Counts for summary.json (deterministic: no timings).
nlohmann::json generationSummary(const worldgen::Mine& mine);

}  // namespace mineloop::app
