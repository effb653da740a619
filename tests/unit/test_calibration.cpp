// A matcher's calibration (matcher/calibration.hpp): Platt scaling, the log likelihood
// ratios of stopped and scored pairs computed by hand, and the calibration's JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/error.hpp"
#include "common/rng.hpp"
#include "matcher/calibration.hpp"
#include "matcher/matcher.hpp"

namespace mineloop::matcher {
namespace {

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}
double logOdds(double p) {
  return std::log(p / (1.0 - p));
}

TEST(Calibration, FitPlattRecoversAKnownLogistic) {
  const double a0 = 1.5, b0 = -0.5;
  const int n = 20000;
  Rng rng(7, "test.calibration.platt");
  std::vector<std::pair<double, bool>> scored;
  for (int i = 0; i < n; ++i) {
    const double s = rng.uniform(-4.0, 4.0);
    scored.push_back({s, rng.uniform() < sigmoid(a0 * s + b0)});
  }
  const auto [a, b] = fitPlatt(scored);
  // Tolerance: 5 standard errors of the maximum likelihood estimate, from the inverse Fisher
  // information at the true parameters. Platt's targets move the optimum by O(1/N), far less.
  double i_aa = 0.0, i_ab = 0.0, i_bb = 0.0;
  for (const auto& [s, label] : scored) {
    const double p = sigmoid(a0 * s + b0), w = p * (1.0 - p);
    i_aa += w * s * s;
    i_ab += w * s;
    i_bb += w;
  }
  const double det = i_aa * i_bb - i_ab * i_ab;
  EXPECT_NEAR(a, a0, 5.0 * std::sqrt(i_bb / det));
  EXPECT_NEAR(b, b0, 5.0 * std::sqrt(i_aa / det));
  // And it is the optimum of Platt's objective: the gradient with his targets vanishes.
  double n_pos = 0.0;
  for (const auto& [s, label] : scored) n_pos += label;
  const double t_pos = (n_pos + 1.0) / (n_pos + 2.0), t_neg = 1.0 / (n - n_pos + 2.0);
  double g_a = 0.0, g_b = 0.0;
  for (const auto& [s, label] : scored) {
    const double r = sigmoid(a * s + b) - (label ? t_pos : t_neg);
    g_a += r * s;
    g_b += r;
  }
  EXPECT_NEAR(g_a / n, 0.0, 1e-9);
  EXPECT_NEAR(g_b / n, 0.0, 1e-9);
}

TEST(Calibration, FitPlattWithOneClassGivesTheSmoothedBaseRate) {
  const std::vector<std::pair<double, bool>> positives = {{0.1, true}, {0.7, true}, {0.3, true}};
  const auto [a, b] = fitPlatt(positives);
  EXPECT_EQ(a, 0.0);
  EXPECT_NEAR(b, logOdds(3.5 / 4.0), 1e-12);
}

/// Degree 3: stages 1 and 2 stop pairs, stage 3 scores them with a posterior; degree 4: the
/// same stages with a Platt-scaled score.
Calibration handMade() {
  Calibration c;
  c.first_compared = 1;
  c.scored_from = 3;
  DegreeCalibration d3;
  d3.stopped = {{10.0, 40.0}, {5.0, 20.0}};
  d3.scored = {30.0, 15.0};
  d3.base_rate = 0.4;
  c.degrees[3] = d3;
  DegreeCalibration d4 = d3;
  d4.platt = true;
  d4.a = 2.0;
  d4.b = -1.0;
  d4.base_rate = 0.25;
  c.degrees[4] = d4;
  return c;
}

PairScore pair(int stage, double score = 0.0) {
  PairScore p;
  p.i = 2;
  p.j = 1;
  p.stage = stage;
  p.score = score;
  return p;
}

// Totals of degree 3: 45 correct, 75 incorrect, in 3 categories (two stages and "scored");
// Jeffreys smoothing adds one half to each category, 1.5 to each total.

TEST(Calibration, AStoppedPairIsItsStagesSmoothedCountRatio) {
  const Calibration c = handMade();
  const double want = std::log((5.0 + 0.5) / (45.0 + 1.5)) - std::log((20.0 + 0.5) / (75.0 + 1.5));
  EXPECT_NEAR(logLikelihoodRatio(c, pair(2), 3), want, 1e-12);
  const double first = std::log(10.5 / 46.5) - std::log(40.5 / 76.5);
  EXPECT_NEAR(logLikelihoodRatio(c, pair(1), 3), first, 1e-12);
}

TEST(Calibration, AScoredPairIsPosteriorOddsOverBaseOddsTimesReached) {
  const Calibration c = handMade();
  const double reached = std::log(30.5 / 46.5) - std::log(15.5 / 76.5);
  EXPECT_NEAR(logLikelihoodRatio(c, pair(3, 0.8), 3), logOdds(0.8) - logOdds(0.4) + reached, 1e-12);
  // Platt: the posterior's log odds are a s + b.
  EXPECT_NEAR(logLikelihoodRatio(c, pair(3, 0.6), 4), (2.0 * 0.6 - 1.0) - logOdds(0.25) + reached,
              1e-12);
}

TEST(Calibration, BeforeFirstComparedIsMinusInfinityAndUnknownDegreesHaveNoSay) {
  Calibration c = handMade();
  EXPECT_EQ(logLikelihoodRatio(c, pair(0, 0.9), 3), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(logLikelihoodRatio(c, pair(3, 0.9), 5), 0.0);  // no entry 5, no entry 0
  c.degrees[0] = c.degrees.at(3);                          // entry 0: any degree
  EXPECT_EQ(logLikelihoodRatio(c, pair(3, 0.9), 5), logLikelihoodRatio(c, pair(3, 0.9), 3));
}

TEST(Calibration, JsonRoundTrip) {
  const Calibration c = handMade();
  // Through text, as a model file holds it.
  const Calibration back =
      calibrationFromJson(nlohmann::json::parse(calibrationJson(c).dump()), "model.json");
  EXPECT_EQ(back.first_compared, c.first_compared);
  EXPECT_EQ(back.scored_from, c.scored_from);
  ASSERT_EQ(back.degrees.size(), c.degrees.size());
  for (const auto& [degree, d] : c.degrees) {
    const DegreeCalibration& e = back.degrees.at(degree);
    ASSERT_EQ(e.stopped.size(), d.stopped.size());
    for (std::size_t k = 0; k < d.stopped.size(); ++k) {
      EXPECT_EQ(e.stopped[k].correct, d.stopped[k].correct);
      EXPECT_EQ(e.stopped[k].incorrect, d.stopped[k].incorrect);
    }
    EXPECT_EQ(e.scored.correct, d.scored.correct);
    EXPECT_EQ(e.scored.incorrect, d.scored.incorrect);
    EXPECT_EQ(e.base_rate, d.base_rate);
    EXPECT_EQ(e.platt, d.platt);
    EXPECT_EQ(e.a, d.a);
    EXPECT_EQ(e.b, d.b);
  }
}

TEST(Calibration, JsonWithAMissingFieldIsAnInputError) {
  const nlohmann::json good = calibrationJson(handMade());
  for (const char* key : {"first_compared", "scored_from", "degrees"}) {
    nlohmann::json j = good;
    j.erase(key);
    try {
      calibrationFromJson(j, "model.json");
      ADD_FAILURE() << key;
    } catch (const InputError& e) {  // naming the file and the field
      EXPECT_NE(std::string(e.what()).find("model.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  for (const char* key : {"stopped", "scored", "base_rate"}) {
    nlohmann::json j = good;
    j["degrees"]["3"].erase(key);
    EXPECT_THROW(calibrationFromJson(j, "model.json"), InputError) << key;
  }
}

}  // namespace
}  // namespace mineloop::matcher
