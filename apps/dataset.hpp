#pragma once
/// Reading a survey's data set back (DIR/dataset/): node records for the matcher from the
/// sensed fields only, and the truth for grading and training kept apart.
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/output.hpp"
#include "common/pcd.hpp"
#include "mapper/arrival.hpp"
#include "matcher/node.hpp"
#include "matcher/node_source.hpp"

namespace mineloop::app {

/// Grading and training only: never passed to the matcher.
struct DatasetTruth {
  bool labelled = false;                   ///< pairs_truth.csv was there
  std::vector<std::vector<char>> correct;  ///< [i][j] by position in `nodes`
  std::vector<int> degree;                 ///< true degree per node (0 when unknown)
  std::vector<int> junction;               ///< true junction id per node (-1 when unknown)
  /// True poses, when every observation has truth.T_world_vehicle: the vehicle at the stop,
  /// and the node frame (the vehicle frame with its origin moved to the detected node,
  /// T_world_vehicle * Translation(node_local.x, node_local.y, 0), the frame of the 3D scan).
  bool poses = false;
  std::vector<Eigen::Isometry3d> T_world_vehicle;
  std::vector<Eigen::Isometry3d> T_world_node;
};

/// Ordered pairs of the same junction (0 when unlabelled).
std::size_t correctPairs(const DatasetTruth& truth);

struct Dataset {
  std::string source;         ///< where it was read from
  nlohmann::json provenance;  ///< scenario name and seed when known, source, observations
  /// The sensed records. In a data set read lazily their clouds are empty here and `lazy`
  /// loads each record whole, from where it was read, when asked (nodeSource).
  std::vector<matcher::NodeRecord> nodes;
  std::shared_ptr<const matcher::NodeSource> lazy;
  /// Odometry pose at each stop (x [m], y [m], yaw [rad]), sensed but not used by the
  /// matcher; NaN when observations.json has none.
  std::vector<Eigen::Vector3d> odom_local;
  /// What the mapper needs of each stop (time_s, branch_headings_rad, arrival_heading_rad,
  /// odom_local, node_local, degree); empty unless every observation has them.
  std::vector<mapper::SensedStop> stops;
  DatasetTruth truth;
};

/// Returns the bytes of a data-set file by name (e.g. "observations.json"); throws InputError
/// when it is missing.
using FileReader = std::function<std::string(const std::string& name)>;

/// Returns the cloud of a data-set PCD by name (e.g. "map2d_000.pcd"); throws InputError
/// naming the file when it is missing or corrupt.
using CloudReader = std::function<CloudColumns(const std::string& name)>;

/// Parses observations.json (through `read`), its PCDs (through `clouds`) and (when `labels`)
/// pairs_truth.csv. Only the sensed fields are required (docs/dataset.md): "truth" and
/// "odom_local" are optional. Points with a non-finite coordinate are dropped, and a
/// non-finite normal becomes (0, 0, 0) (no normal). InputError names the file and what is
/// wrong.
/// With `lazy`, every cloud is read and checked here, then dropped: Dataset::lazy reads it
/// again through `clouds` (which must then own what it reads from).
Dataset parseDataset(const FileReader& read, const CloudReader& clouds, const std::string& source,
                     bool labels, bool lazy = false);

/// The same, with the PCDs decoded from `read`'s bytes by decodePcd (the project's own binary
/// PCD, as the survey writes it).
Dataset parseDataset(const FileReader& read, const std::string& source, bool labels);

/// A data set on disk: DIR/dataset/ or DIR itself, its PCDs read by PCL's reader (any PCD
/// encoding and field type, readPcdFile). Labels are read when pairs_truth.csv exists
/// (required when `require_labels`). With `lazy`, the clouds are read again from the files
/// when a matcher asks (parseDataset).
Dataset loadDataset(const std::filesystem::path& dir, bool require_labels, bool lazy = false);

/// The data set staged under `prefix` ("dataset/") of `files`, as it would be read from disk
/// (the run's own binary PCDs, decoded by decodePcd). With `lazy`, the set keeps a copy of
/// `files` (spooled files are not copied: best with a spooling set) to read clouds from.
Dataset datasetFromFiles(const OutputSet& files, const std::string& prefix,
                         const std::string& source, bool lazy = false);

/// The records of a data set for a matcher: the lazy loader, or its nodes in memory.
std::shared_ptr<const matcher::NodeSource> nodeSource(const Dataset& dataset);

}  // namespace mineloop::app
