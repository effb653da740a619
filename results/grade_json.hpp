#pragma once
/// A grade as summary.json holds it (one definition for every writer and reader).
#include <nlohmann/json.hpp>

#include "results/grading.hpp"

namespace mineloop::results {

/// [{stage, incorrect, correct}, ...]: Table 1's rows.
nlohmann::json funnelJson(const Funnel& funnel);

/// {"3": funnel, "4": funnel, ...}
nlohmann::json perDegreeJson(const std::map<int, Funnel>& per_degree);

/// Every figure of the grade; the operating point is null when the matcher gave none
/// (`has_operating_point` false: an outside program's scores without "accepted").
nlohmann::json gradeJson(const Grade& grade, bool has_operating_point = true);

/// The wall time of a matcher's run per pair and per query [s] (not reproducible).
nlohmann::json timePerPairJson(double seconds, std::size_t pairs, std::size_t queries);

}  // namespace mineloop::results
