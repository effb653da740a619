// The mapper graded against the true map (results/map_grading, localization_files): ranks,
// posteriors, loop-closure delays and merges on hand-built arrivals whose answer is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mapper/mapper.hpp"
#include "results/localization_files.hpp"
#include "results/map_grading.hpp"

namespace mineloop::results {
namespace {

using mapper::Arrival;

/// Degree-3 arrivals with no corridor known (previous_exit -1): only the prior and the
/// matcher speak (headings off in the settings below).
std::vector<Arrival> arrivals(int n) {
  std::vector<Arrival> out;
  for (int t = 0; t < n; ++t) {
    Arrival a;
    a.id = 100 + t;  // ids are not indices
    a.degree = 3;
    a.headings = {-2.0, 0.0, 2.0};
    a.entry = 0;
    out.push_back(a);
  }
  return out;
}

mapper::MapperSettings settings(int k) {
  mapper::MapperSettings s = mapper::defaultMapperSettings();
  s.sensing.hidden_exit_rate = 0.0;  // exact sensing
  s.sensing.phantom_exit_rate = 0.0;
  s.loop_sigma_rel = 0.0;       // no geometry term
  s.corridor_error_rate = 0.0;  // a contradiction rules a map out
  s.max_hypotheses = k;
  s.prune_ratio = 0.0;
  s.heading_sigma = 0.0;
  s.max_log_lr = 30.0;
  return s;
}

/// +30 for the same junction, -30 otherwise, except the pairs in `lies` (flipped).
mapper::PairEvidence evidence(const std::vector<Arrival>& as, const std::vector<int>& junction,
                              const std::vector<std::pair<int, int>>& lies = {}) {
  mapper::PairEvidence e;
  e.setMaxLogLr(30.0);
  for (std::size_t t = 0; t < as.size(); ++t)
    for (std::size_t s = 0; s < t; ++s) {
      bool same = junction[t] == junction[s];
      for (const auto& [a, b] : lies)
        same ^= (a == static_cast<int>(t) && b == static_cast<int>(s));
      e.set(as[t].id, as[s].id, same ? 30.0 : -30.0);
    }
  return e;
}

TEST(MapGrading, APerfectMatcherSettlesEveryClosureAtOnce) {
  const std::vector<int> junction = {0, 1, 0, 1, 2, 0};
  const std::vector<Arrival> as = arrivals(6);
  const mapper::PairEvidence e = evidence(as, junction);
  mapper::Mapper m(settings(50), e);
  const LocalizationGrade g = localizeAndGrade(m, as, junction);
  ASSERT_EQ(g.rows.size(), 6u);
  for (const LocalizationRow& r : g.rows) {
    EXPECT_EQ(r.truth_rank, 1) << r.arrival;
    EXPECT_GT(r.truth_posterior, 1.0 - 1e-9) << r.arrival;
    EXPECT_TRUE(r.top_right) << r.arrival;
  }
  EXPECT_EQ(g.rows[2].true_place, 100);  // arrival 2 is junction 0, first seen as id 100
  EXPECT_EQ(g.rows[5].final_place, 100);
  EXPECT_EQ(g.rows[4].true_place, 104);  // a new junction is its own place
  ASSERT_EQ(g.closures.size(), 3u);      // arrivals 2, 3 and 5
  for (const ClosureDelay& c : g.closures) EXPECT_EQ(c.delay(), 0) << c.arrival;
  EXPECT_TRUE(g.truth_on_top);
  EXPECT_EQ(g.truth_lost_at, -1);
  EXPECT_EQ(g.false_merges, 0);
  EXPECT_EQ(g.missed_merges, 0);
  EXPECT_EQ(g.places, 3);
  EXPECT_EQ(g.true_places, 3);
}

TEST(MapGrading, AGreedyMapperFooledOnceCountsItsWrongMerges) {
  // Arrival 2 (junction 0) looks like arrival 1 (junction 1) and unlike arrival 0.
  const std::vector<int> junction = {0, 1, 0, 1};
  const std::vector<Arrival> as = arrivals(4);
  const mapper::PairEvidence e = evidence(as, junction, {{2, 1}, {2, 0}});
  mapper::Mapper m(settings(1), e);
  const LocalizationGrade g = localizeAndGrade(m, as, junction);
  EXPECT_EQ(g.rows[2].top_place, 101);
  EXPECT_FALSE(g.rows[2].top_right);
  EXPECT_EQ(g.rows[2].truth_rank, 0);
  EXPECT_EQ(g.truth_lost_at, 2);
  EXPECT_EQ(g.truth_contradicted_at, -1);  // lost to pruning, not to what was sensed
  EXPECT_FALSE(g.truth_on_top);
  // Where arrival 3 goes depends on the mean evidence of place {1, 2}; count the final map's
  // merges from its final_place column, by the definition.
  int false_merges = 0, missed = 0;
  for (std::size_t t = 0; t < 4; ++t)
    for (std::size_t s = 0; s < t; ++s) {
      const bool merged = g.rows[t].final_place == g.rows[s].final_place;
      false_merges += merged && junction[t] != junction[s];
      missed += !merged && junction[t] == junction[s];
    }
  EXPECT_EQ(g.false_merges, false_merges);
  EXPECT_EQ(g.missed_merges, missed);
  EXPECT_GE(g.false_merges, 1);  // (2, 1) at least
  for (const ClosureDelay& c : g.closures) {
    if (c.arrival == 2) {
      EXPECT_EQ(c.settled_at, -1);
    }
  }
}

TEST(MapGrading, TheTruthWithAWrongDegreeIsContradicted) {
  std::vector<Arrival> as = arrivals(3);
  as[2].degree = 4;  // detection saw a fourth corridor at junction 0's second visit
  as[2].headings = {-3.0, -1.0, 1.0, 3.0};
  const std::vector<int> junction = {0, 1, 0};
  const mapper::PairEvidence e = evidence(as, junction);
  EXPECT_EQ(truthContradictedAt(as, junction, e, settings(50)), 2);
  mapper::Mapper m(settings(50), e);
  const LocalizationGrade g = localizeAndGrade(m, as, junction);
  EXPECT_EQ(g.truth_lost_at, 2);
  EXPECT_EQ(g.rows[2].top_place, as[2].id);  // a degree mismatch never merges
}

TEST(MapGrading, TheCsvHasOneRowPerArrivalInTheDeclaredColumns) {
  const std::vector<int> junction = {0, 1, 0};
  const std::vector<Arrival> as = arrivals(3);
  const mapper::PairEvidence e = evidence(as, junction);
  mapper::Mapper m(settings(10), e);
  const LocalizationGrade g = localizeAndGrade(m, as, junction);
  const std::string csv = localizationCsv(g);
  std::string header;
  for (const std::string& c : localizationColumns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(csv.substr(0, header.size() + 1), header + "\n");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  const nlohmann::json j = localizationJson(g);
  EXPECT_EQ(j["arrivals"], 3);
  EXPECT_EQ(j["closures"], 1);
  EXPECT_EQ(j["closures_settled"], 1);
  EXPECT_TRUE(j["truth_lost_at"].is_null());
}

}  // namespace
}  // namespace mineloop::results
