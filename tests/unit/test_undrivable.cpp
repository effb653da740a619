// A leg the vehicle cannot drive: the corner of the 6 x 6 bruceton mine of seed
// 5648833738443918379 (a crib on the outer rib and a rubble pile against it), driven with the
// tighter pursuit after repeated back-offs, and without it recorded, backed out of and gone
// round; the detour over the open corridors; the follower driving a path backwards.
#include <gtest/gtest.h>

#include "apps/commands.hpp"
#include "apps/survey_files.hpp"
#include "robot/controller.hpp"
#include "robot/route.hpp"
#include "robot/survey.hpp"

namespace mineloop::robot {
namespace {

constexpr std::size_t kCornerLeg = 154;  // corridor 1 from junction 0 to junction 5

/// The 6 x 6 bruceton mine of that seed surveyed from the corner leg on, `legs` legs, with
/// the controller's tighter pursuit after `tight_after` back-offs.
SurveyResult cornerSurvey(int legs, int tight_after) {
  const app::Scenario sc = app::loadScenarioFile(
      MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml",
      {"mine.rows=6", "mine.cols=6", "robot.octomap_resolution=0"}, 5648833738443918379ull);
  const worldgen::Mine mine = app::generateForScenario(sc);
  SurveySettings s = app::surveySettings(sc);
  s.first_leg = static_cast<int>(kCornerLeg);
  s.max_legs = legs;
  s.controller.tight_after = tight_after;
  return runSurvey(mine, s, sc.seed);
}

TEST(Undrivable, TheCornerBesideTheCribIsDrivenWithTheTighterPursuit) {
  const int tight_after = ControllerSettings{}.tight_after;
  const SurveyResult r = cornerSurvey(1, tight_after);
  ASSERT_EQ(r.route.legs[kCornerLeg].corridor, 1);
  ASSERT_EQ(r.route.legs[kCornerLeg].to_junction, 5);
  EXPECT_TRUE(r.undrivable_legs.empty());
  ASSERT_EQ(r.observations.size(), 1u);
  EXPECT_EQ(r.observations[0].truth.junction, 5);
  // The first tries cut the corner into the pile; the tighter pursuit came after them.
  EXPECT_GE(r.recoveries, tight_after);
}

TEST(Undrivable, ALegTheVehicleCannotDriveIsRecordedBackedOutOfAndGoneRound) {
  const SurveyResult r = cornerSurvey(2, 1000);  // the pursuit that kept cutting the corner
  ASSERT_EQ(r.undrivable_legs.size(), 1u);
  const UndrivableLeg& u = r.undrivable_legs[0];
  EXPECT_EQ(u.leg, static_cast<int>(kCornerLeg));
  EXPECT_EQ(u.corridor, 1);
  EXPECT_EQ(u.from_junction, 0);
  EXPECT_EQ(u.to_junction, 5);
  EXPECT_TRUE(u.attempted);
  EXPECT_EQ(u.outcome, "backed out");
  EXPECT_GT(u.recoveries, 10);
  EXPECT_LT((u.position - Vec2(3.5, 3.5)).norm(), 3.0);  // at the corner
  // Its observation is missing; the next leg's is made after the detour round corridor 1.
  const Leg& next = r.route.legs[kCornerLeg + 1];
  ASSERT_EQ(r.observations.size(), 1u);
  EXPECT_EQ(r.observations[0].id, 0);
  EXPECT_EQ(r.observations[0].truth.junction, next.to_junction);
  EXPECT_EQ(r.observations[0].truth.corridor, next.corridor);
  EXPECT_GT(r.detour_length, 10.0);
  // Driven all the way, never moved: no jump of the true track between two 10 Hz samples.
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    const Eigen::Vector3d d = r.trajectory[k].T_world_vehicle.translation() -
                              r.trajectory[k - 1].T_world_vehicle.translation();
    ASSERT_LT(d.head<2>().norm(), 0.3) << "t = " << r.trajectory[k].t;
  }
}

TEST(Route, DetourLeavesOutTheClosedCorridors) {
  const worldgen::Mine mine = app::generateForScenario(
      app::loadScenarioFile(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml", {}, std::nullopt));
  const worldgen::Corridor& c = mine.topology.corridors.front();
  const auto direct = detour(mine.topology, c.from, c.to, {});
  ASSERT_TRUE(direct.has_value());
  ASSERT_EQ(direct->size(), 1u);
  EXPECT_EQ(direct->front().corridor, c.id);
  const auto round = detour(mine.topology, c.from, c.to, {c.id});
  ASSERT_TRUE(round.has_value());
  ASSERT_GE(round->size(), 2u);
  int at = c.from;
  for (const Leg& leg : *round) {
    EXPECT_NE(leg.corridor, c.id);
    EXPECT_EQ(leg.from_junction, at);
    at = leg.to_junction;
  }
  EXPECT_EQ(at, c.to);
  EXPECT_TRUE(detour(mine.topology, c.from, c.from, {})->empty());
  std::set<int> all;
  for (const worldgen::Corridor& k : mine.topology.corridors) all.insert(k.id);
  EXPECT_FALSE(detour(mine.topology, c.from, c.to, all).has_value());
}

TEST(PathFollower, ReversingDrivesBackwardsAndSteersTheWayBackingNeeds) {
  // The vehicle at the origin facing +x, the path behind it bending to the left (+y).
  PathFollower f({{0.0, 0.0}, {-3.0, 0.0}, {-8.0, 2.0}}, ControllerSettings{}, true);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-1.5, 0.0, 0.0);
  const ControlCommand cmd = f.update(T, -0.5, 0.7, 0.02);
  EXPECT_LT(cmd.throttle, 0.0);
  // Backing with the wheels turned left takes the vehicle to its left (+y), the way the
  // path bends.
  EXPECT_GT(cmd.steer, 0.0);
  EXPECT_GT(f.progress(), 1.0);
}

}  // namespace
}  // namespace mineloop::robot
