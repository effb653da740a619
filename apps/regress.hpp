#pragma once
/// `mineloop regress DIR --reference REF`: a run's funnels against a committed reference.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "results/regression.hpp"

namespace mineloop::app {

/// The judged fields of a summary.json (or of a reference file); InputError names `where`.
results::RunRecord runRecord(const nlohmann::json& summary, const std::string& where);

/// The reference file of a run: its summary's judged fields, with the scenario's name and seed.
nlohmann::json referenceJson(const nlohmann::json& summary, const std::string& where);

/// Reads DIR/summary.json (or a summary file) as JSON; InputError when it cannot.
nlohmann::json readSummary(const std::filesystem::path& dir_or_file);

}  // namespace mineloop::app
