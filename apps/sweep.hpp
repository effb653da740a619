#pragma once
/// `mineloop sweep SWEEP.yaml -o DIR`: a base scenario run end to end at every point of a grid
/// of parameter values, a number of seeds per point. Items are independent and deterministic:
/// they run in parallel, are split across MPI ranks or --shard i/N, are skipped when already
/// finished, and merge into the same bytes whatever the split.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apps/scenario.hpp"

namespace mineloop::app {

struct SweepParameter {
  std::string key;                  ///< scenario key, e.g. "sensor.range_sigma"
  std::vector<std::string> values;  ///< YAML scalars, as `--set key=value` takes them
};

struct SweepSpec {
  std::string name;
  std::filesystem::path base;     ///< base scenario (relative paths: to the sweep file)
  std::uint64_t seed = 1;         ///< the sweep's seed
  int seeds = 1;                  ///< seeds per point
  std::vector<std::string> sets;  ///< key=value applied to every item
  std::vector<SweepParameter> parameters;
  /// The parameters vary together (point k: the k-th value of each, all lists of one length)
  /// instead of over their grid: a ladder of mine sizes sets rows and columns at once.
  bool zip = false;
};

/// Parses SWEEP.yaml; unknown keys, empty lists and malformed values are InputErrors that name
/// `source` and the key.
SweepSpec parseSweep(const std::string& yaml_text, const std::filesystem::path& source);

struct SweepItem {
  int index = 0;  ///< point * seeds + seed_index
  int point = 0, seed_index = 0;
  std::uint64_t seed = 0;           ///< the scenario seed of every item with this seed_index
  std::vector<std::string> values;  ///< one per parameter
  Scenario scenario;                ///< base + sets + values, seeded
};

/// Every item, in index order (the first parameter varies slowest). Each item's scenario is
/// parsed here, so a bad value fails before anything runs. Seeds come from the sweep's seed
/// and the seed index (stream "sweep.seed"): every point sees the same mines.
std::vector<SweepItem> sweepItems(const SweepSpec& spec);

/// Which of `count` items this process runs: index % parts == part.
struct SweepSplit {
  int part = 0, parts = 1;
};
/// "i/N" with 0 <= i < N; InputError otherwise.
SweepSplit parseShard(const std::string& text);

struct SweepProgress {
  int to_run = 0, already_done = 0;
  std::function<void(const SweepItem&, double seconds, const std::string& status)> item_done;
};

/// Runs this split's unfinished items (at most `jobs` at once; 0 = all cores) and writes
/// DIR/items/item_NNNN.json atomically for each. A finished item is read back and checked to
/// come from the same scenario (InputError if not).
void runSweepItems(const SweepSpec& spec, const std::vector<SweepItem>& items,
                   const std::filesystem::path& dir, SweepSplit split, int jobs,
                   SweepProgress& progress);

/// When every item is finished, merges the item files into DIR/sweep.csv (one row per item,
/// deterministic), sweep.json (the spec) and sweep_timing.csv (wall times, not reproducible).
/// Returns the indices of the items not finished yet (then nothing is written).
std::vector<int> mergeSweep(const SweepSpec& spec, const std::vector<SweepItem>& items,
                            const std::filesystem::path& dir);

}  // namespace mineloop::app
