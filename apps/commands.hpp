#pragma once
/// The stages behind the CLI's subcommands. Each computes everything in memory first and
/// returns the files to write, so a failure leaves nothing behind.
#include <nlohmann/json.hpp>
#include <string>

#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "sensors/lms200.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::app {

struct GenerateResult {
  worldgen::Mine mine;
  OutputSet files;         ///< scenario.resolved.yaml, plan.json, mine.ply, map.png
  nlohmann::json summary;  ///< what summary.json holds: format, name, seed, generation counts
  nlohmann::json timing;   ///< seconds per step (not in summary.json: it is not deterministic)
};

/// The generation stage (worldgen): plan, truth topology, mesh, picture. Later stages add their
/// sections to `summary` before it is written.
GenerateResult runGenerate(const Scenario& scenario);

/// The head of every summary.json: format, scenario name, seed and the generation counts.
nlohmann::json summaryHeader(const Scenario& scenario, const worldgen::Mine& mine);

/// Plan, topology and mesh of a scenario's mine (no files).
worldgen::Mine generateForScenario(const Scenario& scenario);

/// A spinning lidar scanned beside the LMS-200s (`scan --sensor`), the vehicle driving
/// straight ahead at `speed` during its rotation.
struct LidarRequest {
  std::string model;   ///< empty: none
  double speed = 0.0;  ///< [m/s]
};

struct ScanResult {
  worldgen::Mine mine;
  Eigen::Isometry3d T_world_vehicle = Eigen::Isometry3d::Identity();
  /// One per lms200 of the scenario's sensors, in list order.
  std::vector<sensors::LaserScan> scan2d, scan3d;
  OutputSet files;  ///< scan2d/scan3d .pcd and .ply (vehicle frame), scan2d.png, summary.json
};

/// The sensors stage at one stationary pose: both lasers' 2D scans and 3D sweeps.
/// Throws InputError when the vehicle does not fit at the pose.
ScanResult runScan(const Scenario& scenario, double x, double y, double yaw_deg,
                   const LidarRequest& lidar = {});

/// Loads a scenario file with overrides; InputError on any problem.
Scenario loadScenarioFile(const std::string& path, const std::vector<std::string>& overrides,
                          std::optional<std::uint64_t> seed_override);

}  // namespace mineloop::app
