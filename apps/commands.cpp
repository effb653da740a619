#include "apps/commands.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "apps/map_figure.hpp"
#include "apps/plan_json.hpp"
#include "common/error.hpp"
#include "common/pcd.hpp"
#include "common/ply.hpp"
#include "sensors/moving_scan.hpp"
#include "sensors/raycast_scene.hpp"
#include "sensors/spinning_lidar.hpp"
#include "worldgen/plan_file.hpp"

namespace mineloop::app {
namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

Scenario loadScenarioFile(const std::string& path, const std::vector<std::string>& overrides,
                          std::optional<std::uint64_t> seed_override) {
  return parseScenario(readFile(path), path, overrides, seed_override);
}

worldgen::Mine generateForScenario(const Scenario& scenario) {
  worldgen::GenerateOptions options;
  options.mesh = scenario.mesh;
  const worldgen::MineSettings::PlanFile& file = scenario.mine.plan;
  if (file.file.empty()) return worldgen::generateMine(scenario.mine, scenario.seed, options);
  // A plan from a mine-map file, read here (the library reads no files).
  const std::filesystem::path path =
      std::filesystem::path(file.file).is_absolute()
          ? std::filesystem::path(file.file)
          : std::filesystem::path(scenario.base_dir) / file.file;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("mine.plan.file: cannot read '" + path.string() + "'");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  worldgen::PlanFileSettings settings;
  settings.metres_per_unit = file.units == "ft" ? 0.3048 : 1.0;
  settings.default_width = file.corridor_width;
  const worldgen::PlanOutline outline =
      worldgen::readPlanOutline(bytes.str(), path.string(), settings);
  worldgen::Plan plan = worldgen::planFromOutline(outline, scenario.mine, scenario.seed);
  plan.source = file.file;  // as the scenario gives it, wherever the run is made from
  return worldgen::buildMine(std::move(plan), options);
}

nlohmann::json summaryHeader(const Scenario& scenario, const worldgen::Mine& mine) {
  nlohmann::json summary;
  summary["format"] = "mineloop.summary/1";
  summary["name"] = scenario.name;
  summary["seed"] = scenario.seed;
  summary["generation"] = generationSummary(mine);
  return summary;
}

GenerateResult runGenerate(const Scenario& scenario) {
  GenerateResult r;
  r.mine = generateForScenario(scenario);
  const worldgen::GenerationTiming& t = r.mine.timing;
  r.timing = {{"plan", t.plan}, {"topology", t.topology}, {"mesh", t.mesh},
              {"mesh_check", t.mesh_check}};
  Stopwatch clock;
  const worldgen::MeshReport& m = r.mine.mesh_report;
  if (!m.polygon_mesh || !m.closed || !m.outward_oriented) {
    throw std::logic_error("generated mesh is not closed, manifold and outward oriented");
  }

  r.files.add("scenario.resolved.yaml", resolvedYaml(scenario));
  r.files.add("plan.json", planJson(scenario, r.mine).dump(1) + "\n");
  r.files.add("mine.ply", encodePly(r.mine.mesh));
  r.files.add("map.png", encodePng(drawMap(r.mine, scenario.name).image));
  r.summary = summaryHeader(scenario, r.mine);
  r.timing["encode"] = clock.lap();
  return r;
}

}  // namespace mineloop::app

namespace mineloop::app {
namespace {

/// Vehicle-frame cloud of several laser scans, with the raw polar values beside x, y, z.
CloudColumns cloudOf(const std::vector<std::pair<int, const sensors::LaserScan*>>& scans) {
  CloudColumns c;
  c.names = {"x", "y", "z", "range", "beam_deg", "tilt_deg", "laser", "flags"};
  c.columns.assign(c.names.size(), {});
  for (const auto& [laser, scan] : scans) {
    for (const sensors::LaserReturn& r : scan->returns) {
      if (!r.valid()) continue;
      const float values[] = {r.point_vehicle.x(), r.point_vehicle.y(), r.point_vehicle.z(),
                              r.range,  r.beam_deg, r.tilt_deg, static_cast<float>(laser),
                              static_cast<float>(r.flags)};
      for (std::size_t k = 0; k < c.names.size(); ++k) c.columns[k].push_back(values[k]);
    }
  }
  return c;
}

/// A spinning lidar's scan as its ROS driver publishes it: x, y, z in the sensor frame, ring
/// (2-byte unsigned), time since the scan's start [s], range [m].
CloudColumns lidarCloud(const sensors::MovingScan& scan, const std::vector<Eigen::Vector3f>& points) {
  CloudColumns c;
  c.names = {"x", "y", "z", "ring", "time", "range"};
  c.types = {'F', 'F', 'F', 'U', 'F', 'F'};
  c.columns.assign(c.names.size(), {});
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float values[] = {points[i].x(), points[i].y(), points[i].z(),
                            static_cast<float>(scan.ring[i]), scan.time[i], scan.range[i]};
    for (std::size_t k = 0; k < c.names.size(); ++k) c.columns[k].push_back(values[k]);
  }
  return c;
}

/// One spinning lidar of the list (or of `scan --sensor`), one rotation from the pose while
/// driving straight ahead at `speed`: the raw cloud and the one de-skewed to the rotation's
/// start (with the true motion: `scan` has no odometry), as lidar_NAME.pcd and _deskewed.pcd.
nlohmann::json scanLidar(const Scenario& scenario, const sensors::RaycastScene& scene,
                         const Eigen::Isometry3d& T_world_vehicle, const MountedSensor& mounted,
                         double speed, const std::string& name, std::uint64_t stream,
                         OutputSet& files) {
  const sensors::SpinningLidar lidar(scenario.sensor.lidarAt(mounted));
  const LidarRequest request{mounted.model, speed};
  const sensors::PoseAt drive = [&](double t) {
    Eigen::Isometry3d T = T_world_vehicle;
    T.translation() += request.speed * t * T_world_vehicle.linear().col(0);
    return T;
  };
  const sensors::MovingScan scan =
      sensors::scanMoving(lidar, scene, drive, 0.0, scenario.seed, stream);
  files.add("lidar_" + name + ".pcd", encodePcd(lidarCloud(scan, scan.points)));
  files.add("lidar_" + name + "_deskewed.pcd",
            encodePcd(lidarCloud(scan, sensors::deskew(scan, lidar.T_vehicle_sensor(), drive, 0.0))));
  return {{"model", request.model}, {"rays", scan.rays}, {"returns", scan.size()},
          {"speed_m_s", request.speed}, {"period_s", lidar.scanPeriod()},
          {"skew_m", request.speed * lidar.scanPeriod()}};
}

bool inFreeSpace(const worldgen::Plan& plan, const Vec2& p) {
  if (!contains(plan.boundary.outline, p)) return false;
  for (const worldgen::Obstacle& o : plan.pillars) {
    if (contains(o.outline, p)) return false;
  }
  for (const worldgen::ClutterItem& c : plan.clutter) {
    if (!c.footprint.empty() && contains(c.footprint, p)) return false;
  }
  return true;
}

}  // namespace

ScanResult runScan(const Scenario& scenario, double x, double y, double yaw_deg,
                   const LidarRequest& request) {
  ScanResult r;
  r.mine = generateForScenario(scenario);
  const worldgen::Plan& plan = r.mine.plan;
  const Vec2 xy(x, y);
  const double clearance = worldgen::clearanceAt(worldgen::gvdObstacles(plan), xy);
  if (!inFreeSpace(plan, xy) || clearance < 0.5 * scenario.vehicle.width) {
    Vec2 lo = plan.boundary.outline.front(), hi = lo;
    for (const Vec2& p : plan.boundary.outline) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    std::ostringstream msg;
    msg.precision(4);
    msg << "--pose " << x << "," << y << "," << yaw_deg
        << ": the vehicle does not fit there (outside the mine's free space, or closer than "
           "half the vehicle width to a rib); the workings span x "
        << lo.x() << ".." << hi.x() << ", y " << lo.y() << ".." << hi.y() << " m";
    throw InputError(msg.str());
  }
  Eigen::Isometry3d T_world_vehicle = Eigen::Isometry3d::Identity();
  T_world_vehicle.translation() = Eigen::Vector3d(x, y, plan.terrain.floorZ(xy));
  T_world_vehicle.linear() =
      Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();

  const sensors::RaycastScene scene(r.mine.mesh);
  // The lms200s of the list in order, laser k of n: stream k its 2D scan, n + k its 3D sweep;
  // the lidars after them (Groundhog's pair: 0/1 the 2D scans, 2/3 the sweeps, 4 a lidar).
  std::vector<sensors::Lms200> lasers;
  std::vector<MountedSensor> lidars;
  std::vector<LaserMount> mounts;
  for (const MountedSensor& m : scenario.sensor.mounted) {
    if (m.isLaser()) {
      lasers.emplace_back(scenario.sensor.at(m.mount));
      mounts.push_back(m.mount);
    } else {
      lidars.push_back(m);
    }
  }
  if (!request.model.empty()) lidars.push_back({request.model, {0.0, 0.0, 1.0, 0.0}});
  const std::size_t n = lasers.size();
  for (std::size_t k = 0; k < n; ++k) {
    r.scan2d.push_back(lasers[k].scan2d(scene, T_world_vehicle, scenario.seed, k));
    r.scan3d.push_back(lasers[k].scan3d(scene, T_world_vehicle, scenario.seed, n + k));
  }
  r.T_world_vehicle = T_world_vehicle;

  std::vector<std::pair<int, const sensors::LaserScan*>> of2d, of3d;
  for (std::size_t k = 0; k < n; ++k) {
    of2d.emplace_back(static_cast<int>(k), &r.scan2d[k]);
    of3d.emplace_back(static_cast<int>(k), &r.scan3d[k]);
  }
  const CloudColumns cloud2d = cloudOf(of2d);
  const CloudColumns cloud3d = cloudOf(of3d);
  r.files.add("scenario.resolved.yaml", resolvedYaml(scenario));
  if (n > 0) {
    r.files.add("scan2d.pcd", encodePcd(cloud2d));
    r.files.add("scan2d.ply", encodePointPly(cloud2d));
    r.files.add("scan3d.pcd", encodePcd(cloud3d));
    r.files.add("scan3d.ply", encodePointPly(cloud3d));
  }

  // Top-down: the 2D scan over the plan, in the true frame.
  MapCanvas canvas = drawMap(r.mine, scenario.name + " SCAN");
  const Vec2 vehicle_px = canvas.toPixel(xy);
  for (std::size_t i = 0; i < cloud2d.size(); ++i) {
    const Eigen::Vector3d p_world =
        T_world_vehicle * Eigen::Vector3d(cloud2d.columns[0][i], cloud2d.columns[1][i], cloud2d.columns[2][i]);
    const Rgb colour = cloud2d.columns[6][i] == 0.0f ? Rgb{230, 0, 120} : Rgb{0, 160, 90};
    const Vec2 px = canvas.toPixel(p_world.head<2>());
    drawLine(canvas.image, vehicle_px, px, Rgb{250, 200, 220}, 1.0);
    fillCircle(canvas.image, px, 1.5, colour);
  }
  const Vec2 heading(std::cos(yaw_deg * std::numbers::pi / 180.0),
                     -std::sin(yaw_deg * std::numbers::pi / 180.0));
  fillCircle(canvas.image, vehicle_px, 5.0, Rgb{20, 20, 20});
  drawLine(canvas.image, vehicle_px, vehicle_px + heading * 18.0, Rgb{20, 20, 20}, 3.0);
  r.files.add("scan2d.png", encodePng(canvas.image));

  nlohmann::json summary;
  summary["format"] = "mineloop.scan/1";
  summary["pose"] = {{"x", x}, {"y", y}, {"z", T_world_vehicle.translation().z()}, {"yaw_deg", yaw_deg}};
  auto stats = [](const sensors::LaserScan& s) {
    std::size_t valid = 0, mixed = 0, dust = 0, dropout = 0;
    for (const auto& ret : s.returns) {
      valid += ret.valid();
      mixed += (ret.flags & sensors::LaserReturn::kMixed) != 0;
      dust += (ret.flags & sensors::LaserReturn::kDust) != 0;
      dropout += (ret.flags & sensors::LaserReturn::kDropout) != 0;
    }
    return nlohmann::json{{"lines", s.lines}, {"beams", s.beams}, {"returns", valid},
                          {"mixed", mixed}, {"dust", dust}, {"dropouts", dropout}};
  };
  // Groundhog's pair keeps its names; any other list numbers its lasers.
  const bool groundhog = n == 2 && mounts[0].yaw_deg == 0.0 && mounts[1].yaw_deg == 180.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string name = groundhog ? (k == 0 ? "front" : "back") : "laser" + std::to_string(k);
    summary["scan2d"][name] = stats(r.scan2d[k]);
    summary["scan3d"][name] = stats(r.scan3d[k]);
  }
  for (std::size_t j = 0; j < lidars.size(); ++j) {
    std::size_t same = 0;
    for (std::size_t i = 0; i < j; ++i) same += lidars[i].model == lidars[j].model;
    const std::string name = lidars[j].model + (same ? "_" + std::to_string(same) : "");
    const nlohmann::json l = scanLidar(scenario, scene, T_world_vehicle, lidars[j],
                                       request.speed, name, 2 * n + j, r.files);
    if (lidars.size() == 1) summary["lidar"] = l;
    else summary["lidar"][name] = l;
  }
  r.files.add("summary.json", summary.dump(2) + "\n");
  return r;
}

}  // namespace mineloop::app
