// The robot: odometry drift statistics, the route, a short drive checked against the plan,
// node detection on analytic T, X, L and dead-end maps, coverage, and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "apps/commands.hpp"
#include "apps/survey_files.hpp"
#include "robot/controller.hpp"
#include "robot/node_detection.hpp"
#include "robot/odometry.hpp"
#include "robot/route.hpp"
#include "robot/survey.hpp"

namespace mineloop::robot {
namespace {

// ---- odometry ---------------------------------------------------------------------------

struct DriftStats {
  double sd_distance = 0.0, sd_yaw = 0.0;
};

/// Drives 100 m straight at 1 m/s through odometry for many seeds; spread of the errors.
DriftStats drift(const OdometrySettings& s, int seeds) {
  double sd2 = 0.0, sy2 = 0.0;
  const double dt = 1.0 / 120.0, v = 1.0, T = 100.0;
  for (int seed = 0; seed < seeds; ++seed) {
    Odometry odo(s, static_cast<std::uint64_t>(seed));
    for (int k = 0; k < static_cast<int>(T / dt); ++k) odo.update(v * dt, 0.0, dt);
    sd2 += std::pow(odo.distance() - v * T, 2);
    sy2 += std::pow(odo.pose().yaw, 2);
  }
  return {std::sqrt(sd2 / seeds), std::sqrt(sy2 / seeds)};
}

TEST(Odometry, DistanceScaleErrorHasTheConfiguredSigma) {
  OdometrySettings s{0.02, 0.0, 0.0, 0.0};
  const int n = 400;
  const DriftStats d = drift(s, n);
  // Over 100 m the error is 100 * e, e ~ N(0, 0.02): sd 2 m, within 5 standard errors.
  EXPECT_NEAR(d.sd_distance, 2.0, 5.0 * 2.0 / std::sqrt(2.0 * n));
  EXPECT_EQ(d.sd_yaw, 0.0);
}

TEST(Odometry, DistanceNoiseIsARandomWalkPerSquareRootMetre) {
  OdometrySettings s{0.0, 0.05, 0.0, 0.0};
  const int n = 400;
  const DriftStats d = drift(s, n);
  // sigma * sqrt(100 m) = 0.5 m.
  EXPECT_NEAR(d.sd_distance, 0.5, 5.0 * 0.5 / std::sqrt(2.0 * n));
}

TEST(Odometry, GyroBiasAndNoiseGrowAsExpected) {
  const int n = 400;
  // Bias: yaw error = b T with b ~ N(0, 0.001): sd 0.1 rad after 100 s.
  const DriftStats bias = drift({0.0, 0.0, 0.001, 0.0}, n);
  EXPECT_NEAR(bias.sd_yaw, 0.1, 5.0 * 0.1 / std::sqrt(2.0 * n));
  // White noise: sd = density * sqrt(T) = 0.01 * 10 = 0.1 rad.
  const DriftStats noise = drift({0.0, 0.0, 0.0, 0.01}, n);
  EXPECT_NEAR(noise.sd_yaw, 0.1, 5.0 * 0.1 / std::sqrt(2.0 * n));
}

TEST(Odometry, IntegratesACircleExactlyWithoutNoise) {
  Odometry odo({0.0, 0.0, 0.0, 0.0}, 1);
  const double dt = 1.0 / 120.0, R = 5.0, v = 1.0;
  const int steps = static_cast<int>(std::round(2.0 * std::numbers::pi * R / v / dt));
  for (int k = 0; k < steps; ++k) odo.update(v * dt, v / R, dt);
  EXPECT_NEAR(odo.pose().x, 0.0, 0.01);
  EXPECT_NEAR(odo.pose().y, 0.0, 0.01);
}

// ---- route and driving ------------------------------------------------------------------

app::Scenario bruceton(const std::vector<std::string>& sets = {}) {
  return app::loadScenarioFile(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml", sets, std::nullopt);
}

/// Pushes at rest at `at` metres along a straight 10 m path for 5 s (a blocked vehicle).
mineloop::robot::PathFollower blockedAt(double at) {
  using namespace mineloop::robot;
  PathFollower f({{0.0, 0.0}, {10.0, 0.0}}, ControllerSettings{});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(at, 0.0, 0.0);
  for (int k = 0; k < 250; ++k) f.update(T, 0.0, 0.3, 0.02);
  return f;
}

TEST(PathFollower, BlockedOnTheLastStretchStopsThereInsteadOfBackingOff) {
  // 0.3 m before the end (a rubble pile on the stop): arrived, short of the end, braking.
  auto near = blockedAt(9.7);
  EXPECT_TRUE(near.blockedAtEnd());
  EXPECT_TRUE(near.arrived(0.0));
  EXPECT_EQ(near.recoveries(), 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(9.7, 0.0, 0.0);
  EXPECT_EQ(near.update(T, 0.0, 0.3, 0.02).brake, 1.0);
  // Mid-path the same block is a recovery: back off and try again, not arrived.
  auto mid = blockedAt(5.0);
  EXPECT_FALSE(mid.blockedAtEnd());
  EXPECT_FALSE(mid.arrived(0.0));
  EXPECT_GE(mid.recoveries(), 1);
}

TEST(Route, ArrivesAtEveryJunctionOnceFromEachCorridorWithoutUTurns) {
  const worldgen::Mine mine = app::generateForScenario(bruceton());
  const Route route = planRoute(mine.topology);
  ASSERT_EQ(route.legs.size(), 46u);  // 10 x 3 + 4 x 4
  EXPECT_EQ(route.u_turns, 0);
  std::set<std::pair<int, int>> arrivals;
  for (std::size_t i = 0; i < route.legs.size(); ++i) {
    const Leg& leg = route.legs[i];
    EXPECT_TRUE(arrivals.insert({leg.to_junction, leg.corridor}).second);
    EXPECT_EQ(leg.to_junction, route.legs[(i + 1) % route.legs.size()].from_junction);
    EXPECT_LT((leg.path.back() - mine.topology.junctions[leg.to_junction].position).norm(), 1e-9);
  }
  for (const worldgen::Junction& j : mine.topology.junctions) {
    for (int c : j.corridors) EXPECT_TRUE(arrivals.count({j.id, c})) << "junction " << j.id;
  }
}

TEST(Survey, AShortDriveStaysInTheCorridorsAndUpright) {
  // Without clutter nothing can push the vehicle off its line.
  app::Scenario sc =
      bruceton({"mine.uniform=true", "robot.max_legs=3", "robot.octomap_resolution=0"});
  const worldgen::Mine mine = app::generateForScenario(sc);
  const SurveyResult r = runSurvey(mine, app::surveySettings(sc), 3);
  ASSERT_EQ(r.observations.size(), 3u);
  EXPECT_EQ(r.recoveries, 0);
  EXPECT_GT(r.min_uprightness, std::cos(10.0 * std::numbers::pi / 180.0));
  const worldgen::FreeSpace free = worldgen::freeSpace(mine.plan);
  const VehicleSettings v;
  ASSERT_GT(r.trajectory.size(), 100u);
  for (const TrajectorySample& s : r.trajectory) {
    for (double fx : {-0.5, 0.5}) {
      for (double fy : {-0.5, 0.5}) {
        const Eigen::Vector3d corner =
            s.T_world_vehicle * Eigen::Vector3d(fx * v.length, fy * v.width, 0.0);
        const Vec2 c = corner.head<2>();
        ASSERT_TRUE(contains(free.outer, c)) << "t = " << s.t;
        for (const Polygon2& hole : free.holes) ASSERT_FALSE(contains(hole, c)) << "t = " << s.t;
      }
    }
  }
  EXPECT_LT(r.max_path_deviation, 1.5);
  for (const Observation& o : r.observations) {
    EXPECT_EQ(o.node.degree, o.truth.degree);
    EXPECT_LT(o.truth.position_error, 0.3);
    EXPECT_LT(o.truth.radius_error, 0.15);
    EXPECT_GT(o.node.coverage, 0.8);
  }
}

TEST(Survey, SameSeedSameDataSetOtherSeedOtherNoise) {
  app::Scenario sc = bruceton({"robot.max_legs=2", "robot.octomap_resolution=0.5"});
  const worldgen::Mine mine = app::generateForScenario(sc);
  const SurveySettings s = app::surveySettings(sc);
  const SurveyResult a = runSurvey(mine, s, 5), b = runSurvey(mine, s, 5),
                     c = runSurvey(mine, s, 6);
  ASSERT_EQ(a.observations.size(), b.observations.size());
  EXPECT_EQ(a.octomap, b.octomap);
  for (std::size_t i = 0; i < a.observations.size(); ++i) {
    const auto pa = a.observations[i].map.points(), pb = b.observations[i].map.points();
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t k = 0; k < pa.size(); ++k) ASSERT_EQ(pa[k], pb[k]);
    ASSERT_EQ(a.observations[i].scan3d.points, b.observations[i].scan3d.points);
    EXPECT_EQ(a.observations[i].node.position, b.observations[i].node.position);
  }
  EXPECT_NE(a.observations[0].map.points(), c.observations[0].map.points());
  // With a sink, each observation goes to it as it is completed, in id order, and the survey
  // keeps none; what the sink gets is what the survey would have kept.
  std::vector<Observation> sunk;
  const SurveyResult d = runSurvey(mine, s, 5, {}, [&](Observation&& o) {
    EXPECT_EQ(o.id, static_cast<int>(sunk.size()));
    sunk.push_back(std::move(o));
  });
  EXPECT_TRUE(d.observations.empty());
  ASSERT_EQ(sunk.size(), a.observations.size());
  for (std::size_t i = 0; i < sunk.size(); ++i) {
    EXPECT_EQ(sunk[i].map.points(), a.observations[i].map.points());
    EXPECT_EQ(sunk[i].scan3d.points, a.observations[i].scan3d.points);
    EXPECT_EQ(sunk[i].truth.junction, a.observations[i].truth.junction);
  }
  EXPECT_EQ(d.trajectory.size(), a.trajectory.size());
}

// ---- node detection on analytic maps ----------------------------------------------------

struct Segment {
  Eigen::Vector2d a, b;
};

/// Walls of axis-aligned rectangles (pillars) and of a polyline (ribs).
void rect(std::vector<Segment>& w, double x0, double y0, double x1, double y1) {
  const Eigen::Vector2d p[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int k = 0; k < 4; ++k) w.push_back({p[k], p[(k + 1) % 4]});
}

/// The exact 2D scan of the walls from `o`: 720 beams at 0.5 deg, 30 m range (brute force);
/// beams that hit nothing are misses.
ScanSlice scanFrom(const std::vector<Segment>& walls, const Eigen::Vector2d& o) {
  ScanSlice s;
  s.origin = o;
  for (int k = 0; k < 720; ++k) {
    const double a = k * std::numbers::pi / 360.0;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = 30.0;
    for (const Segment& w : walls) {
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d r = w.a - o;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
      const double u = (d.x() * r.y() - d.y() * r.x()) / den;
      if (t > 1e-9 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    if (best < 30.0) {
      s.points.push_back(o + best * d);
    } else {
      s.misses.push_back(o + 30.0 * d);
    }
  }
  return s;
}

LocalMap2d mapOf(const std::vector<Segment>& walls, const std::vector<Eigen::Vector2d>& origins) {
  LocalMap2d m;
  for (const auto& o : origins) m.scans.push_back(scanFrom(walls, o));
  return m;
}

TEST(NodeDetection, XJunctionOfFourPillars) {
  // 6 m entries: corners at (+-3, +-3); node at the centre, radius 3 sqrt(2). A boundary rib
  // 27 m out closes every corridor within the laser's range.
  std::vector<Segment> w;
  rect(w, -27, -27, 27, 27);
  rect(w, -25, -25, -3, -3);
  rect(w, 3, -25, 25, -3);
  rect(w, -25, 3, -3, 25);
  rect(w, 3, 3, 25, 25);
  const LocalMap2d map =
      mapOf(w, {{-8, 0.3}, {-4, 0.3}, {0, 0.3}, {0, 0}, {3, -0.2}, {0, 4}, {0, -5}});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(0, 0));
  ASSERT_TRUE(n.found);
  EXPECT_EQ(n.degree, 4);
  EXPECT_LT(n.position.norm(), 0.1);
  EXPECT_NEAR(n.radius, 3.0 * std::sqrt(2.0), 0.05);
  EXPECT_GT(n.coverage, 0.95);
}

TEST(NodeDetection, CorridorsLongerThanTheRangeAreClearedByBeamsWithoutReturn) {
  // An X of four 60 m pillars, driven through along x only: down the y corridors nothing is
  // within 30 m, and only the beams without a return say that they are free.
  std::vector<Segment> w;
  rect(w, -63, -63, -3, -3);
  rect(w, 3, -63, 63, -3);
  rect(w, -63, 3, -3, 63);
  rect(w, 3, 3, 63, 63);
  LocalMap2d map = mapOf(w, {{-10, 0.2}, {-6, 0.2}, {-2, 0.1}, {0, 0}, {2, -0.1}, {4, 0}});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(0, 0));
  ASSERT_TRUE(n.found);
  EXPECT_EQ(n.degree, 4);
  EXPECT_LT(n.position.norm(), 0.1);
  // The same map without the misses leaves the corridor centre lines unknown.
  for (ScanSlice& s : map.scans) s.misses.clear();
  EXPECT_NE(detectNode(map, Eigen::Vector2d(0, 0)).degree, 4);
}

TEST(NodeDetection, TJunctionAgainstTheRib) {
  // Rib along y = 0, two pillars above with a 6 m cross-cut: node at (0, 5e/8 = 3.75).
  std::vector<Segment> w;
  w.push_back({{-30, 0}, {30, 0}});
  rect(w, -25, 6, -3, 30);
  rect(w, 3, 6, 25, 30);
  const LocalMap2d map = mapOf(w, {{-9, 3}, {-5, 3}, {-1, 3}, {0, 3.5}, {2, 3}, {0, 8}});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(0, 3));
  ASSERT_TRUE(n.found);
  EXPECT_EQ(n.degree, 3);
  EXPECT_LT((n.position - Eigen::Vector2d(0, 3.75)).norm(), 0.1);
  EXPECT_NEAR(n.radius, 3.75, 0.05);
}

TEST(NodeDetection, CornerBendHasDegreeTwo) {
  // An L: the rib's corner at the origin, one pillar inside the bend.
  std::vector<Segment> w;
  w.push_back({{30, 0}, {0, 0}});
  w.push_back({{0, 0}, {0, 30}});
  rect(w, 6, 6, 30, 30);
  const LocalMap2d map = mapOf(w, {{12, 3}, {7, 3}, {3, 3}, {3, 7}, {3, 12}});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(3, 3));
  ASSERT_TRUE(n.found);
  EXPECT_EQ(n.degree, 2);
  // Unlabelled walls: the rib's corner and the pillar's corner make a meet point on the
  // diagonal, but only two branches leave it.
  EXPECT_NEAR(n.position.x(), n.position.y(), 0.15);
}

TEST(NodeDetection, DeadEndHasDegreeOne) {
  // A corridor 6 m wide closed at y = 0.
  std::vector<Segment> w;
  w.push_back({{-3, 30}, {-3, 0}});
  w.push_back({{-3, 0}, {3, 0}});
  w.push_back({{3, 0}, {3, 30}});
  const LocalMap2d map = mapOf(w, {{0, 12}, {0, 8}, {0.2, 4}, {0, 3}});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(0, 3));
  ASSERT_TRUE(n.found);
  EXPECT_EQ(n.degree, 1);
  EXPECT_NEAR(n.position.x(), 0.0, 0.1);
}

TEST(NodeDetection, CoverageCountsOnlyTheSectorsThatWereSeen) {
  std::vector<Eigen::Vector2d> half;
  for (int k = 0; k < 180; ++k) {
    const double a = -0.5 * std::numbers::pi + k * std::numbers::pi / 180.0;  // the front half only
    half.emplace_back(5.0 * std::cos(a), 5.0 * std::sin(a));
  }
  EXPECT_NEAR(angularCoverage(half, Eigen::Vector2d::Zero(), 15.0, 72), 0.5, 1.0 / 72 + 1e-9);
  EXPECT_EQ(angularCoverage(half, Eigen::Vector2d(100, 0), 15.0, 72), 0.0);
}

TEST(NodeDetection, PhantomPointsInFreeSpaceMakeNoNode) {
  // The T map plus isolated returns in the open corridor (dust, mixed pixels): the beams
  // of other scans cross those cells, so they are no obstacle and the node does not move.
  std::vector<Segment> w;
  w.push_back({{-30, 0}, {30, 0}});
  rect(w, -25, 6, -3, 30);
  rect(w, 3, 6, 25, 30);
  LocalMap2d map = mapOf(w, {{-9, 3}, {-5, 3}, {-1, 3}, {0, 3.5}, {2, 3}, {0, 8}});
  map.scans[2].points.push_back({-6.0, 2.0});
  map.scans[3].points.push_back({5.0, 4.5});
  const NodeDetection n = detectNode(map, Eigen::Vector2d(0, 3));
  EXPECT_EQ(n.degree, 3);
  EXPECT_LT((n.position - Eigen::Vector2d(0, 3.75)).norm(), 0.1);
}

}  // namespace
}  // namespace mineloop::robot
