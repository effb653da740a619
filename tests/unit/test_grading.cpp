// Grading of any matcher's pairs (results/grading, results/pair_files) against brute-force
// oracles, and the shared operating-point rule of the baselines.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/error.hpp"
#include "matcher/threshold_matcher.hpp"
#include "results/grading.hpp"
#include "results/pair_files.hpp"

namespace {

using mineloop::matcher::PairScore;
using namespace mineloop::results;

/// n observations, ids 10, 11, ...; junction of observation k: k % junctions.
PairTruth truthOf(int n, int junctions) {
  PairTruth t;
  for (int k = 0; k < n; ++k) t.ids.push_back(10 + k);
  t.correct.assign(n, std::vector<char>(n, 0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) t.correct[i][j] = i != j && i % junctions == j % junctions;
  t.degree.assign(n, 3);
  for (int k = 0; k < n; k += 2) t.degree[k] = 4;
  return t;
}

/// Every ordered pair, i major, scores drawn from a few levels (many ties).
std::vector<PairScore> randomPairs(const PairTruth& t, std::mt19937& rng) {
  std::vector<PairScore> pairs;
  std::uniform_int_distribution<int> level(0, 6), stage(0, 3);
  const int n = static_cast<int>(t.ids.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      PairScore p;
      p.i = t.ids[i];
      p.j = t.ids[j];
      p.score = level(rng) / 6.0 + (t.correct[i][j] ? 0.1 : 0.0);
      p.stage = stage(rng);
      p.accepted = p.stage == 3;
      pairs.push_back(p);
    }
  return pairs;
}

TEST(Grading, FiguresMatchBruteForceOracles) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const PairTruth t = truthOf(9, 3);
    const std::vector<PairScore> pairs = randomPairs(t, rng);
    const Grade g = gradePairs(pairs, {"a", "b", "c"}, t);
    // Every threshold among the scores: precision, recall, F1 by counting.
    double max_f1 = 0.0, r100p = 0.0, p100r = 0.0, best_p100r_t = -1e9;
    int positives = 0;
    for (const PairScore& p : pairs) positives += t.correct[p.i - 10][p.j - 10];
    for (const PairScore& cut : pairs) {
      int tp = 0, fp = 0;
      for (const PairScore& p : pairs)
        if (p.score >= cut.score) (t.correct[p.i - 10][p.j - 10] ? tp : fp)++;
      const double prec = static_cast<double>(tp) / (tp + fp), rec = static_cast<double>(tp) / positives;
      max_f1 = std::max(max_f1, 2 * prec * rec / (prec + rec));
      if (fp == 0) r100p = std::max(r100p, rec);
      if (tp == positives && cut.score > best_p100r_t) best_p100r_t = cut.score, p100r = prec;
    }
    EXPECT_NEAR(g.max_f1, max_f1, 1e-12);
    EXPECT_NEAR(g.recall_at_full_precision, r100p, 1e-12);
    EXPECT_NEAR(g.precision_at_full_recall, p100r, 1e-12);
    // Recall@1, ties counting as a hit only when every tied candidate is a match.
    int hits = 0, queries = 0;
    for (int i = 0; i < 9; ++i) {
      double top = -1e9;
      bool any = false;
      for (const PairScore& p : pairs)
        if (p.i == 10 + i) top = std::max(top, p.score), any = any || t.correct[i][p.j - 10];
      if (!any) continue;
      ++queries;
      bool hit = true;
      for (const PairScore& p : pairs)
        if (p.i == 10 + i && p.score == top && !t.correct[i][p.j - 10]) hit = false;
      hits += hit;
    }
    EXPECT_EQ(g.queries, queries);
    EXPECT_NEAR(g.recall_at_1, static_cast<double>(hits) / queries, 1e-12);
    // The funnel: a pair stopped at stage s remains after rows 0..s.
    ASSERT_EQ(g.funnel.size(), 4u);
    for (int r = 0; r < 4; ++r) {
      int correct = 0, incorrect = 0;
      for (const PairScore& p : pairs)
        if (p.stage >= r) (t.correct[p.i - 10][p.j - 10] ? correct : incorrect)++;
      EXPECT_EQ(g.funnel[r].correct, correct);
      EXPECT_EQ(g.funnel[r].incorrect, incorrect);
    }
    EXPECT_EQ(g.operating_point.tp + g.operating_point.fn, positives);
    EXPECT_EQ(g.funnel.back().correct, g.operating_point.tp);
    EXPECT_EQ(g.funnel.back().incorrect, g.operating_point.fp);
  }
}

TEST(Grading, TransformErrorAgainstTheTruePoses) {
  PairTruth t = truthOf(4, 2);
  for (int k = 0; k < 4; ++k)
    t.T_world_node.push_back(Eigen::Translation3d(k, 2.0 * k, 0.1 * k) *
                             Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitZ()));
  std::vector<PairScore> pairs;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      if (i == j) continue;
      PairScore p{10 + i, 10 + j, t.correct[i][j] ? 1.0 : 0.0, t.correct[i][j] != 0, 1, {}, {}};
      // The truth, with the source moved 0.5 m along its x and turned 2 deg about its z.
      p.T_target_source = trueTransform(t, i, j) * Eigen::Translation3d(0.5, 0, 0) *
                          Eigen::AngleAxisd(2.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ());
      pairs.push_back(p);
    }
  const Grade g = gradePairs(pairs, {"x"}, t);
  ASSERT_TRUE(g.transform);
  EXPECT_EQ(g.transform->pairs, 4);  // (0,2), (2,0), (1,3), (3,1)
  EXPECT_NEAR(g.transform->rotation_median_deg, 2.0, 1e-9);
  EXPECT_NEAR(g.transform->translation_median_m, 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(g.recall_at_1, 1.0);
  EXPECT_DOUBLE_EQ(g.curves.roc_auc, 1.0);
}

TEST(PairFiles, ScoresCsvRoundTripsExactly) {
  std::mt19937 rng(3);
  const PairTruth t = truthOf(6, 2);
  std::vector<PairScore> pairs = randomPairs(t, rng);
  std::uniform_real_distribution<double> u(-1, 1);
  for (PairScore& p : pairs) {
    p.score = u(rng) / 3.0;  // not representable in few digits
    p.stage = p.accepted ? 1 : 0;
    if (p.accepted) p.T_target_source = Eigen::Translation3d(u(rng), u(rng), u(rng)) *
                                        Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ());
  }
  pairs.front().score = -INFINITY;
  const ScoresFile f = parseScoresCsv(scoresCsv(pairs, true), "s.csv", t.ids);
  ASSERT_EQ(f.pairs.size(), pairs.size());
  EXPECT_TRUE(f.has_accepted && f.has_transform);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(f.pairs[k].score, pairs[k].score);  // bit for bit
    EXPECT_EQ(f.pairs[k].accepted, pairs[k].accepted);
    ASSERT_EQ(f.pairs[k].T_target_source.has_value(), pairs[k].T_target_source.has_value());
    if (pairs[k].T_target_source) {
      EXPECT_TRUE(f.pairs[k].T_target_source->isApprox(*pairs[k].T_target_source, 1e-12));
    }
  }
  const Grade a = gradePairs(pairs, {"accepted"}, t), b = gradePairs(f.pairs, {"accepted"}, t);
  EXPECT_EQ(a.curves.pr_auc, b.curves.pr_auc);
  EXPECT_EQ(a.recall_at_1, b.recall_at_1);
}

void expectError(const std::string& text, const std::string& what) {
  const PairTruth t = truthOf(3, 3);
  try {
    parseScoresCsv(text, "s.csv", t.ids);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const mineloop::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(PairFiles, BadScoresAreRefusedWithTheLineNamed) {
  const std::string all = "10,11,0.5\n10,12,0.1\n11,10,0.2\n11,12,0.3\n12,10,0.4\n";
  EXPECT_NO_THROW(parseScoresCsv("i,j,score\n" + all + "12,11,-inf\n", "s.csv", truthOf(3, 3).ids));
  expectError("i,j,score\n" + all, "no score for the pair 12,11");
  expectError("i,j,score\n" + all + "12,11,0.2\n10,11,0.9\n", "line 8: pair 10,11 given again");
  expectError("i,j,score\n" + all + "12,19,0.2\n", "line 7: unknown observation id 19");
  expectError("i,j,score\n" + all + "12,11,abc\n", "line 7: \"abc\" is not a number");
  expectError("i,j,score\n" + all + "12,11,nan\n", "line 7");
  expectError("i,j,score,accepted\n10,11,0.5,2\n", "line 2: accepted is \"2\"");
  expectError("i,j,scor\n", "line 1: unknown column \"scor\"");
  expectError("i,j\n", "line 1: no column \"score\"");
  expectError("i,j,score,x,y\n", "all six transform columns");
  expectError("i,j,score\n10,11\n", "line 2: 2 fields, not 3");
  expectError("", "empty");
}

TEST(ThresholdMatcher, MaxF1ThresholdIsTheBestCutOfEveryCandidate) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 9);
  std::bernoulli_distribution coin(0.3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::pair<double, bool>> s;
    for (int k = 0; k < 30; ++k) s.emplace_back(level(rng) / 10.0, coin(rng));
    const double t = mineloop::matcher::maxF1Threshold(s);
    double best = -1.0, best_t = INFINITY;
    int positives = 0;
    for (const auto& x : s) positives += x.second;
    for (const auto& c : s) {
      int tp = 0, fp = 0;
      for (const auto& x : s)
        if (x.first >= c.first) (x.second ? tp : fp)++;
      const double f1 = tp == 0 ? 0.0 : 2.0 * tp / (2.0 * tp + fp + positives - tp);
      if (tp > 0 && (f1 > best || (f1 == best && c.first < best_t))) best = f1, best_t = c.first;
    }
    EXPECT_EQ(t, best_t);
  }
  EXPECT_TRUE(std::isinf(mineloop::matcher::maxF1Threshold({{0.5, false}, {0.2, false}})));
}

}  // namespace
