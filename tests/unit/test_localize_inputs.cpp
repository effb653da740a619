// What `localize` reads beside the data set: trajectory.csv's odometry and pairs.csv's stages;
// bad input is an InputError naming the file and the line.
#include <gtest/gtest.h>

#include "apps/localization.hpp"
#include "common/error.hpp"

namespace mineloop::app {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LocalizeInputs, OdometryColumnsAreFoundByName) {
  const std::string csv =
      "t,x,y,odom_yaw,odom_y,odom_x\n0.0,9,9,0.1,2.0,1.0\n0.5,9,9,0.2,2.5,1.5\n";
  const std::vector<mapper::OdometrySample> o = parseOdometryCsv(csv, "traj.csv");
  ASSERT_EQ(o.size(), 2u);
  EXPECT_DOUBLE_EQ(o[1].t, 0.5);
  EXPECT_DOUBLE_EQ(o[1].pose.x(), 1.5);  // odom_x, not the true x beside it
  EXPECT_DOUBLE_EQ(o[1].pose.y(), 2.5);
  EXPECT_DOUBLE_EQ(o[1].pose.z(), 0.2);
}

TEST(LocalizeInputs, BadOdometryNamesFileAndLine) {
  EXPECT_NE(errorOf([] {
              parseOdometryCsv("t,odom_x,odom_y\n", "traj.csv");
            }).find("traj.csv: line 1: no column \"odom_yaw\""),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              parseOdometryCsv("t,odom_x,odom_y,odom_yaw\n0,1,2,x\n", "traj.csv");
            }).find("traj.csv: line 2"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              parseOdometryCsv("t,odom_x,odom_y,odom_yaw\n1,0,0,0\n0,0,0,0\n", "t.csv");
            }).find("t.csv: line 3: time goes backwards"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              parseOdometryCsv("t,odom_x,odom_y,odom_yaw\n1,0,0\n", "t.csv");
            }).find("t.csv: line 2: 3 fields"),
            std::string::npos);
}

TEST(LocalizeInputs, StagesAreReadByName) {
  const std::vector<std::string> stages = {"degree", "threshold"};
  std::vector<matcher::PairScore> pairs(2);
  pairs[0].i = 0, pairs[0].j = 1, pairs[1].i = 1, pairs[1].j = 0;
  readPairStages("i,j,truth,stage,x\n1,0,,accepted,3\n0,1,0,degree,4\n", "pairs.csv", stages,
                 pairs);
  EXPECT_EQ(pairs[0].stage, 0);
  EXPECT_EQ(pairs[1].stage, 2);  // past the last stage
  EXPECT_NE(errorOf([&] {
              readPairStages("i,j,stage\n0,1,radius\n1,0,degree\n", "p.csv", stages, pairs);
            }).find("p.csv: line 2: unknown stage \"radius\""),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              readPairStages("i,j,stage\n0,1,degree\n", "p.csv", stages, pairs);
            }).find("p.csv: no row for the pair 1,0"),
            std::string::npos);
}

}  // namespace
}  // namespace mineloop::app
