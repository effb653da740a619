#pragma once
/// `mineloop report DIR`: the data DIR/report.md's figures are drawn from (DIR/report/*.csv,
/// *.json), then the figures and report.md themselves, drawn by results/plot_report.py.
#include <filesystem>
#include <string>
#include <vector>

#include "apps/output.hpp"
#include "results/grading.hpp"

namespace mineloop::app {

/// Reads a `mineloop run` directory (summary.json, pairs.csv, pairs_in_sample.csv,
/// dataset/) and stages report/funnel.csv, track.csv, nodes.csv, curves.csv, curves.json,
/// overlays.json and the overlay clouds. InputError names the file and what is wrong.
OutputSet reportData(const std::filesystem::path& dir);

/// One matcher's grade under one protocol, as the side-by-side report shows it.
struct GradedMatcher {
  std::string matcher, protocol;
  results::Grade grade;
  bool has_operating_point = true;
};

/// report/matchers.csv (every figure of each grade, one row per matcher and protocol) and
/// report/matcher_curves.csv (their ROC and PR curves).
OutputSet matcherReport(const std::vector<GradedMatcher>& graded);

/// Runs `script` (a results/plot_*.py) on `dir` with Debian's Python (MINELOOP_PYTHON
/// overrides /usr/bin/python3). Throws InputError when the script reports bad input (exit 2)
/// and std::runtime_error when it cannot run.
void runPlotScript(const std::string& script, const std::filesystem::path& dir);

/// Where the plotting scripts are: MINELOOP_RESULTS_DIR, or the source tree's results/.
std::filesystem::path resultsScriptDir();

}  // namespace mineloop::app
