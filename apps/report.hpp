#pragma once
/// `mineloop report DIR`: the data DIR/report.md's figures are drawn from (DIR/report/*.csv,
/// *.json), then the figures and report.md themselves, drawn by results/plot_report.py.
#include <filesystem>
#include <string>

#include "apps/output.hpp"

namespace mineloop::app {

/// Reads a `mineloop run` directory (summary.json, pairs.csv, pairs_in_sample.csv,
/// dataset/) and stages report/funnel.csv, track.csv, nodes.csv, curves.csv, curves.json,
/// overlays.json and the overlay clouds. InputError names the file and what is wrong.
OutputSet reportData(const std::filesystem::path& dir);

/// Runs `script` (a results/plot_*.py) on `dir` with Debian's Python (MINELOOP_PYTHON
/// overrides /usr/bin/python3). Throws InputError when the script reports bad input (exit 2)
/// and std::runtime_error when it cannot run.
void runPlotScript(const std::string& script, const std::filesystem::path& dir);

/// Where the plotting scripts are: MINELOOP_RESULTS_DIR, or the source tree's results/.
std::filesystem::path resultsScriptDir();

}  // namespace mineloop::app
