#include "results/map_grading.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

namespace mineloop::results {
namespace {

/// Per arrival, the index of the first arrival at the same true junction (itself when new or
/// unknown): a partition is given by each element's smallest block member.
std::vector<int> trueFirst(const std::vector<int>& junction) {
  std::map<int, int> first;
  std::vector<int> out(junction.size());
  for (std::size_t t = 0; t < junction.size(); ++t) {
    if (junction[t] < 0) {
      out[t] = static_cast<int>(t);
      continue;
    }
    out[t] = first.emplace(junction[t], static_cast<int>(t)).first->second;
  }
  return out;
}

int firstMember(const mapper::Hypothesis& h, std::size_t s) {
  return h.places[h.place[s]].members.front();
}

/// h's partition of arrivals 0..t is the true one.
bool truePrefix(const mapper::Hypothesis& h, const std::vector<int>& first, std::size_t t) {
  for (std::size_t s = 0; s <= t; ++s)
    if (firstMember(h, s) != first[s]) return false;
  return true;
}

/// h puts arrival c with exactly its true earlier visits.
bool placedRight(const mapper::Hypothesis& h, const std::vector<int>& junction, std::size_t c) {
  int in_place = 0, right = 0;
  for (const int s : h.places[h.place[c]].members) {
    if (s > static_cast<int>(c)) break;
    ++in_place;
    right += junction[s] >= 0 && junction[s] == junction[c];
  }
  int truth = 0;
  for (std::size_t s = 0; s <= c; ++s) truth += junction[s] >= 0 && junction[s] == junction[c];
  return in_place == right && right == truth;
}

void finalMerges(LocalizationGrade& g, const mapper::Hypothesis& top,
                 const std::vector<int>& junction) {
  const std::size_t n = junction.size();
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t s = 0; s < t; ++s) {
      const bool merged = top.place[s] == top.place[t];
      const bool same = junction[s] >= 0 && junction[s] == junction[t];
      g.false_merges += merged && !same;
      g.missed_merges += same && !merged;
    }
  g.places = static_cast<int>(top.places.size());
  const std::vector<int> first = trueFirst(junction);
  for (std::size_t t = 0; t < n; ++t) g.true_places += first[t] == static_cast<int>(t);
}

}  // namespace

LocalizationGrade localizeAndGrade(mapper::Mapper& mapper,
                                   const std::vector<mapper::Arrival>& arrivals,
                                   const std::vector<int>& junction, std::vector<double>* seconds) {
  LocalizationGrade g;
  const std::vector<int> first = trueFirst(junction);
  std::vector<int> last_wrong(arrivals.size(), -1);
  for (std::size_t t = 0; t < arrivals.size(); ++t) {
    const auto t0 = std::chrono::steady_clock::now();
    LocalizationRow row;
    row.step = mapper.add(arrivals[t]);
    if (seconds)
      seconds->push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const std::vector<mapper::Hypothesis>& hs = mapper.hypotheses();
    row.arrival = static_cast<int>(t);
    row.id = arrivals[t].id;
    row.degree = arrivals[t].degree;
    for (std::size_t k = 0; k < hs.size(); ++k) {
      if (!truePrefix(hs[k], first, t)) continue;
      if (row.truth_rank == 0) row.truth_rank = static_cast<int>(k) + 1;
      row.truth_posterior += std::exp(hs[k].log_posterior);
    }
    if (row.truth_rank == 0 && g.truth_lost_at < 0) g.truth_lost_at = static_cast<int>(t);
    const mapper::Hypothesis& top = hs.front();
    row.top_place = arrivals[firstMember(top, t)].id;
    row.true_place = arrivals[first[t]].id;
    row.top_right = row.top_place == row.true_place;
    for (std::size_t c = 0; c <= t; ++c)
      if (first[c] != static_cast<int>(c) && !placedRight(top, junction, c))
        last_wrong[c] = static_cast<int>(t);
    g.rows.push_back(row);
  }
  if (g.rows.empty()) return g;
  const int last = static_cast<int>(arrivals.size()) - 1;
  for (std::size_t c = 0; c < arrivals.size(); ++c) {
    if (first[c] == static_cast<int>(c)) continue;
    ClosureDelay d;
    d.arrival = static_cast<int>(c);
    d.id = arrivals[c].id;
    d.settled_at = last_wrong[c] < 0 ? d.arrival : last_wrong[c] < last ? last_wrong[c] + 1 : -1;
    g.closures.push_back(d);
  }
  g.truth_rank = g.rows.back().truth_rank;
  g.truth_on_top = g.truth_rank == 1;
  g.truth_posterior = g.rows.back().truth_posterior;
  const mapper::Hypothesis& best = mapper.hypotheses().front();
  finalMerges(g, best, junction);
  for (LocalizationRow& r : g.rows) r.final_place = arrivals[firstMember(best, r.arrival)].id;
  return g;
}

int truthContradictedAt(const std::vector<mapper::Arrival>& arrivals,
                        const std::vector<int>& junction, const mapper::PairEvidence& evidence,
                        const mapper::MapperSettings& settings, int width) {
  const std::vector<int> first = trueFirst(junction);
  std::vector<mapper::Hypothesis> live(1);
  for (std::size_t t = 0; t < arrivals.size(); ++t) {
    std::vector<mapper::Hypothesis> next;
    for (const mapper::Hypothesis& h : live) {
      const int want =
          first[t] == static_cast<int>(t) ? static_cast<int>(h.places.size()) : h.place[first[t]];
      for (const mapper::Branch& b : mapper::branches(h, arrivals, t, evidence, settings))
        if (b.place == want) next.push_back(mapper::extend(h, arrivals, t, b));
    }
    if (next.empty()) return static_cast<int>(t);
    std::sort(next.begin(), next.end(), mapper::betterHypothesis);
    if (static_cast<int>(next.size()) > width) next.resize(width);
    live = std::move(next);
  }
  return -1;
}

}  // namespace mineloop::results
