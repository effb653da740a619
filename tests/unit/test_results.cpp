#include <gtest/gtest.h>

#include <random>

#include "results/curves.hpp"
#include "results/pairs.hpp"
#include "results/regression.hpp"

namespace {

using mineloop::results::rankingCurves;

/// P(score of a match > score of a non-match), ties one half: the brute-force ROC area.
double mannWhitney(const std::vector<double>& s, const std::vector<bool>& l) {
  double wins = 0.0, total = 0.0;
  for (std::size_t a = 0; a < s.size(); ++a)
    for (std::size_t b = 0; b < s.size(); ++b)
      if (l[a] && !l[b]) {
        total += 1.0;
        wins += s[a] > s[b] ? 1.0 : (s[a] == s[b] ? 0.5 : 0.0);
      }
  return wins / total;
}

/// Average precision without ties: the mean over matches of the precision at their rank.
double averagePrecision(const std::vector<double>& s, const std::vector<bool>& l) {
  double sum = 0.0;
  int positives = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (!l[a]) continue;
    ++positives;
    int above = 0, above_pos = 0;
    for (std::size_t b = 0; b < s.size(); ++b)
      if (s[b] >= s[a]) ++above, above_pos += l[b] ? 1 : 0;
    sum += static_cast<double>(above_pos) / above;
  }
  return sum / positives;
}

TEST(Curves, RocAreaIsTheMannWhitneyStatisticWithTies) {
  std::mt19937 gen(7);
  std::uniform_int_distribution<int> level(0, 9);  // few levels: many ties
  std::bernoulli_distribution match(0.3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> s;
    std::vector<bool> l;
    for (int k = 0; k < 60; ++k) {
      l.push_back(match(gen));
      s.push_back(level(gen) + (l.back() ? 2 : 0));
    }
    const auto c = rankingCurves(s, l);
    EXPECT_NEAR(c.roc_auc, mannWhitney(s, l), 1e-12);
    EXPECT_EQ(c.roc.front().x, 0.0);
    EXPECT_EQ(c.roc.back().x, 1.0);
    EXPECT_EQ(c.roc.back().y, 1.0);
  }
}

TEST(Curves, PrAreaIsTheAveragePrecisionWithoutTies) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::bernoulli_distribution match(0.2);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> s;
    std::vector<bool> l;
    for (int k = 0; k < 80; ++k) {
      l.push_back(match(gen));
      s.push_back(u(gen) + (l.back() ? 0.3 : 0.0));
    }
    const auto c = rankingCurves(s, l);
    EXPECT_NEAR(c.pr_auc, averagePrecision(s, l), 1e-12);
    EXPECT_EQ(c.pr.size(), s.size());
    EXPECT_EQ(c.pr.back().x, 1.0);
  }
}

TEST(Curves, PerfectAndReversedRankings) {
  const std::vector<double> s{0.9, 0.8, 0.7, 0.2, 0.1};
  const auto good = rankingCurves(s, {true, true, false, false, false});
  EXPECT_DOUBLE_EQ(good.roc_auc, 1.0);
  EXPECT_DOUBLE_EQ(good.pr_auc, 1.0);
  const auto bad = rankingCurves(s, {false, false, false, true, true});
  EXPECT_DOUBLE_EQ(bad.roc_auc, 0.0);
  EXPECT_NEAR(bad.pr_auc, 0.5 * (1.0 / 4.0) + 0.5 * (2.0 / 5.0), 1e-12);
  const auto none = rankingCurves(s, std::vector<bool>(5, false));
  EXPECT_TRUE(none.roc.empty());
  EXPECT_EQ(none.roc_auc, 0.0);
  EXPECT_THROW(rankingCurves(s, {true}), std::invalid_argument);
}

TEST(Pairs, PicksTheCorrectMatchTheHardestFalsePositiveAndTheNearMiss) {
  using mineloop::matcher::PairResult;
  using mineloop::matcher::Stage;
  const auto pair = [](Stage stage, double p) {
    PairResult r;
    r.stage = stage;
    r.probability = p;
    return r;
  };
  const std::vector<PairResult> pairs{
      pair(Stage::kAccepted, 0.7),     // 0 match
      pair(Stage::kAccepted, 0.95),    // 1 match: the correct match
      pair(Stage::kClassifier, 0.04),  // 2 match: the near miss
      pair(Stage::kMse2d, 0.0),        // 3 match, rejected before the classifier
      pair(Stage::kAccepted, 0.6),     // 4 non-match: the hardest false positive
      pair(Stage::kClassifier, 0.01),  // 5 non-match
      pair(Stage::kRadius, 0.0),       // 6 non-match
  };
  const std::vector<bool> truth{true, true, true, true, false, false, false};
  const auto picks = mineloop::results::pickPairs(pairs, truth);
  EXPECT_EQ(picks.correct_match, 1);
  EXPECT_EQ(picks.near_miss, 2);
  EXPECT_EQ(picks.hardest_false_positive, 4);
  EXPECT_EQ(mineloop::results::rankingScore(pairs[3]), -1.0);
  EXPECT_EQ(mineloop::results::rankingScore(pairs[2]), 0.04);
  const auto none = mineloop::results::pickPairs({pairs[3], pairs[6]}, {true, false});
  EXPECT_EQ(none.correct_match, -1);
  EXPECT_EQ(none.near_miss, -1);
  EXPECT_EQ(none.hardest_false_positive, -1);
}

}  // namespace

namespace {

using mineloop::results::compareRuns;
using mineloop::results::RunRecord;

RunRecord record(int fp_classifier, int correct_classifier) {
  RunRecord r;
  r.observations = 26;
  r.correct_pairs = 60;
  r.degree_accuracy = 0.96;
  r.protocols["held_out"] = {
      {"original", 590, 60}, {"mse2d", 252, 56}, {"classifier", fp_classifier, correct_classifier}};
  return r;
}

TEST(Regression, TheReferenceItselfPasses) {
  const auto report = compareRuns(record(45, 54), record(45, 54));
  EXPECT_TRUE(report.passed) << report.table();
  EXPECT_EQ(report.lines.size(), 3u + 3u * 2u);
}

TEST(Regression, FailsWhenRecallDropsOrFalsePositivesRiseBeyondTheTolerance) {
  const RunRecord ref = record(45, 54);
  // One correct pair of 60 lost: a recall drop of 0.017, inside 0.02.
  EXPECT_TRUE(compareRuns(ref, record(45, 53)).passed);
  // Two lost: 0.033.
  const auto lost = compareRuns(ref, record(45, 52));
  EXPECT_FALSE(lost.passed);
  EXPECT_NE(lost.table().find("| held_out classifier correct | 54 (0.900) | 52 (0.867) |"),
            std::string::npos)
      << lost.table();
  // 45 incorrect allow max(2, ceil(4.5)) = 5 more.
  EXPECT_TRUE(compareRuns(ref, record(50, 54)).passed);
  EXPECT_FALSE(compareRuns(ref, record(51, 54)).passed);
  // Fewer false positives and more recall are not regressions.
  EXPECT_TRUE(compareRuns(ref, record(10, 60)).passed);
}

TEST(Regression, DifferentCountsAndMissingProtocolsFail) {
  const RunRecord ref = record(45, 54);
  RunRecord other = ref;
  other.observations = 25;
  EXPECT_FALSE(compareRuns(ref, other).passed);
  RunRecord none = ref;
  none.protocols.clear();
  EXPECT_FALSE(compareRuns(ref, none).passed);
  RunRecord worse = ref;
  worse.degree_accuracy = 0.9;
  EXPECT_FALSE(compareRuns(ref, worse).passed);
}

TEST(Regression, TheMapperMustKeepTheTrueMapOnTopAndItsMergesWithinTheTolerance) {
  RunRecord ref = record(45, 54);
  ref.maps["paper"] = {true, 1, 3, 10};
  EXPECT_TRUE(compareRuns(ref, ref).passed);
  RunRecord cur = ref;
  cur.maps["paper"] = {true, 3, 5, 8};  // +2, +2, -2: inside
  EXPECT_TRUE(compareRuns(ref, cur).passed) << compareRuns(ref, cur).table();
  cur.maps["paper"] = {false, 1, 3, 10};
  EXPECT_FALSE(compareRuns(ref, cur).passed);
  cur.maps["paper"] = {true, 4, 3, 10};
  EXPECT_FALSE(compareRuns(ref, cur).passed);
  cur.maps["paper"] = {true, 1, 3, 7};
  EXPECT_FALSE(compareRuns(ref, cur).passed);
  cur.maps.clear();
  EXPECT_FALSE(compareRuns(ref, cur).passed);  // the reference had a mapper, the run none
  // A reference whose true map was not on top does not ask for it.
  ref.maps["paper"].truth_on_top = false;
  cur.maps["paper"] = {true, 0, 0, 12};
  EXPECT_TRUE(compareRuns(ref, cur).passed);
}

}  // namespace
