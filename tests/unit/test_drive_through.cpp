// The drive-through survey: poses interpolated between physics steps, a lidar rotation placed
// in the odometry frame (on the walls when odometry is exact), the slice of the 2D local map,
// and a short survey with a VLP-16 whose observations the node detection takes unchanged.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>

#include "apps/commands.hpp"
#include "apps/scenario.hpp"
#include "apps/survey_files.hpp"
#include "common/error.hpp"
#include "robot/lidar_pass.hpp"
#include "robot/survey.hpp"
#include "sensor_geometry.hpp"
#include "sensors/raycast_scene.hpp"
#include "sensors/spinning_lidar.hpp"

namespace mineloop::robot {
namespace {

using sensors::test_geometry::box;

Eigen::Isometry3d at(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

TEST(PoseHistory, InterpolatesBetweenStepsAndHoldsAtTheEnds) {
  PoseHistory h;
  // A step turns the vehicle by milliradians: interpolated, the angle is linear in time.
  h.add(1.0, at(0, 0, 0), at(10, 0, 0.2), 0.0);
  h.add(2.0, at(2, 4, 0.004), at(12, 0, 0.206), 3.0);
  const Eigen::Isometry3d m = h.truthAt(1.25);
  EXPECT_NEAR(m.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(m.translation().y(), 1.0, 1e-12);
  EXPECT_NEAR(yawOf(m.linear()), 0.001, 1e-9);
  EXPECT_NEAR(yawOf(h.odomAt(1.5).linear()), 0.203, 1e-9);
  EXPECT_NEAR(h.distanceAt(1.5), 1.5, 1e-12);
  EXPECT_NEAR(h.truthAt(0.0).translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(h.truthAt(9.0).translation().y(), 4.0, 1e-12);
  h.add(3.0, at(4, 4, 0.004), at(14, 0, 0.206), 5.0);
  h.dropBefore(2.5);  // keeps the sample at 2 s: 2.5 s still interpolates
  EXPECT_NEAR(h.truthAt(2.5).translation().x(), 3.0, 1e-12);
}

TEST(PlaceSweep, ARotationOnTheMoveLandsOnTheWallsWithExactOdometryAndSlicesTheLevelBeams) {
  sensors::SpinningLidarSettings s = sensors::vlp16();
  s.noise.range_sigma = s.noise.dropout = s.noise.range_resolution = 0.0;
  s.T_vehicle_sensor.translation() = Eigen::Vector3d(0.3, 0.0, 1.2);
  const sensors::SpinningLidar lidar(s);
  const Eigen::Vector3d lo(-20, -4, -0.5), hi(25, 5, 2.5);
  const sensors::RaycastScene scene(box(lo, hi));
  // A turn at 2 m/s and 0.5 rad/s, sampled every 10 ms; the odometry frame is the world
  // shifted by (100, -50) and turned by 0.3 rad, so the points are compared through it.
  const Eigen::Isometry3d T_odom_world = at(100, -50, 0.3);
  PoseHistory h;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.01 * k, yaw = 0.5 * t;
    const Eigen::Isometry3d T(at(2.0 * t * std::cos(0.5 * yaw), 2.0 * t * std::sin(0.5 * yaw), yaw));
    h.add(t, T, T_odom_world * T, 2.0 * t);
  }
  const sensors::MovingScan scan =
      sensors::scanMoving(lidar, scene, [&](double t) { return h.truthAt(t); }, 0.1, 1, 0);
  const LidarSweep sweep = placeSweep(lidar, scan, h, 1.2);
  ASSERT_EQ(sweep.points_odom.size(), lidar.firings().size());  // a closed box: every beam
  double worst = 0.0;
  for (const Eigen::Vector3f& p : sweep.points_odom) {
    const Eigen::Vector3d q = T_odom_world.inverse() * p.cast<double>();
    double d = 1e30;
    for (int k = 0; k < 3; ++k) d = std::min({d, std::abs(q[k] - lo[k]), std::abs(q[k] - hi[k])});
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst, 2e-3);
  // The slice: the two beams at +-1 deg of each of the 1808 sequences, no misses in a box.
  EXPECT_EQ(sweep.slice.points.size(), 2u * 1808u);
  EXPECT_TRUE(sweep.slice.misses.empty());
  EXPECT_NEAR(sweep.distance, 2.0 * 0.15, 1e-9);
  const Eigen::Vector3d mid = T_odom_world * h.truthAt(0.15) * s.T_vehicle_sensor.translation();
  EXPECT_LT((sweep.origin_odom - mid).norm(), 1e-9);
}

TEST(PlaceSweep, BeamsWithoutAReturnAreMissesAtTheMaximumRange) {
  sensors::SpinningLidarSettings s = sensors::os1_64();
  s.noise.dropout = 0.0;
  const sensors::SpinningLidar lidar(s);
  // Only a floor and a ceiling 5 m away: the beams within 1.2 deg of level reach them beyond
  // the maximum range (120 m), so they never return.
  const sensors::RaycastScene scene(box(Eigen::Vector3d(-500, -500, -5), Eigen::Vector3d(500, 500, 5)));
  PoseHistory h;
  h.add(0.0, at(0, 0, 0), at(0, 0, 0), 0.0);
  h.add(1.0, at(0, 0, 0), at(0, 0, 0), 0.0);
  const sensors::MovingScan scan =
      sensors::scanMoving(lidar, scene, [&](double t) { return h.truthAt(t); }, 0.0, 1, 0);
  const LidarSweep sweep = placeSweep(lidar, scan, h, 1.2);
  EXPECT_TRUE(sweep.slice.points.empty());
  // OS1-64 beams within 1.2 deg of level: +-0.357 and +-1.071 deg, 1024 columns each.
  ASSERT_EQ(sweep.slice.misses.size(), 4u * 1024u);
  for (const Eigen::Vector2d& m : sweep.slice.misses)
    ASSERT_NEAR(m.norm(), s.noise.max_range * std::cos(1.071 * std::numbers::pi / 180.0), 0.1);
}

app::Scenario vlp16Bruceton(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"robot.drive_through=true",
                                   "sensors=[{model: vlp16, mount: {x: 0.0, z: 1.2}}]",
                                   "robot.octomap_resolution=0.5"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return app::loadScenarioFile(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml", sets, std::nullopt);
}

TEST(DriveThrough, ObservationsAreMadeOnTheMoveAndDetectionTakesThemUnchanged) {
  const app::Scenario sc = vlp16Bruceton({"mine.uniform=true", "robot.max_legs=3"});
  const worldgen::Mine mine = app::generateForScenario(sc);
  const SurveyResult r = runSurvey(mine, app::surveySettings(sc), 4);
  ASSERT_EQ(r.observations.size(), 3u);
  const double per_rotation = 16.0 * 1808.0;
  // One rotation every 0.1 s from the end of the 1 s settling on the suspension.
  EXPECT_NEAR(static_cast<double>(r.rays) / per_rotation, (r.sim_time - 1.0) * 10.0, 1.5);
  for (const Observation& o : r.observations) {
    EXPECT_EQ(o.node.degree, o.truth.degree) << "observation " << o.id;
    EXPECT_LT(o.truth.position_error, 0.5);
    EXPECT_GT(o.node.coverage, 0.8);
    EXPECT_GT(o.scan3d.points.size(), 10000u);
    EXPECT_GT(o.map.scans.size(), 20u);
    // The heading of motion on arrival points back along a detected corridor (the one arrived
    // by), though the vehicle passes the junction half way through its turn.
    double best = 1e9;
    for (double h : o.node.headings)
      best = std::min(best, std::abs(std::remainder(h + o.odom_local.yaw - o.arrival_heading - std::numbers::pi,
                                                    2.0 * std::numbers::pi)));
    EXPECT_LT(best, 15.0 * std::numbers::pi / 180.0) << "observation " << o.id;
  }
  // It never stopped: the slowest trajectory sample after the start is well above rest.
  double slowest = 1e9;
  for (std::size_t k = 20; k + 1 < r.trajectory.size(); ++k) {
    const double dt = r.trajectory[k + 1].t - r.trajectory[k].t;
    const double v = (r.trajectory[k + 1].T_world_vehicle.translation() -
                      r.trajectory[k].T_world_vehicle.translation()).norm() / dt;
    if (r.trajectory[k + 1].t < r.observations.back().time) slowest = std::min(slowest, v);
  }
  EXPECT_GT(slowest, 0.2);
}

TEST(DriveThrough, SameBytesOnOneAndTwoThreads) {
  // One leg at 2 m/s: half the rotations of the cruise speed, the same code paths.
  const app::Scenario sc = vlp16Bruceton({"robot.max_legs=1", "robot.speed=2"});
  const worldgen::Mine mine = app::generateForScenario(sc);
  const SurveySettings s = app::surveySettings(sc);
  SurveyResult a, b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    a = runSurvey(mine, s, 9);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    b = runSurvey(mine, s, 9);
  }
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (std::size_t i = 0; i < a.observations.size(); ++i) {
    EXPECT_EQ(a.observations[i].map.points(), b.observations[i].map.points());
    EXPECT_EQ(a.observations[i].scan3d.points, b.observations[i].scan3d.points);
  }
  EXPECT_EQ(a.octomap, b.octomap);
}

TEST(DriveThrough, TheSurveySettingsRefuseAMismatchedSensorList) {
  SurveySettings s;
  s.drive_through = true;  // no lidar
  s.lasers.emplace_back();
  const app::Scenario sc = vlp16Bruceton({"robot.max_legs=1"});
  const worldgen::Mine mine = app::generateForScenario(sc);
  EXPECT_THROW(runSurvey(mine, s, 1), std::invalid_argument);
  s.drive_through = false;
  s.lidars.push_back(sensors::vlp16());
  EXPECT_THROW(runSurvey(mine, s, 1), std::invalid_argument);
}

}  // namespace
}  // namespace mineloop::robot
