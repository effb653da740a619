#include "apps/scenario.hpp"

#include <filesystem>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "apps/format.hpp"
#include "common/error.hpp"
#include "matcher/registry.hpp"

namespace mineloop::app {
namespace {

/// A declared key: how to read it from a YAML scalar, write it back, and describe it.
struct Param {
  ParamInfo info;
  std::function<void(Scenario&, const YAML::Node&, const std::string& where)> set;
  std::function<std::string(const Scenario&)> get;
};

std::string scalarText(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : "<not a scalar>"; }

[[noreturn]] void badType(const std::string& key, const YAML::Node& n, const char* expected,
                          const std::string& where) {
  throw InputError(where + ": " + key + ": expected " + expected + ", got '" + scalarText(n) + "'");
}

template <typename Get>
Param floatParam(std::string key, std::string unit, double lo, double hi, std::string desc, Get ref) {
  Param p;
  const std::string range = "[" + shortest(lo) + ", " + shortest(hi) + "]";
  p.info = {key, "float", unit, shortest(ref(*std::make_unique<Scenario>())), range, desc};
  p.set = [=](Scenario& s, const YAML::Node& n, const std::string& where) {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      badType(key, n, "a number", where);
    }
    if (v < lo || v > hi) {
      throw InputError(where + ": " + key + " = " + scalarText(n) + " is out of range " +
                       range + (unit.empty() ? "" : " " + unit));
    }
    ref(s) = v;
  };
  p.get = [=](const Scenario& s) { return shortest(ref(const_cast<Scenario&>(s))); };
  return p;
}

template <typename T, typename Get>
Param intParam(std::string key, T lo, T hi, std::string desc, Get ref) {
  Param p;
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  p.info = {key, "int", "", std::to_string(ref(*std::make_unique<Scenario>())), range, desc};
  p.set = [=](Scenario& s, const YAML::Node& n, const std::string& where) {
    long long v = 0;
    const std::string text = scalarText(n);
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (!n.IsScalar() || r.ec != std::errc() || r.ptr != text.data() + text.size()) {
      badType(key, n, "an integer", where);
    }
    if (v < static_cast<long long>(lo) || v > static_cast<long long>(hi)) {
      throw InputError(where + ": " + key + " = " + text + " is out of range " + range);
    }
    ref(s) = static_cast<T>(v);
  };
  p.get = [=](const Scenario& s) { return std::to_string(ref(const_cast<Scenario&>(s))); };
  return p;
}

template <typename Get>
Param boolParam(std::string key, std::string desc, Get ref) {
  Param p;
  p.info = {key, "bool", "", ref(*std::make_unique<Scenario>()) ? "true" : "false",
            "true / false", desc};
  p.set = [=](Scenario& s, const YAML::Node& n, const std::string& where) {
    const std::string t = scalarText(n);
    if (t == "true") {
      ref(s) = true;
    } else if (t == "false") {
      ref(s) = false;
    } else {
      badType(key, n, "true or false", where);
    }
  };
  p.get = [=](const Scenario& s) { return ref(const_cast<Scenario&>(s)) ? "true" : "false"; };
  return p;
}

template <typename Get>
Param stringParam(std::string key, std::string desc, Get ref) {
  Param p;
  p.info = {key, "string", "", ref(*std::make_unique<Scenario>()), "any text", desc};
  p.set = [=](Scenario& s, const YAML::Node& n, const std::string& where) {
    if (!n.IsScalar()) badType(key, n, "a string", where);
    ref(s) = n.Scalar();
  };
  p.get = [=](const Scenario& s) { return ref(const_cast<Scenario&>(s)); };
  return p;
}

/// sensors: the list of mounted sensors (apps/sensor_list.hpp).
Param sensorListParam() {
  Param p;
  p.info = {"sensors", "list", "", sensorListYaml(groundhogSensors()),
            "models lms200, vlp16, os1_64; mount keys x, y, z, yaw_deg",
            "The range sensors on the vehicle and their mounts (x forward, y left, z up [m], "
            "yaw_deg); every lms200 takes the sensor.* settings"};
  p.set = [](Scenario& s, const YAML::Node& n, const std::string& where) {
    s.sensor.mounted = parseSensorList(n, where);
  };
  p.get = [](const Scenario& s) { return sensorListYaml(s.sensor.mounted); };
  return p;
}

/// matcher.kind: a registered matcher's name.
Param matcherKindParam() {
  Param p;
  std::string names;
  for (const matcher::MatcherInfo& m : matcher::matcherRegistry())
    names += (names.empty() ? "" : ", ") + m.name;
  p.info = {"matcher.kind", "string", "", "paper", names,
            "The matcher `mineloop run` trains and grades (the first one with --matchers)"};
  p.set = [names](Scenario& s, const YAML::Node& n, const std::string& where) {
    if (!n.IsScalar()) badType("matcher.kind", n, "a matcher name", where);
    try {
      matcher::matcherInfo(n.Scalar());
    } catch (const InputError& e) {
      throw InputError(where + ": matcher.kind: " + e.what());
    }
    s.matcher.kind = n.Scalar();
  };
  p.get = [](const Scenario& s) { return s.matcher.kind; };
  return p;
}

using ValuesOf = std::function<matcher::ParamValues&(Scenario&)>;

/// A parameter a module declares, under scenario key `key`, its value in `values(scenario)`.
Param declaredParam(const std::string& key, const matcher::ParamDecl& d, const ValuesOf& values) {
  using T = matcher::ParamDecl::Type;
  const auto text = [t = d.type](double v) {
    return t == T::kBool ? std::string(v != 0.0 ? "true" : "false")
           : t == T::kInt ? std::to_string(static_cast<long long>(v))
                          : shortest(v);
  };
  Param p;
  const std::string range = d.type == T::kBool ? "true / false"
                                               : "[" + text(d.lo) + ", " + text(d.hi) + "]";
  p.info = {key, d.type == T::kBool ? "bool" : d.type == T::kInt ? "int" : "float", d.unit,
            text(d.default_value), range, d.doc};
  p.set = [=](Scenario& s, const YAML::Node& n, const std::string& where) {
    const std::string t = scalarText(n);
    double v = 0.0;
    if (d.type == T::kBool) {
      if (t != "true" && t != "false") badType(key, n, "true or false", where);
      v = t == "true" ? 1.0 : 0.0;
    } else if (d.type == T::kInt) {
      long long i = 0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), i);
      if (!n.IsScalar() || r.ec != std::errc() || r.ptr != t.data() + t.size())
        badType(key, n, "an integer", where);
      v = static_cast<double>(i);
    } else if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      badType(key, n, "a number", where);
    }
    if (d.type != T::kBool && (v < d.lo || v > d.hi))
      throw InputError(where + ": " + key + " = " + t + " is out of range " + range +
                       (d.unit.empty() ? "" : " " + d.unit));
    values(s).set(d.name, v);
  };
  p.get = [=](const Scenario& s) {
    return text(values(const_cast<Scenario&>(s)).get(d.name));
  };
  return p;
}

/// A matcher's parameter: key matcher.NAME for the paper's (the scenario keys it has always
/// had), matcher.KIND.NAME for every other matcher's.
Param matcherParam(const std::string& kind, const matcher::ParamDecl& d) {
  const std::string key = kind == "paper" ? "matcher." + d.name : "matcher." + kind + "." + d.name;
  return declaredParam(key, d, [kind](Scenario& s) -> matcher::ParamValues& {
    return s.matcher.params.at(kind);
  });
}

std::vector<Param> paramTable() {
  using S = Scenario;
  std::vector<Param> table = {
      stringParam("name", "Scenario name, used in reports", [](S& s) -> auto& { return s.name; }),
      intParam<std::uint64_t>("seed", 0, std::numeric_limits<std::int64_t>::max(),
                              "Seed of every random stream of the run",
                              [](S& s) -> auto& { return s.seed; }),
      // --- mine layout
      intParam<int>("mine.rows", 1, 60, "Pillar rows (along y)",
                    [](S& s) -> auto& { return s.mine.rows; }),
      intParam<int>("mine.cols", 1, 60, "Pillar columns (along x)",
                    [](S& s) -> auto& { return s.mine.cols; }),
      floatParam("mine.pillar_width", "m", 2.0, 80.0, "Pillar size along x",
                 [](S& s) -> auto& { return s.mine.pillar_width; }),
      floatParam("mine.pillar_length", "m", 2.0, 80.0, "Pillar size along y",
                 [](S& s) -> auto& { return s.mine.pillar_length; }),
      floatParam("mine.entry_width", "m", 1.0, 20.0,
                 "Corridor width (entries and cross-cuts); must leave the vehicle its passage",
                 [](S& s) -> auto& { return s.mine.entry_width; }),
      stringParam("mine.plan.file",
                  "Mine-map file (GeoJSON, DXF, Shapefile, GeoPackage) to read the plan from "
                  "instead of the grid, relative to the scenario file; empty: the grid",
                  [](S& s) -> auto& { return s.mine.plan.file; }),
      stringParam("mine.plan.units", "Unit of the plan file's coordinates and widths: m or ft",
                  [](S& s) -> auto& { return s.mine.plan.units; }),
      floatParam("mine.plan.corridor_width", "m", 0.0, 25.0,
                 "Width of the plan's centre lines that give none (0: each must)",
                 [](S& s) -> auto& { return s.mine.plan.corridor_width; }),
      floatParam("mine.seam_height", "m", 1.0, 6.0, "Mean floor-to-roof height",
                 [](S& s) -> auto& { return s.mine.seam_height; }),
      floatParam("mine.crosscut_angle_deg", "deg", 60.0, 120.0,
                 "Angle between entries (along x) and cross-cuts",
                 [](S& s) -> auto& { return s.mine.crosscut_angle_deg; }),
      boolParam("mine.uniform",
                "No random variation at all: variation, roughness, spalling, floor/roof "
                "undulation and clutter are set to 0 (stress features stay)",
                [](S& s) -> auto& { return s.mine.uniform; }),
      floatParam("mine.variation.size_sigma", "", 0.0, 0.2,
                 "Relative std. dev. of pillar width and length",
                 [](S& s) -> auto& { return s.mine.variation.size_sigma; }),
      floatParam("mine.variation.position_sigma", "m", 0.0, 2.0, "Std. dev. of pillar centre offset",
                 [](S& s) -> auto& { return s.mine.variation.position_sigma; }),
      floatParam("mine.variation.rotation_sigma_deg", "deg", 0.0, 10.0, "Std. dev. of pillar rotation",
                 [](S& s) -> auto& { return s.mine.variation.rotation_sigma_deg; }),
      floatParam("mine.roughness.amplitude", "m", 0.0, 1.0,
                 "Rib roughness amplitude (largest scale)",
                 [](S& s) -> auto& { return s.mine.roughness.amplitude; }),
      floatParam("mine.roughness.wavelength", "m", 0.2, 50.0, "Largest rib roughness feature",
                 [](S& s) -> auto& { return s.mine.roughness.wavelength; }),
      intParam<int>("mine.roughness.octaves", 1, 8, "Rib roughness scales (each halves the last)",
                    [](S& s) -> auto& { return s.mine.roughness.octaves; }),
      floatParam("mine.roughness.segment_length", "m", 0.05, 5.0, "Rib outline resolution",
                 [](S& s) -> auto& { return s.mine.roughness.segment_length; }),
      floatParam("mine.roughness.corner_spall", "m", 0.0, 5.0,
                 "Largest chamfer spalled off a pillar corner",
                 [](S& s) -> auto& { return s.mine.roughness.corner_spall; }),
      floatParam("mine.floor.amplitude", "m", 0.0, 1.0, "Floor undulation amplitude",
                 [](S& s) -> auto& { return s.mine.floor.amplitude; }),
      floatParam("mine.floor.wavelength", "m", 1.0, 200.0, "Largest floor undulation",
                 [](S& s) -> auto& { return s.mine.floor.wavelength; }),
      floatParam("mine.roof.amplitude", "m", 0.0, 1.0, "Roof undulation amplitude (seam height varies)",
                 [](S& s) -> auto& { return s.mine.roof.amplitude; }),
      floatParam("mine.roof.wavelength", "m", 1.0, 200.0, "Largest roof undulation",
                 [](S& s) -> auto& { return s.mine.roof.wavelength; }),
      floatParam("mine.clutter.props_per_100m", "", 0.0, 50.0,
                 "Timber props along the ribs, per 100 m of rib",
                 [](S& s) -> auto& { return s.mine.clutter.props_per_100m; }),
      floatParam("mine.clutter.cribs_per_100m", "", 0.0, 10.0,
                 "Timber cribs against the ribs, per 100 m of rib",
                 [](S& s) -> auto& { return s.mine.clutter.cribs_per_100m; }),
      floatParam("mine.clutter.rubble_per_100m", "", 0.0, 20.0,
                 "Rubble piles on the floor, per 100 m of corridor",
                 [](S& s) -> auto& { return s.mine.clutter.rubble_per_100m; }),
      floatParam("mine.clutter.rib_offset", "m", 0.0, 2.0, "Gap between a rib and a prop or crib",
                 [](S& s) -> auto& { return s.mine.clutter.rib_offset; }),
      floatParam("mine.stress.missing_pillar", "", 0.0, 1.0,
                 "Probability a pillar is absent (a large room)",
                 [](S& s) -> auto& { return s.mine.stress.missing_pillar; }),
      floatParam("mine.stress.merged_pillars", "", 0.0, 1.0,
                 "Probability a pillar is merged with its +x neighbour",
                 [](S& s) -> auto& { return s.mine.stress.merged_pillars; }),
      floatParam("mine.stress.sliver_pillar", "", 0.0, 1.0, "Probability a pillar is a thin sliver",
                 [](S& s) -> auto& { return s.mine.stress.sliver_pillar; }),
      floatParam("mine.stress.sliver_width", "m", 0.5, 20.0, "Width of a sliver pillar",
                 [](S& s) -> auto& { return s.mine.stress.sliver_width; }),
      floatParam("mine.stress.roof_fall", "", 0.0, 1.0,
                 "Probability a corridor segment is blocked by a roof fall (kept only while "
                 "the mine stays connected)",
                 [](S& s) -> auto& { return s.mine.stress.roof_fall; }),
      floatParam("mine.stress.fall_length", "m", 0.5, 40.0, "Extent of a roof fall along its corridor",
                 [](S& s) -> auto& { return s.mine.stress.fall_length; }),
      // --- what changes between one pass through a place and the next (worldgen/changes.hpp)
      floatParam("mine.changes.equipment", "", 0.0, 1.0,
                 "Share of corridors with a machine parked (shuttle car, scoop, feeder breaker), "
                 "drawn anew at every pass",
                 [](S& s) -> auto& { return s.changes.equipment; }),
      floatParam("mine.changes.curtains", "", 0.0, 1.0,
                 "Share of corridors with a brattice curtain hung across one end, drawn anew "
                 "at every pass",
                 [](S& s) -> auto& { return s.changes.curtains; }),
      floatParam("mine.changes.rubble", "", 0.0, 1.0,
                 "Share of corridors where new rubble falls beside a rib during the survey",
                 [](S& s) -> auto& { return s.changes.rubble; }),
      floatParam("mine.changes.roof_falls", "", 0.0, 1.0,
                 "Share of corridors a roof fall closes during the survey (after their last "
                 "drive)",
                 [](S& s) -> auto& { return s.changes.roof_falls; }),
      floatParam("mine.changes.still_radius", "m", 0.0, 1000.0,
                 "Nothing changes this close to where the robot stands",
                 [](S& s) -> auto& { return s.changes.still_radius; }),
      floatParam("mesh.floor_resolution", "m", 0.2, 10.0,
                 "Spacing of the floor/roof mesh points that carry the height fields",
                 [](S& s) -> auto& { return s.mesh.floor_resolution; }),
      // --- sensors: two SICK LMS-200 on tilt units (sensors/README.md for the figures)
      floatParam("sensor.angular_step_deg", "deg", 0.25, 1.0,
                 "Angular step of the 180 deg fan: 0.25, 0.5 or 1 (the LMS-200's modes)",
                 [](S& s) -> auto& { return s.sensor.laser.angular_step_deg; }),
      floatParam("sensor.max_range", "m", 1.0, 80.0, "Maximum range (about 30 m on dark coal)",
                 [](S& s) -> auto& { return s.sensor.laser.max_range; }),
      floatParam("sensor.range_resolution", "m", 0.0, 0.1, "Range quantization (0: none)",
                 [](S& s) -> auto& { return s.sensor.laser.range_resolution; }),
      floatParam("sensor.tilt_min_deg", "deg", -45.0, 45.0, "Lower end of the tilt sweep",
                 [](S& s) -> auto& { return s.sensor.laser.tilt_min_deg; }),
      floatParam("sensor.tilt_max_deg", "deg", -45.0, 45.0, "Upper end of the tilt sweep",
                 [](S& s) -> auto& { return s.sensor.laser.tilt_max_deg; }),
      floatParam("sensor.tilt_step_deg", "deg", 0.05, 30.0, "Tilt increment of a 3D sweep",
                 [](S& s) -> auto& { return s.sensor.laser.tilt_step_deg; }),
      floatParam("sensor.range_sigma", "m", 0.0, 1.0, "1-sigma Gaussian range noise (0: off)",
                 [](S& s) -> auto& { return s.sensor.laser.noise.range_sigma; }),
      floatParam("sensor.range_sigma_per_m", "m/m", 0.0, 0.1, "Growth of the range sigma with range",
                 [](S& s) -> auto& { return s.sensor.laser.noise.range_sigma_per_m; }),
      floatParam("sensor.angular_jitter_deg", "deg", 0.0, 2.0, "1-sigma jitter of the beam angle",
                 [](S& s) -> auto& { return s.sensor.laser.noise.angular_jitter_deg; }),
      floatParam("sensor.beam_divergence_deg", "deg", 0.0, 5.0,
                 "Full cone angle of a beam (0: thin rays, no mixed pixels)",
                 [](S& s) -> auto& { return s.sensor.laser.noise.beam_divergence_deg; }),
      intParam<int>("sensor.divergence_rays", 1, 9, "Sub-rays cast across the beam cone",
                    [](S& s) -> auto& { return s.sensor.laser.noise.divergence_rays; }),
      floatParam("sensor.mixed_pixel_gap", "m", 0.01, 10.0,
                 "Depth step inside a beam that produces a mixed pixel",
                 [](S& s) -> auto& { return s.sensor.laser.noise.mixed_pixel_gap; }),
      floatParam("sensor.dropout", "", 0.0, 1.0, "Base probability of no return",
                 [](S& s) -> auto& { return s.sensor.laser.noise.dropout; }),
      floatParam("sensor.dropout_incidence", "", 0.0, 1.0,
                 "Added dropout probability at grazing incidence, x (1 - cos)^2",
                 [](S& s) -> auto& { return s.sensor.laser.noise.dropout_incidence; }),
      floatParam("sensor.dropout_range", "", 0.0, 1.0,
                 "Added dropout probability at max range, x (r / max_range)^2",
                 [](S& s) -> auto& { return s.sensor.laser.noise.dropout_range; }),
      floatParam("sensor.dust", "", 0.0, 1.0, "Probability of a spurious short return (dust)",
                 [](S& s) -> auto& { return s.sensor.laser.noise.dust; }),
      floatParam("sensor.dust_max_range", "m", 0.1, 30.0, "Dust returns lie before this range",
                 [](S& s) -> auto& { return s.sensor.laser.noise.dust_max_range; }),
      sensorListParam(),
      floatParam("vehicle.width", "m", 0.3, 5.0, "Vehicle width (Groundhog: about 1.5 m)",
                 [](S& s) -> auto& { return s.vehicle.width; }),
      floatParam("vehicle.clearance", "m", 0.0, 2.0,
                 "Margin the vehicle keeps from a rib on each side; every passage must be at "
                 "least width + 2 x clearance",
                 [](S& s) -> auto& { return s.vehicle.clearance; }),
      // --- robot: Bullet vehicle, odometry, survey (robot/README.md)
      floatParam("vehicle.mass", "kg", 100.0, 5000.0, "Vehicle mass (Groundhog: about 700 kg)",
                 [](S& s) -> auto& { return s.robot.mass; }),
      floatParam("robot.speed", "m/s", 0.1, 3.0, "Cruise speed along the corridors",
                 [](S& s) -> auto& { return s.robot.controller.cruise_speed; }),
      floatParam("robot.odometry.distance_error", "", 0.0, 0.5,
                 "1-sigma relative error of wheel distance (a scale error drawn once per survey)",
                 [](S& s) -> auto& { return s.robot.odometry.distance_error; }),
      floatParam("robot.odometry.distance_noise", "m/sqrt(m)", 0.0, 0.5,
                 "Random walk of the wheel distance per square root of metre driven",
                 [](S& s) -> auto& { return s.robot.odometry.distance_noise; }),
      floatParam("robot.odometry.gyro_bias", "rad/s", 0.0, 0.1,
                 "1-sigma of the yaw gyro's constant bias (drawn once per survey)",
                 [](S& s) -> auto& { return s.robot.odometry.gyro_bias; }),
      floatParam("robot.odometry.gyro_noise", "rad/s/sqrt(Hz)", 0.0, 0.1,
                 "White-noise density of the yaw gyro",
                 [](S& s) -> auto& { return s.robot.odometry.gyro_noise; }),
      floatParam("robot.local_map.approach", "m", 1.0, 30.0,
                 "2D scans enter a node's local map from this far before the node",
                 [](S& s) -> auto& { return s.robot.approach; }),
      floatParam("robot.local_map.depart", "m", 0.0, 30.0,
                 "... and until this far past it (driving through the intersection)",
                 [](S& s) -> auto& { return s.robot.depart; }),
      floatParam("robot.local_map.scan_spacing", "m", 0.02, 5.0,
                 "Travel between two pairs of horizontal scans while driving",
                 [](S& s) -> auto& { return s.robot.scan_spacing; }),
      floatParam("robot.octomap_resolution", "m", 0.0, 2.0, "Voxel of the survey OctoMap (0: none)",
                 [](S& s) -> auto& { return s.robot.octomap_resolution; }),
      intParam<int>("robot.max_legs", 0, 100000, "Drive only the first legs of the route (0: all)",
                    [](S& s) -> auto& { return s.robot.max_legs; }),
      boolParam("robot.drive_through",
                "Drive the tour without stopping; each node observation is made as the vehicle "
                "passes the junction, from the spinning lidars' scans (false: stop and go, the "
                "LMS-200s sweep at every junction)",
                [](S& s) -> auto& { return s.robot.drive_through; }),
      floatParam("robot.lidar.slice_elevation_deg", "deg", 0.1, 10.0,
                 "Lidar beams this close to level make the horizontal slice of the 2D local map",
                 [](S& s) -> auto& { return s.robot.slice_elevation_deg; }),
      floatParam("robot.lidar.cloud_radius", "m", 0.0, 20.0,
                 "Lidar rotations within this odometry distance of the pass make the 3D cloud",
                 [](S& s) -> auto& { return s.robot.cloud_radius; }),
      floatParam("robot.lidar.cloud_range", "m", 1.0, 120.0,
                 "Lidar returns farther than this from the pass (horizontally) stay out of the "
                 "3D cloud",
                 [](S& s) -> auto& { return s.robot.cloud_range; }),
      // --- matching (`mineloop run`); each matcher's own keys follow from its declarations
      intParam<int>("matcher.training.mines", 0, 64,
                    "Mines surveyed to train on, seeds derived from the scenario's (held-out "
                    "protocol; 0: in-sample only)",
                    [](S& s) -> auto& { return s.matcher.training_mines; }),
      intParam<int>("matcher.training.rows", 0, 60,
                    "Pillar rows of the training mines (0: the test mine's)",
                    [](S& s) -> auto& { return s.matcher.training_rows; }),
      intParam<int>("matcher.training.cols", 0, 60,
                    "Pillar columns of the training mines (0: the test mine's)",
                    [](S& s) -> auto& { return s.matcher.training_cols; }),
      boolParam("matcher.in_sample",
                "Also train on the test mine itself and grade that (the paper's protocol; its "
                "training compares every pair of the test mine, so large mines turn it off)",
                [](S& s) -> auto& { return s.matcher.in_sample; }),
      matcherKindParam(),
  };
  for (const matcher::MatcherInfo& m : matcher::matcherRegistry())
    for (const matcher::ParamDecl& d : m.params) table.push_back(matcherParam(m.name, d));
  for (const matcher::ParamDecl& d : mapper::mapperParams())
    table.push_back(declaredParam("mapper." + d.name, d,
                                  [](Scenario& s) -> matcher::ParamValues& { return s.mapper; }));
  for (const std::string& m : sensors::spinningLidarModels())
    for (const ParamDecl& d : sensors::spinningLidarParams(m))
      table.push_back(declaredParam("lidar." + m + "." + d.name, d,
                                    [m](Scenario& s) -> ParamValues& {
                                      return s.sensor.lidar_params.at(m);
                                    }));
  return table;
}

const std::vector<Param>& params() {
  static const std::vector<Param> table = paramTable();
  return table;
}

const Param* findParam(const std::string& key) {
  for (const Param& p : params()) {
    if (p.info.key == key) return &p;
  }
  return nullptr;
}

void applyNode(Scenario& s, const YAML::Node& node, const std::string& prefix,
               const std::string& source, std::set<std::string>& seen) {
  for (const auto& kv : node) {
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const Param* p = findParam(key);
    if (kv.second.IsMap() && p == nullptr) {
      applyNode(s, kv.second, key, source, seen);
      continue;
    }
    if (p == nullptr) {
      throw InputError(source + ": unknown key '" + key +
                       "' (see scenarios/README.md or `mineloop schema`)");
    }
    if (!seen.insert(key).second) throw InputError(source + ": key '" + key + "' given twice");
    p->set(s, kv.second, source);
  }
}

}  // namespace

MatcherScenario::MatcherScenario() {
  for (const matcher::MatcherInfo& m : matcher::matcherRegistry())
    params.emplace(m.name, matcher::ParamValues(m.params));
}

sensors::LaserSettings SensorSettings::at(const LaserMount& mount) const {
  sensors::LaserSettings out = laser;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(mount.x, mount.y, mount.z);
  T.linear() = Eigen::AngleAxisd(mount.yaw_deg * std::numbers::pi / 180.0,
                                 Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  out.T_vehicle_mount = T;
  return out;
}

SensorSettings::SensorSettings() {
  for (const std::string& m : sensors::spinningLidarModels())
    lidar_params.emplace(m, ParamValues(sensors::spinningLidarParams(m)));
}

sensors::SpinningLidarSettings SensorSettings::lidarAt(const MountedSensor& sensor) const {
  sensors::SpinningLidarSettings out =
      sensors::spinningLidarSettings(sensor.model, lidar_params.at(sensor.model));
  const LaserMount& m = sensor.mount;
  out.T_vehicle_sensor.translation() = Eigen::Vector3d(m.x, m.y, m.z);
  out.T_vehicle_sensor.linear() =
      Eigen::AngleAxisd(m.yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  return out;
}

std::vector<ParamInfo> scenarioSchema() {
  std::vector<ParamInfo> out;
  for (const Param& p : params()) out.push_back(p.info);
  return out;
}

Scenario parseScenario(const std::string& yaml_text, const std::string& source,
                       const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed_override) {
  Scenario s;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ": malformed YAML: " + e.what());
  }
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) throw InputError(source + ": the scenario must be a YAML mapping");
    std::set<std::string> seen;
    try {
      applyNode(s, root, "", source, seen);
    } catch (const YAML::Exception& e) {
      throw InputError(source + ": " + e.what());
    }
  }
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--set " + o + ": expected key.path=value");
    }
    const std::string key = o.substr(0, eq);
    const Param* p = findParam(key);
    if (p == nullptr) throw InputError("--set: unknown key '" + key + "'");
    YAML::Node value;
    try {
      value = YAML::Load(o.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError("--set " + o + ": malformed value: " + e.what());
    }
    p->set(s, value, "--set");
  }
  if (seed_override) s.seed = *seed_override;
  if (s.sensor.laser.tilt_max_deg < s.sensor.laser.tilt_min_deg) {
    throw InputError(source + ": sensor.tilt_max_deg is below sensor.tilt_min_deg");
  }
  sensors::validate(s.sensor.laser);
  const bool only_lasers = std::all_of(s.sensor.mounted.begin(), s.sensor.mounted.end(),
                                       [](const MountedSensor& m) { return m.isLaser(); });
  if (s.robot.drive_through && only_lasers)
    throw InputError(source + ": robot.drive_through is true and sensors holds no spinning lidar "
                              "(vlp16, os1_64): the observations are made from the lidars' scans");
  for (const MountedSensor& m : s.sensor.mounted) {
    if (m.isLaser()) continue;
    try {
      s.sensor.lidarAt(m);
    } catch (const InputError& e) {
      // The model names its field ("spinning lidar vlp16: noise.max_range = ..."): the key.
      std::string what = e.what();
      const std::string field = "spinning lidar " + m.model + ": noise.";
      if (what.rfind(field, 0) == 0) what = "lidar." + m.model + "." + what.substr(field.size());
      throw InputError(source + ": " + what);
    }
  }
  if (!s.robot.drive_through && !only_lasers)
    throw InputError(source + ": sensors holds a spinning lidar and robot.drive_through is false: "
                              "a stop-and-go survey sweeps the tilting lms200s at each stop; set "
                              "robot.drive_through: true to scan on the move");
  if (!s.matcher.in_sample && s.matcher.training_mines == 0)
    throw InputError(source + ": matcher.in_sample is false and matcher.training.mines is 0: "
                              "no protocol is left to grade");
  if (s.mine.plan.units != "m" && s.mine.plan.units != "ft")
    throw InputError(source + ": mine.plan.units is '" + s.mine.plan.units + "': m or ft");
  s.mine.min_passage = s.vehicle.width + 2.0 * s.vehicle.clearance;
  s.mine = worldgen::applyUniform(s.mine);
  s.base_dir = std::filesystem::path(source).parent_path().string();
  return s;
}

std::string resolvedYaml(const Scenario& s) {
  YAML::Node root;
  for (const Param& p : params()) {
    // Insert by path so maps nest in schema order.
    std::vector<std::string> parts;
    std::stringstream ss(p.info.key);
    for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
    const std::string text = p.get(s);
    if (p.info.type == "list") {
      root[parts[0]] = YAML::Load(text);
    } else if (parts.size() == 1) {
      root[parts[0]] = text;
    } else if (parts.size() == 2) {
      root[parts[0]][parts[1]] = text;
    } else {
      root[parts[0]][parts[1]][parts[2]] = text;
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string("# mineloop resolved scenario: every key, with mine.uniform applied\n") +
         out.c_str() + "\n";
}

std::string schemaMarkdown() {
  std::ostringstream md;
  md << "| key | type | unit | default | allowed | description |\n";
  md << "|---|---|---|---|---|---|\n";
  for (const Param& p : params()) {
    const ParamInfo& i = p.info;
    md << "| `" << i.key << "` | " << i.type << " | " << i.unit << " | " << i.default_value
       << " | " << i.range << " | " << i.description << " |\n";
  }
  return md.str();
}

}  // namespace mineloop::app
