#pragma once
/// The training-data export: every observation (2D map, 3D cloud with normals, degree, radius)
/// and every labelled ordered pair (truth, the truth relative transform, the matcher's values)
/// of one or more data sets, in one HDF5 file. The layout is docs/export.md.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/dataset.hpp"
#include "matcher/compare.hpp"

namespace mineloop::app {

/// One data set of the file: its observations and truth, and the matcher's result of each
/// ordered pair (matchDataset's order: i major, j minor).
struct ExportedSet {
  const Dataset* dataset = nullptr;
  const std::vector<matcher::PairResult>* pairs = nullptr;
  bool retrieval = false;  ///< the model's retrieval stage was on (pairs/stage names it)
};

/// What the pipeline's values were computed with.
struct ExportModel {
  std::string protocol;  ///< "in_sample" (trained on the exported data sets) or "given"
  std::string file;      ///< the model file when given
  nlohmann::json model;  ///< model.json
};

/// T_j_i = T_world_node_j^-1 * T_world_node_i: maps points of node i (source) into node j's
/// (target) frame, the convention of PairResult::T_target_source.
Eigen::Isometry3d truthTransform(const DatasetTruth& truth, std::size_t i, std::size_t j);

/// Writes `file` atomically (a temporary file in the same directory, then a rename; the
/// temporary is removed on any error). Every set must be labelled and have truth poses.
/// InputError names the file and what failed.
void writeExportFile(const std::filesystem::path& file, const std::vector<ExportedSet>& sets,
                     const ExportModel& model);

/// `mineloop export DATASET... -o FILE [--model MODEL] [--set matcher.key=value]`: matches
/// every labelled data set with MODEL, or without it with a model trained on the data sets
/// themselves, and writes FILE.
void runExportCommand(const std::vector<std::string>& datasets, const std::string& out_file,
                      const std::string& model_file, const std::vector<std::string>& overrides,
                      std::string* report);

}  // namespace mineloop::app
