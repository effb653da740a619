// Scenario parsing: every key declared once, unknown keys / wrong types / out-of-range values
// refused with the key path named; overrides; the resolved file round-trips.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "apps/scenario.hpp"
#include "sensors/spinning_lidar.hpp"
#include "common/error.hpp"

namespace mineloop::app {
namespace {

std::string errorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    parseScenario(yaml, "test.yaml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsWhenEmpty) {
  const Scenario s = parseScenario("", "empty.yaml");
  EXPECT_EQ(s.mine.rows, 2);
  EXPECT_EQ(s.mine.cols, 5);
  EXPECT_DOUBLE_EQ(s.mine.min_passage, s.vehicle.width + 2 * s.vehicle.clearance);
}

TEST(Scenario, ReadsTheKeysScriptsRelyOn) {
  const Scenario s = parseScenario(
      "seed: 9\nmine:\n  rows: 3\n  cols: 4\n  entry_width: 5.5\n  seam_height: 1.8\n"
      "  uniform: true\n",
      "x.yaml");
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.mine.rows, 3);
  EXPECT_EQ(s.mine.cols, 4);
  EXPECT_DOUBLE_EQ(s.mine.entry_width, 5.5);
  EXPECT_DOUBLE_EQ(s.mine.seam_height, 1.8);
  EXPECT_TRUE(s.mine.uniform);
  EXPECT_EQ(s.mine.roughness.amplitude, 0.0);  // uniform applied
  EXPECT_EQ(s.mine.clutter.props_per_100m, 0.0);
}

TEST(Scenario, UnknownKeyIsNamed) {
  const std::string e = errorOf("mine:\n  rowz: 3\n");
  EXPECT_NE(e.find("unknown key 'mine.rowz'"), std::string::npos) << e;
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
}

TEST(Scenario, WrongTypeNamesKeyAndValue) {
  std::string e = errorOf("mine:\n  rows: 2.5\n");
  EXPECT_NE(e.find("mine.rows"), std::string::npos) << e;
  EXPECT_NE(e.find("2.5"), std::string::npos) << e;
  e = errorOf("mine:\n  entry_width: wide\n");
  EXPECT_NE(e.find("mine.entry_width"), std::string::npos) << e;
  e = errorOf("mine:\n  uniform: maybe\n");
  EXPECT_NE(e.find("mine.uniform"), std::string::npos) << e;
  e = errorOf("mine:\n  rows: [1, 2]\n");
  EXPECT_NE(e.find("mine.rows"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeNamesKeyValueAndRange) {
  const std::string e = errorOf("mine:\n  rows: 0\n");
  EXPECT_NE(e.find("mine.rows = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 60]"), std::string::npos) << e;
  const std::string f = errorOf("mine:\n  seam_height: -2\n");
  EXPECT_NE(f.find("mine.seam_height = -2"), std::string::npos) << f;
}

TEST(Scenario, MalformedYamlAndNonMappingAreRefused) {
  EXPECT_NE(errorOf("mine: [unclosed\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(errorOf("- 1\n- 2\n").find("mapping"), std::string::npos);
}

TEST(Scenario, SetOverridesAndSeedOverride) {
  const Scenario s = parseScenario("mine:\n  rows: 3\n", "x.yaml",
                                   {"mine.rows=4", "mine.entry_width=7", "vehicle.width=1.2"}, 77);
  EXPECT_EQ(s.mine.rows, 4);
  EXPECT_DOUBLE_EQ(s.mine.entry_width, 7.0);
  EXPECT_EQ(s.seed, 77u);
  EXPECT_DOUBLE_EQ(s.mine.min_passage, 1.2 + 2 * s.vehicle.clearance);
  EXPECT_NE(errorOf("", {"mine.nope=1"}).find("mine.nope"), std::string::npos);
  EXPECT_NE(errorOf("", {"mine.rows"}).find("key.path=value"), std::string::npos);
  EXPECT_NE(errorOf("", {"mine.rows=100"}).find("out of range"), std::string::npos);
}

TEST(Scenario, ResolvedYamlRoundTripsAndListsEveryKey) {
  const Scenario s =
      parseScenario("seed: 5\nmine:\n  cols: 7\n  variation:\n    position_sigma: 0.25\n", "x.yaml");
  const std::string yaml = resolvedYaml(s);
  for (const ParamInfo& p : scenarioSchema()) {
    const std::string leaf = p.key.substr(p.key.rfind('.') + 1);
    EXPECT_NE(yaml.find(leaf + ":"), std::string::npos) << p.key;
  }
  const Scenario again = parseScenario(yaml, "resolved.yaml");
  EXPECT_EQ(resolvedYaml(again), yaml);
  EXPECT_EQ(again.mine.cols, 7);
  EXPECT_DOUBLE_EQ(again.mine.variation.position_sigma, 0.25);
}

TEST(Scenario, ReadmeDocumentsEveryKeyOfTheSchema) {
  std::ifstream in(std::string(MINELOOP_SOURCE_DIR) + "/scenarios/README.md");
  ASSERT_TRUE(in) << "scenarios/README.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(schemaMarkdown()), std::string::npos)
      << "scenarios/README.md is out of date: paste `mineloop schema --markdown` into it";
}

TEST(Scenario, ShippedScenariosParse) {
  for (const char* name : {"default", "bruceton", "bruceton_vlp16", "bruceton_os1"}) {
    std::ifstream in(std::string(MINELOOP_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    ASSERT_TRUE(in) << name;
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_NO_THROW(parseScenario(ss.str(), name)) << name;
  }
}

TEST(Scenario, TheSensorListDefaultsToGroundhogsPairAndReadsLidars) {
  const Scenario d = parseScenario("", "x.yaml");
  ASSERT_EQ(d.sensor.mounted.size(), 2u);
  EXPECT_TRUE(d.sensor.mounted[0].isLaser());
  EXPECT_DOUBLE_EQ(d.sensor.mounted[0].mount.x, 0.9);
  EXPECT_DOUBLE_EQ(d.sensor.mounted[1].mount.yaw_deg, 180.0);
  const Scenario s = parseScenario(
      "robot: {drive_through: true}\nsensors:\n  - {model: os1_64, mount: {y: 0.25}}\n"
      "  - {model: lms200, mount: {x: 1.0, z: 0.5}}\n",
      "x.yaml");
  ASSERT_EQ(s.sensor.mounted.size(), 2u);
  EXPECT_EQ(s.sensor.mounted[0].model, "os1_64");
  EXPECT_DOUBLE_EQ(s.sensor.mounted[0].mount.z, 1.2);  // a lidar's default mast
  EXPECT_DOUBLE_EQ(s.sensor.mounted[0].mount.y, 0.25);
  EXPECT_DOUBLE_EQ(s.sensor.mounted[1].mount.z, 0.5);
  const sensors::SpinningLidarSettings l = s.sensor.lidarAt(s.sensor.mounted[0]);
  EXPECT_EQ(l.elevations_deg.size(), 64u);
  EXPECT_DOUBLE_EQ(l.T_vehicle_sensor.translation().y(), 0.25);
  EXPECT_DOUBLE_EQ(l.noise.max_range, 120.0);  // the preset's, as declared
  const Scenario slow = parseScenario("robot: {drive_through: true}\nsensors: [{model: vlp16}]\n"
                                      "lidar: {vlp16: {rate_hz: 5, range_sigma: 0}}\n", "x.yaml");
  const sensors::SpinningLidarSettings v = slow.sensor.lidarAt(slow.sensor.mounted[0]);
  EXPECT_DOUBLE_EQ(v.rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(v.noise.range_sigma, 0.0);
  EXPECT_DOUBLE_EQ(v.noise.min_range, 0.5);
  // The resolved file writes the list and reads back to the same scenario.
  const Scenario again = parseScenario(resolvedYaml(s), "resolved.yaml");
  EXPECT_EQ(resolvedYaml(again), resolvedYaml(s));
  // --set replaces the whole list.
  const Scenario set = parseScenario("", "x.yaml",
                                     {"robot.drive_through=true", "sensors=[{model: vlp16}]"});
  ASSERT_EQ(set.sensor.mounted.size(), 1u);
  EXPECT_EQ(set.sensor.mounted[0].model, "vlp16");
}

TEST(Scenario, ABadSensorListNamesTheEntryAndTheKey) {
  const std::string dt = "robot: {drive_through: true}\n";
  EXPECT_NE(errorOf(dt + "sensors: [{model: hdl64}]").find("sensors[0].model"), std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: [{model: vlp16}, {model: vlp16, mount: {z: 9}}]")
                .find("sensors[1].mount.z = 9 is out of range [0.1, 3.0]"),
            std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: [{model: vlp16, mount: {pitch: 1}}]")
                .find("unknown key 'sensors[0].mount.pitch'"),
            std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: [{model: vlp16, colour: red}]").find("sensors[0].colour"),
            std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: [{mount: {z: 1}}]").find("sensors[0].model: missing"),
            std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: []").find("at least one"), std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: lms200").find("expected a list"), std::string::npos);
  // The survey kind and the sensors must go together.
  EXPECT_NE(errorOf("sensors: [{model: vlp16}]").find("robot.drive_through is false"),
            std::string::npos);
  EXPECT_NE(errorOf(dt).find("holds no spinning lidar"), std::string::npos);
  EXPECT_EQ(errorOf(dt + "sensors: [{model: vlp16}, {model: lms200}]"), "");
  // A lidar's declared parameters: bounds per key, and the model's own checks.
  EXPECT_NE(errorOf(dt + "sensors: [{model: vlp16}]\nlidar: {vlp16: {rate_hz: 40}}")
                .find("lidar.vlp16.rate_hz = 40 is out of range [5.0, 20.0]"),
            std::string::npos);
  EXPECT_NE(errorOf(dt + "sensors: [{model: vlp16}]\nlidar: {vlp16: {min_range: 5, max_range: 2}}")
                .find("test.yaml: lidar.vlp16.max_range = 2 is outside [5.1, 1000]"),
            std::string::npos);
}

}  // namespace
}  // namespace mineloop::app
