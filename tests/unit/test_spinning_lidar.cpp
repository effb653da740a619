// Spinning lidars against analytic geometry: exact ranges without noise, beams as the data
// sheets give them, and the skew of a straight drive with its removal by de-skewing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "common/error.hpp"
#include "sensors/moving_scan.hpp"
#include "sensors/raycast_scene.hpp"
#include "sensor_geometry.hpp"
#include "sensors/spinning_lidar.hpp"

namespace mineloop::sensors {
namespace {

using test_geometry::box;
using test_geometry::boxRange;

constexpr double kDeg = std::numbers::pi / 180.0;

SpinningLidarSettings noiseFree(SpinningLidarSettings s) {
  s.noise.range_sigma = s.noise.dropout = s.noise.range_resolution = 0.0;
  s.T_vehicle_sensor.translation() = Eigen::Vector3d(0.2, 0.0, 0.8);
  return s;
}

PoseAt still(const Eigen::Vector3d& at) {
  return [at](double) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = at;
    return T;
  };
}

class SpinningLidars : public ::testing::TestWithParam<SpinningLidarSettings (*)()> {};

TEST_P(SpinningLidars, BoxRoomRangesAreExactWithoutNoise) {
  const SpinningLidar lidar(noiseFree(GetParam()()));
  const Eigen::Vector3d lo(-6, -4, -0.5), hi(7, 5, 2.5);
  const RaycastScene scene(box(lo, hi));
  const Eigen::Vector3d at(0.3, -0.2, 0.0);
  const MovingScan scan = scanMoving(lidar, scene, still(at), 0.0, 1, 0);
  ASSERT_EQ(scan.size(), lidar.firings().size());  // a closed room: every beam returns
  const Eigen::Vector3d origin = at + lidar.T_vehicle_sensor().translation();
  double worst = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d d = scan.points[i].cast<double>().normalized();
    worst = std::max(worst, std::abs(scan.range[i] - boxRange(origin, d, lo, hi)));
  }
  EXPECT_LT(worst, 1e-3);
}

TEST_P(SpinningLidars, CylinderRangesAreExactWithoutNoise) {
  const SpinningLidar lidar(noiseFree(GetParam()()));
  const int n = 2048;  // a vertical cylinder of radius 4 m round the sensor, 100 m tall
  const double r = 4.0;
  const TriMesh m = test_geometry::cylinder(0.0, 0.0, r, -50.0, 50.0, n);
  const RaycastScene scene(m);
  const Eigen::Vector3d at(-0.2, 0.0, -0.8);  // the sensor (mounted 0.2 m ahead) on the axis
  const MovingScan scan = scanMoving(lidar, scene, still(at), 0.0, 1, 0);
  ASSERT_EQ(scan.size(), lidar.firings().size());
  // Range to the wall along a beam of elevation e: r / cos(e), less the polygon's sagitta.
  const double sagitta = r * (1.0 - std::cos(std::numbers::pi / n));
  double worst = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const double horizontal = std::hypot(p.x(), p.y());
    worst = std::max(worst, std::abs(horizontal - r) - sagitta);
  }
  EXPECT_LT(worst, 1e-3);
}

TEST_P(SpinningLidars, BeamsAreTheDataSheets) {
  const SpinningLidarSettings s = GetParam()();
  const SpinningLidar lidar(s);
  const std::vector<Firing>& f = lidar.firings();
  const std::size_t beams = s.elevations_deg.size();
  ASSERT_EQ(f.size(), beams * static_cast<std::size_t>(lidar.columnsPerRotation()));
  std::set<std::uint16_t> rings;
  std::vector<double> by_ring(beams);
  for (std::size_t k = 0; k < beams; ++k) {
    const double el = std::asin(static_cast<double>(f[k].direction.z())) / kDeg;
    EXPECT_NEAR(el, s.elevations_deg[k], 1e-4);  // firing order as the data sheet's
    rings.insert(f[k].ring);
    by_ring[f[k].ring] = el;
  }
  EXPECT_EQ(rings.size(), beams);
  EXPECT_TRUE(std::is_sorted(by_ring.begin(), by_ring.end()));  // ring 0 lowest
  // Columns: the first beam's azimuth steps by 360 deg / columns, in time order.
  for (int c = 1; c < 5; ++c) {
    const Eigen::Vector3f& d = f[c * beams].direction;
    const double az = std::atan2(static_cast<double>(d.y()), static_cast<double>(d.x())) / kDeg;
    EXPECT_NEAR(az, c * 360.0 * s.rate_hz *
                        (s.sequence_period_s > 0 ? s.sequence_period_s : 1.0 / (s.rate_hz * s.columns)),
                1e-3);
  }
  for (std::size_t k = 1; k < f.size(); ++k) ASSERT_LE(f[k - 1].time, f[k].time);
  EXPECT_LT(f.back().time, lidar.scanPeriod());
}

INSTANTIATE_TEST_SUITE_P(Models, SpinningLidars, ::testing::Values(&vlp16, &os1_64),
                         [](const auto& info) { return info.param().model; });

TEST(SpinningLidar, DataSheetFigures) {
  const SpinningLidar vlp(vlp16()), os1(os1_64());
  EXPECT_EQ(vlp.columnsPerRotation(), 1808);  // 0.1 s / 55.296 us
  EXPECT_NEAR(vlp.azimuthStepDeg(), 0.199, 0.001);
  EXPECT_EQ(vlp.firings().size(), 1808u * 16u);  // ~289k points/s at 10 Hz, as the data sheet
  EXPECT_NEAR(vlp.firings()[1].time - vlp.firings()[0].time, 2.304e-6, 1e-12);
  EXPECT_EQ(os1.columnsPerRotation(), 1024);
  EXPECT_EQ(os1.firings().size(), 1024u * 64u);
  EXPECT_EQ(os1.firings()[0].time, os1.firings()[63].time);  // a column at once
}

TEST(SpinningLidar, BadSettingsNameTheirField) {
  SpinningLidarSettings s = vlp16();
  s.rate_hz = 0.0;
  try {
    validate(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rate_hz"), std::string::npos) << e.what();
  }
  s = os1_64();
  s.azimuth_offsets_deg = {1.0};
  EXPECT_THROW(validate(s), InputError);
  s = os1_64();
  s.noise.max_range = 0.1;
  EXPECT_THROW(SpinningLidar{s}, InputError);
}

// A straight drive at v along x: each firing sees the room from where the sensor is at its
// time, so the raw point is the still point less v t (the analytic skew, up to v / rate); the
// de-skew with the odometry moves it back to within the odometry's error.
TEST(MovingScan, TheSkewOfAStraightDriveIsAnalyticAndDeskewingRemovesIt) {
  const SpinningLidar lidar(noiseFree(vlp16()));
  const Eigen::Vector3d lo(-20, -4, -0.5), hi(25, 5, 2.5);
  const RaycastScene scene(box(lo, hi));
  const double v = 2.0, t0 = 3.0;  // [m/s], [s]
  const auto drive = [](double speed) -> PoseAt {
    return [speed](double t) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(speed * t, 0.0, 0.0);
      return T;
    };
  };
  const MovingScan scan = scanMoving(lidar, scene, drive(v), t0, 1, 0);
  ASSERT_EQ(scan.size(), lidar.firings().size());
  const Eigen::Vector3d mount = lidar.T_vehicle_sensor().translation();
  double worst = 0.0, largest_skew = 0.0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    // The wall point hit, in the frame the sensor had at the scan's start.
    const Eigen::Vector3d origin(v * (t0 + scan.time[i]), 0.0, 0.0);
    const Eigen::Vector3d d = scan.points[i].cast<double>().normalized();
    const Eigen::Vector3d start = Eigen::Vector3d(v * t0, 0, 0) + mount;
    const Eigen::Vector3d hit = origin + mount + boxRange(origin + mount, d, lo, hi) * d;
    const Eigen::Vector3d expected = hit - start - Eigen::Vector3d(v * scan.time[i], 0, 0);
    worst = std::max(worst, (scan.points[i].cast<double>() - expected).norm());
    largest_skew = std::max(largest_skew, v * static_cast<double>(scan.time[i]));
  }
  EXPECT_LT(worst, 2e-3);
  EXPECT_NEAR(largest_skew, v / 10.0, 1e-3);  // 0.2 m over one rotation at 10 Hz
  // De-skewed to the scan's start with exact odometry: the points lie on the walls.
  const auto onWall = [&](const std::vector<Eigen::Vector3f>& pts) {
    double w = 0.0;
    for (const Eigen::Vector3f& p : pts) {
      const Eigen::Vector3d q = p.cast<double>() + Eigen::Vector3d(v * t0, 0, 0) + mount;
      double d = 1e30;
      for (int k = 0; k < 3; ++k) d = std::min({d, std::abs(q[k] - lo[k]), std::abs(q[k] - hi[k])});
      w = std::max(w, d);
    }
    return w;
  };
  EXPECT_LT(onWall(deskew(scan, lidar.T_vehicle_sensor(), drive(v), 0.0)), 2e-3);
  // Raw, the skew shows: the points leave the walls by up to v / rate.
  EXPECT_GT(onWall(scan.points), 0.1);
  // Odometry 1 % fast: within 1 % of the distance driven during the scan (2 mm), and more.
  const double err = onWall(deskew(scan, lidar.T_vehicle_sensor(), drive(1.01 * v), 0.0));
  EXPECT_LT(err, 0.01 * v * (t0 + 0.1) + 2e-3);
}

TEST(MovingScan, ABlockOfFiringsTakesItsPosesLinearly) {
  // A turning drive at 1 m/s and 0.5 rad/s: every firing's ray against the one cast from the
  // pose at its own time, over the first block of 1024 firings and a whole rotation's blocks.
  const PoseAt turn = [](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(2.0 * std::sin(0.5 * t), 2.0 * (1.0 - std::cos(0.5 * t)), 0.0);
    return T;
  };
  for (const SpinningLidarSettings& s : {vlp16(), os1_64()}) {
    const SpinningLidar lidar(noiseFree(s));
    const std::vector<Firing>& f = lidar.firings();
    double worst_origin = 0.0, worst_direction = 0.0;
    for (std::size_t lo = 0; lo < f.size(); lo += 1024) {
      const std::size_t hi = std::min(f.size(), lo + 1024);
      RayBatch rays;
      firingRays(lidar, turn, 2.0, lo, hi, rays);
      for (std::size_t k = lo; k < hi; ++k) {
        const Eigen::Isometry3d T = turn(2.0 + f[k].time) * lidar.T_vehicle_sensor();
        const auto i = static_cast<Eigen::Index>(k - lo);
        const Eigen::Vector3d o(rays.org_x[i], rays.org_y[i], rays.org_z[i]);
        const Eigen::Vector3d d(rays.dir_x[i], rays.dir_y[i], rays.dir_z[i]);
        worst_origin = std::max(worst_origin, (o - T.translation()).norm());
        worst_direction = std::max(worst_direction, (d - T.linear() * f[k].direction.cast<double>()).norm());
      }
    }
    EXPECT_LT(worst_origin, 1e-5) << s.model;   // float origins near (2, 0.5) m: ~1e-7 m
    EXPECT_LT(worst_direction, 2e-6) << s.model;
  }
}

TEST(MovingScan, SameBytesOnAnyThreadCountAndNoiseSeeded) {
  const SpinningLidar lidar(os1_64());
  const RaycastScene scene(box(Eigen::Vector3d(-9, -6, -1), Eigen::Vector3d(9, 6, 3)));
  const MovingScan a = scanMoving(lidar, scene, still(Eigen::Vector3d::Zero()), 0.0, 5, 2);
  const MovingScan b = scanMoving(lidar, scene, still(Eigen::Vector3d::Zero()), 0.0, 5, 2);
  const MovingScan c = scanMoving(lidar, scene, still(Eigen::Vector3d::Zero()), 0.0, 5, 3);
  EXPECT_EQ(a.points, b.points);
  EXPECT_NE(a.range, c.range);
  // Dropout near its rate (0.1 %), and ranges quantized to the millimetre.
  const double dropped = 1.0 - double(a.size()) / double(a.rays);
  EXPECT_NEAR(dropped, 0.001, 0.0006);
  for (float r : a.range) ASSERT_NEAR(std::round(r * 1000.0) / 1000.0, r, 1e-5);
}

}  // namespace
}  // namespace mineloop::sensors
