#include "apps/survey_files.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/format.hpp"
#include "apps/map_figure.hpp"
#include "common/pcd.hpp"
#include "common/raster.hpp"
#include "common/stopwatch.hpp"
#include "results/degree_confusion.hpp"

namespace mineloop::app {
namespace {

std::string indexName(const char* stem, int id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%03d.pcd", stem, id);
  return buf;
}

}  // namespace

robot::SurveySettings surveySettings(const Scenario& sc) {
  robot::SurveySettings s;
  s.vehicle.mass = sc.robot.mass;
  s.vehicle.width = sc.vehicle.width;
  s.odometry = sc.robot.odometry;
  s.controller = sc.robot.controller;
  s.controller.turn_speed = std::min(s.controller.turn_speed, s.controller.cruise_speed);
  for (const MountedSensor& m : sc.sensor.mounted) {
    if (m.isLaser())
      s.lasers.push_back(sc.sensor.at(m.mount));
    else
      s.lidars.push_back(sc.sensor.lidarAt(m));
  }
  s.drive_through = sc.robot.drive_through;
  s.slice_elevation_deg = sc.robot.slice_elevation_deg;
  s.cloud_radius = sc.robot.cloud_radius;
  s.cloud_range = sc.robot.cloud_range;
  s.approach = sc.robot.approach;
  s.depart = sc.robot.depart;
  s.scan_spacing = sc.robot.scan_spacing;
  s.octomap_resolution = sc.robot.octomap_resolution;
  s.max_legs = sc.robot.max_legs;
  s.changes = sc.changes;
  return s;
}

namespace {

/// What the files after the survey need of one observation once its clouds are written.
struct ObservationDigest {
  int id = 0, junction = -1, true_degree = 0, degree = 0;
  Eigen::Vector2d node_world = Eigen::Vector2d::Zero();
  double coverage = 0.0, position_error = 0.0, radius_error = 0.0;
};

/// The survey's sink: each observation's observations.json entry and its two PCD files are
/// made as soon as the robot completes it, so no cloud outlives its stop.
class ObservationFiles {
 public:
  ObservationFiles(OutputSet& files, bool changes) : files_(files), changes_(changes) {}
  void add(robot::Observation&& o);
  nlohmann::json entries = nlohmann::json::array();
  std::vector<ObservationDigest> digests;

 private:
  OutputSet& files_;
  bool changes_;  ///< the mine changes between passes: its truth is written
};

/// dataset/changes.json, truth: every change site and the stops (epochs) it was there at.
std::string changesJson(const robot::ChangeSchedule& c) {
  nlohmann::json sites = nlohmann::json::array();
  for (std::size_t i = 0; i < c.sites.size(); ++i) {
    const worldgen::ChangeSite& s = c.sites[i];
    std::vector<int> at;
    for (std::size_t k = 0; k < c.present.size(); ++k) {
      if (std::binary_search(c.present[k].begin(), c.present[k].end(), static_cast<int>(i)))
        at.push_back(static_cast<int>(k));
    }
    sites.push_back({{"id", i}, {"kind", worldgen::toString(s.kind)}, {"what", s.what},
                     {"corridor", s.corridor}, {"junction", s.junction},
                     {"center", {s.center.x(), s.center.y()}}, {"present_at_epochs", at}});
  }
  nlohmann::json doc;
  doc["format"] = "mineloop.changes/1";
  doc["epochs"] = c.present.size();
  doc["epoch"] = "epoch k runs from the departure towards stop k (observation k) to the next "
                 "departure; the last is the drive through the last junction";
  doc["sites"] = std::move(sites);
  return doc.dump(1) + "\n";
}

/// summary.json's survey.undrivable_legs: each leg the vehicle could not drive, where it gave
/// up and what the survey did next.
nlohmann::json undrivableJson(const std::vector<robot::UndrivableLeg>& legs) {
  nlohmann::json out = nlohmann::json::array();
  for (const robot::UndrivableLeg& u : legs) {
    nlohmann::json j = {{"leg", u.leg},
                        {"corridor", u.corridor},
                        {"from_junction", u.from_junction},
                        {"to_junction", u.to_junction},
                        {"attempted", u.attempted},
                        {"outcome", u.outcome}};
    if (u.attempted)
      j.update({{"position", {u.position.x(), u.position.y()}},
                {"remaining_m", u.remaining},
                {"recoveries", u.recoveries},
                {"time_s", u.time}});
    out.push_back(std::move(j));
  }
  return out;
}

void ObservationFiles::add(robot::Observation&& o) {
  const std::string map_name = indexName("map2d", o.id), scan_name = indexName("scan3d", o.id);
  // observations.json: sensed fields at the top level, truth under its own key.
  nlohmann::json j;
  j["id"] = o.id;
  j["time_s"] = o.time;
  j["degree"] = o.node.degree;
  j["radius_m"] = o.node.radius;
  j["node_local"] = {o.node.position.x(), o.node.position.y()};
  j["branch_headings_rad"] = o.node.headings;
  j["meet_points"] = o.node.meet_points;
  j["coverage"] = o.node.coverage;
  j["arrival_heading_rad"] = o.arrival_heading;
  j["odom_local"] = {{"x", o.odom_local.x}, {"y", o.odom_local.y}, {"yaw", o.odom_local.yaw}};
  j["map2d"] = map_name;
  j["scan3d"] = scan_name;
  j["map2d_points"] = o.map.size();
  j["scan3d_points"] = o.scan3d.points.size();
  j["truth"] = {{"junction", o.truth.junction},
                {"corridor", o.truth.corridor},
                {"degree", o.truth.degree},
                {"radius_m", o.truth.radius},
                {"T_world_vehicle", poseJson(o.truth.T_world_vehicle)},
                {"node_world", {o.truth.node_world.x(), o.truth.node_world.y()}},
                {"position_error_m", o.truth.position_error},
                {"radius_error_m", o.truth.radius_error}};
  if (changes_) {
    const robot::ChangesSeen& c = o.truth.changes;
    j["truth"]["changes"] = {{"sites", c.sites},
                             {"closed_exits", c.closed_exits},
                             {"changed_since_last_visit", c.changed_since_last_visit}};
  }
  entries.push_back(std::move(j));
  digests.push_back({o.id, o.truth.junction, o.truth.degree, o.node.degree, o.truth.node_world,
                     o.node.coverage, o.truth.position_error, o.truth.radius_error});
  CloudColumns map2d;
  map2d.names = {"x", "y", "z", "scan"};
  map2d.columns.assign(4, {});
  for (std::size_t k = 0; k < o.map.scans.size(); ++k) {
    for (const Eigen::Vector2d& p : o.map.scans[k].points) {
      map2d.columns[0].push_back(static_cast<float>(p.x()));
      map2d.columns[1].push_back(static_cast<float>(p.y()));
      map2d.columns[2].push_back(0.0f);
      map2d.columns[3].push_back(static_cast<float>(k));
    }
  }
  files_.add("dataset/" + map_name, encodePcd(map2d));
  CloudColumns scan3d;
  scan3d.names = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  scan3d.columns.assign(6, {});
  for (std::size_t k = 0; k < o.scan3d.points.size(); ++k) {
    for (int d = 0; d < 3; ++d) {
      scan3d.columns[d].push_back(o.scan3d.points[k][d]);
      scan3d.columns[3 + d].push_back(o.scan3d.normals[k][d]);
    }
  }
  files_.add("dataset/" + scan_name, encodePcd(scan3d));
}

}  // namespace

SurveyStage runSurveyStage(const Scenario& scenario, const worldgen::Mine& mine, OutputSet& files,
                           const robot::SurveyProgress& progress) {
  SurveyStage stage;
  const robot::SurveySettings settings = surveySettings(scenario);
  ObservationFiles written(files, settings.changes.any());
  const auto t0 = std::chrono::steady_clock::now();
  stage.survey = robot::runSurvey(mine, settings, scenario.seed, progress,
                                  [&](robot::Observation&& o) { written.add(std::move(o)); });
  stage.wall_time = secondsSince(t0);
  const robot::SurveyResult& r = stage.survey;
  const std::vector<ObservationDigest>& seen = written.digests;
  std::vector<double> position_errors, radius_errors;
  int degree_ok = 0;
  mapper::DegreePairs degrees;
  for (const ObservationDigest& o : seen) {
    position_errors.push_back(o.position_error);
    radius_errors.push_back(o.radius_error);
    degree_ok += o.degree == o.true_degree;
    degrees.emplace_back(o.true_degree, o.degree);
  }
  nlohmann::json doc;
  doc["format"] = "mineloop.observations/1";
  doc["frames"] = {
      {"local", "odometry pose of the vehicle at the stop (x forward, y left), gravity aligned"},
      {"map2d", "2D local map in the local frame [m]"},
      {"scan3d", "3D scan in the vehicle frame at the stop, origin moved to the detected node [m]"},
      {"odom", "odometry frame: the vehicle's pose at the start of the survey"}};
  doc["observations"] = std::move(written.entries);
  files.add("dataset/observations.json", doc.dump(1) + "\n");

  // Every ordered pair (i, j), i != j: a correct match is the same true junction.
  std::ostringstream pairs;
  pairs << "i,j,match,same_degree\n";
  std::size_t n_pairs = 0, n_correct = 0, n_unequal = 0;
  for (const ObservationDigest& a : seen) {
    for (const ObservationDigest& b : seen) {
      if (a.id == b.id) continue;
      const bool match = a.junction == b.junction;
      const bool same_degree = a.true_degree == b.true_degree;
      pairs << a.id << ',' << b.id << ',' << (match ? 1 : 0) << ',' << (same_degree ? 1 : 0)
            << '\n';
      ++n_pairs;
      n_correct += match;
      n_unequal += !same_degree;
    }
  }
  files.add("dataset/pairs_truth.csv", pairs.str());
  if (!r.octomap.empty()) files.add("dataset/survey.bt", r.octomap);
  if (!r.changes.empty()) files.add("dataset/changes.json", changesJson(r.changes));

  std::ostringstream traj;
  traj << "t,x,y,z,roll,pitch,yaw,odom_x,odom_y,odom_yaw\n";
  for (const robot::TrajectorySample& s : r.trajectory) {
    const Eigen::Vector3d a = rpy(s.T_world_vehicle.linear());
    const Eigen::Vector3d t = s.T_world_vehicle.translation();
    traj << fixed(s.t, 3) << ',' << fixed(t.x()) << ',' << fixed(t.y()) << ',' << fixed(t.z())
         << ',' << fixed(a.x(), 5) << ',' << fixed(a.y(), 5) << ',' << fixed(a.z(), 5) << ','
         << fixed(s.odom.x) << ',' << fixed(s.odom.y) << ',' << fixed(s.odom.yaw, 5) << '\n';
  }
  files.add("dataset/trajectory.csv", traj.str());

  // The picture: true track (dark blue), odometry track placed at the true start (orange),
  // detected nodes placed with the true stop pose (green: degree right, red: wrong).
  MapCanvas canvas = drawMap(mine, scenario.name + " SURVEY");
  if (!r.trajectory.empty()) {
    const Eigen::Isometry2d T_world_odom =
        robot::Pose2::planar(r.trajectory.front().T_world_vehicle).matrix() *
        r.trajectory.front().odom.matrix().inverse();
    for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
      const auto& a = r.trajectory[k - 1];
      const auto& b = r.trajectory[k];
      drawLine(canvas.image, canvas.toPixel(a.T_world_vehicle.translation().head<2>()),
               canvas.toPixel(b.T_world_vehicle.translation().head<2>()), Rgb{30, 60, 200}, 2.0);
      drawLine(canvas.image, canvas.toPixel(T_world_odom * Eigen::Vector2d(a.odom.x, a.odom.y)),
               canvas.toPixel(T_world_odom * Eigen::Vector2d(b.odom.x, b.odom.y)), Rgb{240, 140, 0},
               1.5);
    }
  }
  for (const ObservationDigest& o : seen) {
    const Rgb colour = o.degree == o.true_degree ? Rgb{0, 170, 60} : Rgb{220, 0, 0};
    fillCircle(canvas.image, canvas.toPixel(o.node_world), 4.0, colour);
  }
  files.add("survey.png", encodePng(canvas.image));

  const double n = static_cast<double>(std::max<std::size_t>(1, seen.size()));
  stage.summary["survey"] = {{"observations", seen.size()},
                             {"ordered_pairs", n_pairs},
                             {"correct_pairs", n_correct},
                             {"unequal_degree_pairs", n_unequal},
                             {"route_legs", r.route.legs.size()},
                             {"route_length_m", r.route.length},
                             {"route_u_turns", r.route.u_turns},
                             {"recoveries", r.recoveries},
                             {"max_path_deviation_m", r.max_path_deviation},
                             {"min_uprightness", r.min_uprightness}};
  if (!r.undrivable_legs.empty()) {
    stage.summary["survey"]["undrivable_legs"] = undrivableJson(r.undrivable_legs);
    stage.summary["survey"]["detour_length_m"] = r.detour_length;
  }
  stage.summary["detection"] = {
      {"degree_accuracy", degree_ok / n},
      {"position_error_median_m", median(position_errors)},
      {"radius_error_median_m", median(radius_errors)},
      {"degree_confusion", results::degreeConfusionJson(degrees)},
      {"coverage_min", seen.empty() ? 0.0
                                    : std::min_element(seen.begin(), seen.end(),
                                                       [](const auto& a, const auto& b) {
                                                         return a.coverage < b.coverage;
                                                       })->coverage}};
  // Wall-clock figures are the only thing in the outputs that is not reproducible.
  stage.summary["sim"] = {{"time_s", r.sim_time},
                          {"physics_steps", r.physics_steps},
                          {"rays", r.rays},
                          {"real_time_factor", r.sim_time / std::max(stage.wall_time, 1e-9)}};
  return stage;
}

SurveyRun runSurveyCommand(const Scenario& scenario, bool with_generation,
                           const robot::SurveyProgress& progress) {
  SurveyRun run;
  worldgen::Mine mine;
  nlohmann::json summary;
  if (with_generation) {
    GenerateResult g = runGenerate(scenario);
    run.files = std::move(g.files);
    summary = std::move(g.summary);
    mine = std::move(g.mine);
  } else {
    mine = generateForScenario(scenario);
    run.files.add("scenario.resolved.yaml", resolvedYaml(scenario));
    summary = summaryHeader(scenario, mine);
  }
  run.stage = runSurveyStage(scenario, mine, run.files, progress);
  summary.update(run.stage.summary);
  run.files.add("summary.json", summary.dump(2) + "\n");
  return run;
}

}  // namespace mineloop::app
