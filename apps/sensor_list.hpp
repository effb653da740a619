#pragma once
/// The scenario's `sensors:` list: which range sensors the vehicle carries and where.
///
///   sensors:
///     - {model: lms200, mount: {x: 0.9, z: 0.85}}
///     - {model: vlp16, mount: {x: 0.0, z: 1.2, yaw_deg: 0.0}}
///
/// Models: `lms200` (a SICK LMS-200 on a tilt unit; the unit's settings are the `sensor.*`
/// keys, shared by every lms200 of the list) and the spinning lidar presets of
/// sensors/spinning_lidar.hpp (`vlp16`, `os1_64`). A mount's keys default to x 0, y 0,
/// z 0.85, yaw_deg 0 for an lms200 and z 1.2 for a lidar (on a mast above the vehicle).
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace mineloop::app {

/// Where a sensor sits on the vehicle (x forward, y left, z up from the ground).
struct LaserMount {
  double x = 0.0, y = 0.0, z = 0.85;  ///< [m]
  double yaw_deg = 0.0;               ///< [deg] 0 faces forward, 180 backward
};

struct MountedSensor {
  std::string model = "lms200";
  LaserMount mount;
  bool isLaser() const { return model == "lms200"; }
};

/// Groundhog's pair: LMS-200s front and back (the paper, Sec. 2.1).
std::vector<MountedSensor> groundhogSensors();

/// Parses the list; InputError naming `where` and the entry (`sensors[1].mount.z`).
std::vector<MountedSensor> parseSensorList(const YAML::Node& list, const std::string& where);

/// The list as one line of flow YAML (every mount key written), which parseSensorList reads.
std::string sensorListYaml(const std::vector<MountedSensor>& sensors);

}  // namespace mineloop::app
