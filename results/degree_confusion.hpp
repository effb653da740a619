#pragma once
/// The detector's degrees against the truth: how many observations of each true degree were
/// detected with each degree (summary.json's detection.degree_confusion, the report's table,
/// and what the mapper's sensing model is learnt from on the training mines).
#include <nlohmann/json.hpp>

#include "mapper/sensing.hpp"

namespace mineloop::results {

/// Rows {true_degree, detected_degree, observations}, ordered by (true, detected), one per
/// pair that occurs.
nlohmann::json degreeConfusionJson(const mapper::DegreePairs& pairs);

}  // namespace mineloop::results
