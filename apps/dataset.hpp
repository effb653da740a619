#pragma once
/// Reading a survey's data set back (DIR/dataset/): node records for the matcher from the
/// sensed fields only, and the truth for grading and training kept apart.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/output.hpp"
#include "matcher/node.hpp"

namespace mineloop::app {

/// Grading and training only: never passed to the matcher.
struct DatasetTruth {
  bool labelled = false;                   ///< pairs_truth.csv was there
  std::vector<std::vector<char>> correct;  ///< [i][j] by position in `nodes`
  std::vector<int> degree;                 ///< true degree per node (0 when unknown)
};

struct Dataset {
  std::string source;         ///< where it was read from
  nlohmann::json provenance;  ///< scenario name and seed when known, source, observations
  std::vector<matcher::NodeRecord> nodes;
  DatasetTruth truth;
};

/// Returns the bytes of a data-set file by name (e.g. "observations.json"); throws InputError
/// when it is missing.
using FileReader = std::function<std::string(const std::string& name)>;

/// Parses observations.json, its PCDs and (when `labels`) pairs_truth.csv. InputError names
/// the file and what is wrong.
Dataset parseDataset(const FileReader& read, const std::string& source, bool labels);

/// A data set on disk: DIR/dataset/ or DIR itself. Labels are read when pairs_truth.csv exists
/// (required when `require_labels`).
Dataset loadDataset(const std::filesystem::path& dir, bool require_labels);

/// The data set staged under `prefix` ("dataset/") of `files`, as it would be read from disk.
Dataset datasetFromFiles(const OutputSet& files, const std::string& prefix,
                         const std::string& source);

}  // namespace mineloop::app
