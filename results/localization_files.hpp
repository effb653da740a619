#pragma once
/// The mapper's files, defined once for every writer and reader: localization.csv (one row per
/// arrival) and the "localization" object of summary.json.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "results/map_grading.hpp"

namespace mineloop::results {

/// localization.csv's columns, in order.
const std::vector<std::string>& localizationColumns();

std::string localizationCsv(const LocalizationGrade& grade);

/// The final figures: truth on top, rank and posterior, where it was lost or contradicted (as
/// observation ids), false and missed merges, and the loop closures' arrivals to settle.
nlohmann::json localizationJson(const LocalizationGrade& grade);

/// Wall time [s]: total, mean and largest per arrival (not reproducible; timing_s).
nlohmann::json localizationTimingJson(const std::vector<double>& seconds);

}  // namespace mineloop::results
