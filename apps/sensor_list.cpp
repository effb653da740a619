#include "apps/sensor_list.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <sstream>

#include "apps/format.hpp"
#include "common/error.hpp"
#include "sensors/spinning_lidar.hpp"

namespace mineloop::app {
namespace {

double mountValue(const YAML::Node& n, const std::string& key, double lo, double hi) {
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    throw InputError(key + ": expected a number, got '" + (n.IsScalar() ? n.Scalar() : "<not a scalar>") + "'");
  if (v < lo || v > hi)
    throw InputError(key + " = " + n.Scalar() + " is out of range [" + shortest(lo) + ", " +
                     shortest(hi) + "]");
  return v;
}

LaserMount parseMount(const YAML::Node& n, const std::string& key, LaserMount m) {
  if (!n.IsMap()) throw InputError(key + ": expected a mapping of x, y, z, yaw_deg");
  for (const auto& kv : n) {
    const std::string name = kv.first.Scalar(), at = key + "." + name;
    if (name == "x") m.x = mountValue(kv.second, at, -5.0, 5.0);
    else if (name == "y") m.y = mountValue(kv.second, at, -3.0, 3.0);
    else if (name == "z") m.z = mountValue(kv.second, at, 0.1, 3.0);
    else if (name == "yaw_deg") m.yaw_deg = mountValue(kv.second, at, -180.0, 180.0);
    else throw InputError("unknown key '" + at + "' (a mount has x, y, z, yaw_deg)");
  }
  return m;
}

MountedSensor parseEntry(const YAML::Node& n, const std::string& key) {
  if (!n.IsMap()) throw InputError(key + ": expected a mapping with model and mount");
  const YAML::Node model = n["model"];
  if (!model || !model.IsScalar()) throw InputError(key + ".model: missing (lms200, vlp16, os1_64)");
  MountedSensor s;
  s.model = model.Scalar();
  if (!s.isLaser()) {
    try {
      sensors::spinningLidarPreset(s.model);
    } catch (const InputError& e) {
      throw InputError(key + ".model: " + e.what() + " (or lms200)");
    }
    s.mount.z = 1.2;
  }
  for (const auto& kv : n) {
    const std::string name = kv.first.Scalar();
    if (name == "mount") s.mount = parseMount(kv.second, key + ".mount", s.mount);
    else if (name != "model") throw InputError("unknown key '" + key + "." + name + "' (model, mount)");
  }
  return s;
}

}  // namespace

std::vector<MountedSensor> groundhogSensors() {
  return {{"lms200", {0.9, 0.0, 0.85, 0.0}}, {"lms200", {-0.9, 0.0, 0.85, 180.0}}};
}

std::vector<MountedSensor> parseSensorList(const YAML::Node& list, const std::string& where) {
  try {
    if (!list.IsSequence() || list.size() == 0)
      throw InputError("sensors: expected a list of {model, mount} (at least one)");
    std::vector<MountedSensor> out;
    for (std::size_t i = 0; i < list.size(); ++i)
      out.push_back(parseEntry(list[i], "sensors[" + std::to_string(i) + "]"));
    return out;
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}

std::string sensorListYaml(const std::vector<MountedSensor>& sensors) {
  std::ostringstream out;
  out << "[";
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const LaserMount& m = sensors[i].mount;
    out << (i ? ", " : "") << "{model: " << sensors[i].model << ", mount: {x: " << shortest(m.x)
        << ", y: " << shortest(m.y) << ", z: " << shortest(m.z) << ", yaw_deg: " << shortest(m.yaw_deg)
        << "}}";
  }
  out << "]";
  return out.str();
}

}  // namespace mineloop::app
