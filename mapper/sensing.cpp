#include "mapper/sensing.hpp"

#include <cmath>
#include <limits>

namespace mineloop::mapper {
namespace {

/// The unnormalised probabilities of the three kinds of observation of n corridors (each
/// corridor seen with 1 - h, at most one phantom with f): all seen, exactly one hidden (any
/// of n), one added. Kinds beyond `max_errors` are 0.
struct Kinds {
  double exact = 0.0, one_hidden = 0.0, one_added = 0.0;
  double total() const { return exact + one_hidden + one_added; }
};

Kinds kinds(int n, const SensingModel& m) {
  const double h = m.hidden_exit_rate, f = m.phantom_exit_rate;
  Kinds k;
  k.exact = std::pow(1.0 - h, n) * (1.0 - f);
  if (m.max_errors >= 1) {
    k.one_hidden = n >= 2 ? n * h * std::pow(1.0 - h, n - 1) * (1.0 - f) : 0.0;
    k.one_added = std::pow(1.0 - h, n) * f;
  }
  return k;
}

}  // namespace

Explanation Explanation::fromCode(int code) {
  Explanation e;
  e.rotation = code % 16;
  e.hidden = (code / 16) % 16 - 1;
  e.added = code / 256 - 1;
  return e;
}

double logSeenDegree(int n, int d, const SensingModel& m) {
  const Kinds k = kinds(n, m);
  const double p = d == n ? k.exact : d == n - 1 ? k.one_hidden : d == n + 1 ? k.one_added : 0.0;
  return p > 0.0 ? std::log(p / k.total()) : -std::numeric_limits<double>::infinity();
}

std::vector<Explanation> explanations(int n, int d, const SensingModel& m) {
  std::vector<Explanation> out;
  const Kinds k = kinds(n, m);
  if (n <= 0 || d <= 0 || k.total() <= 0.0) return out;
  const double z = k.total();
  if (d == n && k.exact > 0.0) {  // each labelling of the arrival's corridors alike
    for (int r = 0; r < n; ++r) out.push_back({r, -1, -1, std::log(k.exact / (z * n))});
  } else if (d == n - 1 && k.one_hidden > 0.0) {  // which corridor, then the labelling
    const double lp = std::log(k.one_hidden / (z * n * d));
    for (int hidden = 0; hidden < n; ++hidden)
      for (int r = 0; r < d; ++r) out.push_back({r, hidden, -1, lp});
  } else if (d == n + 1 && k.one_added > 0.0) {  // which gap of n, then the labelling of d
    const double lp = std::log(k.one_added / (z * n * d));
    for (int added = 0; added < d; ++added)
      for (int r = 0; r < n; ++r) out.push_back({r, -1, added, lp});
  }
  return out;
}

void corridorIds(const Explanation& e, const std::vector<int>& order, int d, int fresh,
                 std::vector<int>& ids) {
  ids.assign(d, -1);
  const int n = static_cast<int>(order.size());
  if (e.added >= 0) {
    ids[e.added] = fresh;
    for (int i = 0; i < n; ++i) ids[(e.added + 1 + i) % d] = order[(i + e.rotation) % n];
    return;
  }
  // The order without position `hidden` (when one is), read from position `rotation`.
  for (int k = 0; k < d; ++k) {
    const int q = (k + e.rotation) % d;
    ids[k] = order[e.hidden >= 0 && q >= e.hidden ? q + 1 : q];
  }
}

std::vector<int> corridorIds(const Explanation& e, const std::vector<int>& order, int d,
                             int fresh) {
  std::vector<int> ids;
  corridorIds(e, order, d, fresh, ids);
  return ids;
}

std::vector<int> orderAfter(const Explanation& e, const std::vector<int>& order, int fresh) {
  std::vector<int> out = order;
  if (e.added >= 0) out.insert(out.begin() + e.rotation, fresh);
  return out;
}

SensingModel calibrateSensing(const DegreePairs& pairs, int max_errors) {
  SensingModel m;
  m.max_errors = max_errors;
  double corridors = 0.0, hidden = 0.0, phantoms = 0.0;
  int observations = 0;
  for (const auto& [truth, seen] : pairs) {
    if (truth <= 0) continue;  // no truth: nothing to learn from
    ++observations;
    corridors += truth;
    if (seen < truth) hidden += truth - seen;
    if (seen > truth) phantoms += seen - truth;
  }
  if (observations == 0) return m;
  m.hidden_exit_rate = (hidden + 0.5) / (corridors + 1.0);
  m.phantom_exit_rate = (phantoms + 0.5) / (observations + 1.0);
  return m;
}

}  // namespace mineloop::mapper
