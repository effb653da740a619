#include "mapper/mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace mineloop::mapper {
namespace {

double logSumExp(const std::vector<Hypothesis>& hs) {
  double best = -std::numeric_limits<double>::infinity();
  for (const Hypothesis& h : hs) best = std::max(best, h.log_posterior);
  double sum = 0.0;
  for (const Hypothesis& h : hs) sum += std::exp(h.log_posterior - best);
  return best + std::log(sum);
}

void normalise(std::vector<Hypothesis>& hs) {
  const double z = logSumExp(hs);
  for (Hypothesis& h : hs) h.log_posterior -= z;
}

bool sameMap(const Hypothesis& a, const Hypothesis& b) {
  return a.place == b.place && a.code == b.code;
}

/// One map held once: children with equal (place, code) sequences are summed.
int mergeDuplicates(std::vector<Hypothesis>& hs) {
  std::sort(hs.begin(), hs.end(), [](const Hypothesis& a, const Hypothesis& b) {
    if (a.hash != b.hash) return a.hash < b.hash;
    return a.place != b.place ? a.place < b.place : a.code < b.code;
  });
  std::vector<Hypothesis> out;
  int merged = 0;
  for (Hypothesis& h : hs) {
    if (!out.empty() && out.back().hash == h.hash && sameMap(out.back(), h)) {
      const double m = std::max(out.back().log_posterior, h.log_posterior);
      out.back().log_posterior =
          m + std::log(std::exp(out.back().log_posterior - m) + std::exp(h.log_posterior - m));
      ++merged;
    } else {
      out.push_back(std::move(h));
    }
  }
  hs = std::move(out);
  return merged;
}

}  // namespace

bool betterHypothesis(const Hypothesis& a, const Hypothesis& b) {
  if (a.log_posterior != b.log_posterior) return a.log_posterior > b.log_posterior;
  return a.place != b.place ? a.place < b.place : a.code < b.code;
}

Mapper::Mapper(const MapperSettings& settings, const PairEvidence& evidence)
    : settings_(settings), evidence_(&evidence), hypotheses_(1) {
  if (settings.sensing.hidden_exit_rate < 0.0 || settings.sensing.phantom_exit_rate < 0.0 ||
      settings.loop_sigma_rel < 0.0)
    throw std::invalid_argument("mapper: the sensing or loop drift rates are not calibrated");
}

namespace {

/// A branch before it is built: its parent, the branch and the parent's posterior times it.
struct Candidate {
  int parent = 0;
  Branch branch;
  double log_weight = 0.0;
};

/// betterHypothesis on the children the candidates would build, without building them: the
/// child's sequences are its parent's followed by the branch's (place, code).
bool betterCandidate(const Candidate& a, const Candidate& b, const std::vector<Hypothesis>& hs) {
  if (a.log_weight != b.log_weight) return a.log_weight > b.log_weight;
  const Hypothesis &pa = hs[a.parent], &pb = hs[b.parent];
  if (pa.place != pb.place) return pa.place < pb.place;
  if (a.branch.place != b.branch.place) return a.branch.place < b.branch.place;
  if (pa.code != pb.code) return pa.code < pb.code;
  return a.branch.code < b.branch.code;
}

}  // namespace

StepReport Mapper::add(const Arrival& arrival) {
  arrivals_.push_back(arrival);
  const std::size_t t = arrivals_.size() - 1;
  StepReport rep;
  const std::size_t k_max = static_cast<std::size_t>(settings_.max_hypotheses);
  std::vector<Candidate> cands;
  int below_floor = 0;  // branches left out as surely not among the K best
  for (int attempt = 0; attempt < 2 && cands.empty(); ++attempt) {
    if (attempt == 1) {  // nothing consistent anywhere: forget the corridor left by
      arrivals_[t].previous_exit = -1;
      rep.edge_dropped = true;
      rep.contradictions = 0;
    }
    // The K best weights so far, the K-th on top: a branch bounded below it is not built.
    std::priority_queue<double, std::vector<double>, std::greater<double>> best_k;
    for (std::size_t k = 0; k < hypotheses_.size(); ++k) {
      const double floor = best_k.size() < k_max ? -std::numeric_limits<double>::infinity()
                                                 : best_k.top() - hypotheses_[k].log_posterior;
      BranchCounts n;
      const std::vector<Branch> bs =
          branches(hypotheses_[k], arrivals_, t, *evidence_, settings_, &n, floor);
      rep.contradictions += n.options + 1 - n.below_floor - static_cast<int>(bs.size());
      below_floor += n.below_floor;
      for (const Branch& b : bs) {
        cands.push_back({static_cast<int>(k), b, hypotheses_[k].log_posterior + b.logFactor()});
        best_k.push(cands.back().log_weight);
        if (best_k.size() > k_max) best_k.pop();
      }
    }
  }
  rep.expanded = static_cast<int>(hypotheses_.size());
  rep.branches = static_cast<int>(cands.size()) + below_floor;
  // Pruning needs only the ratios, so it runs before any child is built.
  double best = -std::numeric_limits<double>::infinity();
  for (const Candidate& c : cands) best = std::max(best, c.log_weight);
  if (settings_.prune_ratio > 0.0) {
    const double floor = best + std::log(settings_.prune_ratio);
    const auto keep = std::partition(cands.begin(), cands.end(),
                                     [&](const Candidate& c) { return c.log_weight >= floor; });
    rep.pruned_ratio = static_cast<int>(cands.end() - keep);
    cands.erase(keep, cands.end());
  }
  const auto better = [&](const Candidate& a, const Candidate& b) {
    return betterCandidate(a, b, hypotheses_);
  };
  rep.pruned_count = below_floor;
  if (cands.size() > k_max) {
    rep.pruned_count += static_cast<int>(cands.size() - k_max);
    std::nth_element(cands.begin(), cands.begin() + static_cast<std::ptrdiff_t>(k_max), cands.end(),
                     better);
    cands.resize(k_max);
  }
  std::sort(cands.begin(), cands.end(), better);
  std::vector<Hypothesis> children;
  children.reserve(cands.size());
  for (const Candidate& c : cands) {
    children.push_back(extend(hypotheses_[c.parent], arrivals_, t, c.branch));
    children.back().log_posterior = c.log_weight;
  }
  rep.merged = mergeDuplicates(children);
  std::sort(children.begin(), children.end(), betterHypothesis);
  normalise(children);
  rep.live = static_cast<int>(children.size());
  hypotheses_ = std::move(children);
  return rep;
}

}  // namespace mineloop::mapper
