#pragma once
/// The regression check: a run's funnels against a committed reference, with stated
/// tolerances. It fails when recall drops or false positives rise by more than they allow.
#include <map>
#include <string>
#include <vector>

#include "results/funnel.hpp"

namespace mineloop::results {


/// The mapper fed by one matcher (summary.json's matchers.NAME.held_out.localization).
struct MapRecord {
  bool truth_on_top = false;
  int false_merges = 0, missed_merges = 0, closures_settled = 0;
};

/// What a run is judged on (from its summary.json).
struct RunRecord {
  int observations = 0, correct_pairs = 0;
  double degree_accuracy = 0.0;
  std::map<std::string, std::vector<FunnelRow>> protocols;  ///< "held_out", "in_sample"
  std::map<std::string, MapRecord> maps;                    ///< by matcher
};

struct RegressionTolerance {
  double recall_drop = 0.02;           ///< largest allowed drop of correct / correct_pairs
  int fp_rise = 2;                     ///< incorrect pairs may rise by this many ...
  double fp_rise_fraction = 0.10;      ///< ... or this fraction of the reference, if larger
  double degree_accuracy_drop = 0.02;  ///< largest allowed drop of the detection's accuracy
  int merge_rise = 2;     ///< the best map's false or missed merges may rise by this many pairs
  int settled_drop = 2;   ///< loop closures settled may drop by this many
};

struct RegressionLine {
  std::string what;  ///< e.g. "held_out mse2d correct"
  std::string reference, current, allowed;
  bool ok = true;
};

struct RegressionReport {
  std::vector<RegressionLine> lines;
  bool passed = true;
  /// The comparison as a Markdown table, failures marked.
  std::string table() const;
};

/// Every stage of every protocol of `reference` against `current` (a protocol missing from
/// `current` fails), and the mapper of every matcher the reference has one for (the true map
/// on top must stay there; merges and settled closures within the tolerance). The observation and correct-pair counts must be equal: otherwise the
/// funnels do not count the same pairs.
RegressionReport compareRuns(const RunRecord& reference, const RunRecord& current,
                             const RegressionTolerance& tolerance = {});

}  // namespace mineloop::results
