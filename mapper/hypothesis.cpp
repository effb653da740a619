#include "mapper/hypothesis.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "mapper/evidence.hpp"
#include "mapper/geometry.hpp"
#include "mapper/settings.hpp"

namespace mineloop::mapper {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double logNormal(double x, double sigma) {
  return -0.5 * (x / sigma) * (x / sigma) - std::log(sigma * std::sqrt(kTwoPi));
}

/// The corridor end the robot left the previous place by, when it is known (eq. 2).
std::optional<CorridorEnd> departureEnd(const Hypothesis& h, const std::vector<Arrival>& arrivals,
                                        std::size_t t) {
  if (t == 0) return std::nullopt;
  const Arrival& a = arrivals[t];
  const Arrival& prev = arrivals[t - 1];
  if (a.previous_exit < 0 || prev.degree <= 0 || a.entry < 0 || a.degree <= 0) return std::nullopt;
  return CorridorEnd{h.place[t - 1], h.last_corridors[a.previous_exit]};
}

const Link& linkAt(const Hypothesis& h, const CorridorEnd& e) {
  return h.places[e.place].links[e.corridor];
}

/// Eq. 3: the corridor just driven against what the map knows of it, relative to the
/// density of a corridor not known yet (uniform length in [0, range], uniform turn).
double odometryTerm(const Link& known, const Arrival& a, const MapperSettings& s) {
  if (!std::isfinite(a.length) || !std::isfinite(a.turn)) return 0.0;
  const double sigma_l = std::max(s.length_sigma_min, s.length_sigma_rel * known.length);
  return logNormal(a.length - known.length, sigma_l) + std::log(s.length_range) +
         logNormal(wrapAngle(a.turn - known.turn), s.turn_sigma) + std::log(kTwoPi);
}

/// The error of eq. 5 [rad]: it grows with the odometry path since the place was last seen.
double headingSigma(const Place& p, const Arrival& a, const MapperSettings& s) {
  return s.heading_sigma + s.heading_drift * (a.odometer - p.odometer) / 100.0;
}

/// The largest value eq. 5 can take at place p: every heading as the place's.
double headingBound(const Place& p, const Arrival& a, const MapperSettings& s) {
  if (s.heading_sigma <= 0.0 || a.degree == 0) return 0.0;
  return std::max(0.0, logNormal(0.0, headingSigma(p, a, s)) + std::log(kTwoPi));
}

/// Eq. 5: the arrival's corridor headings against the place's corridors they are put onto:
/// the root mean square of the wrapped differences over the corridors the place had (a wrong
/// rotation is off at every corridor; a circular mean would let opposite differences cancel),
/// with an error that grows with the odometry path since the place was last seen.
double headingTerm(const Place& p, const Arrival& a, const std::vector<int>& ids,
                   const MapperSettings& s) {
  if (s.heading_sigma <= 0.0 || a.degree == 0) return 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < a.degree; ++k) {
    if (ids[k] >= p.degree()) continue;  // new to the place: nothing to compare with
    const double d = wrapAngle(a.headings[k] - p.headings[ids[k]]);
    sum2 += d * d;
    ++n;
  }
  if (n == 0) return 0.0;
  const double rms = std::sqrt(sum2 / n);
  return logNormal(rms, headingSigma(p, a, s)) + std::log(kTwoPi);
}

/// Eq. 4: the mean over the place's observations of the clamped log LR (they are not
/// independent evidence).
double matcherTerm(const Place& p, const std::vector<Arrival>& arrivals, const Arrival& a,
                   const PairEvidence& evidence, double max_log_lr) {
  double sum = 0.0;
  for (const int s : p.members)
    sum += std::clamp(evidence.logLr(a.id, arrivals[s].id), -max_log_lr, max_log_lr);
  return p.members.empty() ? 0.0 : sum / static_cast<double>(p.members.size());
}

}  // namespace

std::vector<Branch> branches(const Hypothesis& h, const std::vector<Arrival>& arrivals,
                             std::size_t t, const PairEvidence& evidence,
                             const MapperSettings& settings, BranchCounts* counts,
                             double log_floor) {
  const Arrival& a = arrivals[t];
  const std::optional<CorridorEnd> left = departureEnd(h, arrivals, t);
  const bool left_known = left && linkAt(h, *left).to.place >= 0;
  // Eq. 1: sum over the places of P(this degree seen | the place), the normaliser of the
  // prior over (place, explanation) of a place seen again.
  // The explanations depend on the place's degree only: one list per degree.
  std::map<int, std::pair<std::vector<Explanation>, double>> by_degree;  // n -> (list, sum P)
  double seen = 0.0;
  int options = 0;
  std::vector<const std::vector<Explanation>*> ways(h.places.size());
  for (std::size_t p = 0; p < h.places.size(); ++p) {
    const int n = h.places[p].degree();
    auto it = by_degree.find(n);
    if (it == by_degree.end()) {
      std::vector<Explanation> list = explanations(n, a.degree, settings.sensing);
      double sum = 0.0;
      for (const Explanation& e : list) sum += std::exp(e.log_probability);
      it = by_degree.emplace(n, std::make_pair(std::move(list), sum)).first;
    }
    ways[p] = &it->second.first;
    seen += it->second.second;
    options += static_cast<int>(ways[p]->size());
  }
  BranchCounts local;
  BranchCounts& count = counts ? *counts : local;
  count = {options, 0};

  std::vector<Branch> out;
  std::vector<int> ids;  // reused: the arrival's corridors as the place's under one explanation
  const int fresh = static_cast<int>(h.places.size());
  const double log_corridor_error =
      settings.corridor_error_rate > 0.0 ? std::log(settings.corridor_error_rate) : 0.0;
  if (!left_known || settings.corridor_error_rate > 0.0) {  // a new place: all ends unknown
    Branch b;
    b.place = fresh;
    b.log_prior = options > 0 ? std::log(settings.new_place_prior) : 0.0;
    b.corridor_error = left_known;  // the corridor left by led elsewhere: sensed wrong
    b.log_corridor = left_known ? log_corridor_error : 0.0;
    out.push_back(b);
  }
  if (options == 0) return out;
  const double log_merge = std::log1p(-settings.new_place_prior) - std::log(seen);
  // Eq. 3 depends on the corridor left by only: the same for every place and explanation.
  const double log_odometry = left_known ? odometryTerm(linkAt(h, *left), a, settings) : 0.0;
  // A margin for the bound's terms summed in another order.
  const double floor = log_floor - 1e-9 * (1.0 + std::abs(log_floor));
  for (int p = 0; p < fresh; ++p) {
    const Place& place = h.places[p];
    if (ways[p]->empty()) continue;
    const double log_matcher = matcherTerm(place, arrivals, a, evidence, settings.max_log_lr);
    const double log_geometry = logLoopRatio(place.position, place.odometer, a, settings);
    const double log_place =
        log_merge + log_matcher + log_geometry + headingBound(place, a, settings);
    for (const Explanation& e : *ways[p]) {
      corridorIds(e, place.order, a.degree, place.degree(), ids);
      // Eq. 2: the corridor left by leads elsewhere, or the one arrived by does.
      bool contradiction = false;
      if (left && a.entry >= 0) {
        const CorridorEnd entry{p, ids[a.entry]};
        const bool entry_new = entry.corridor >= place.degree();
        contradiction = left_known
                            ? !(linkAt(h, *left).to == entry)
                            : !entry_new && (linkAt(h, entry).to.place >= 0 || entry == *left);
      }
      if (contradiction && settings.corridor_error_rate <= 0.0) continue;
      const double log_link = contradiction ? log_corridor_error : log_odometry;
      if (log_place + e.log_probability + log_link < floor) {
        ++count.below_floor;
        continue;
      }
      Branch b;
      b.place = p;
      b.code = e.code();
      b.corridor_error = contradiction;
      b.log_corridor = contradiction ? log_corridor_error : 0.0;
      b.log_odometry = contradiction ? 0.0 : log_odometry;
      b.log_prior = log_merge;
      b.log_sensing = e.log_probability;
      b.log_matcher = log_matcher;
      b.log_heading = headingTerm(place, a, ids, settings);
      b.log_geometry = log_geometry;
      out.push_back(b);
    }
  }
  return out;
}

Hypothesis extend(const Hypothesis& h, const std::vector<Arrival>& arrivals, std::size_t t,
                  const Branch& b) {
  const Arrival& a = arrivals[t];
  Hypothesis out = h;
  const std::optional<CorridorEnd> left = departureEnd(h, arrivals, t);
  std::vector<int> ids;
  if (b.place == static_cast<int>(out.places.size())) {
    Place p;
    for (int k = 0; k < a.degree; ++k) p.order.push_back(k), ids.push_back(k);
    p.headings.assign(a.degree, 0.0);
    p.links.assign(a.degree, Link{});
    out.places.push_back(std::move(p));
  } else {
    Place& p = out.places[b.place];
    const Explanation e = Explanation::fromCode(b.code);
    const int fresh = p.degree();
    ids = corridorIds(e, p.order, a.degree, fresh);
    p.order = orderAfter(e, p.order, fresh);
    if (p.degree() > fresh) p.headings.push_back(0.0), p.links.push_back(Link{});
  }
  Place& place = out.places[b.place];
  for (int k = 0; k < a.degree; ++k) place.headings[ids[k]] = a.headings[k];
  place.odometer = a.odometer;
  place.position = a.position;
  place.members.push_back(static_cast<int>(t));
  out.place.push_back(b.place);
  out.code.push_back(b.code);
  if (left && a.entry >= 0 && !b.corridor_error &&
      out.places[left->place].links[left->corridor].to.place < 0) {
    const CorridorEnd entry{b.place, ids[a.entry]};
    const double length = std::isfinite(a.length) ? a.length : 0.0;
    const double turn = std::isfinite(a.turn) ? a.turn : 0.0;
    out.places[left->place].links[left->corridor] = Link{entry, length, turn};
    out.places[entry.place].links[entry.corridor] = Link{*left, length, -turn};
  }
  out.last_corridors = std::move(ids);
  out.log_posterior = h.log_posterior + b.logFactor();
  // splitmix64 over the decision: equal maps, equal hashes.
  std::uint64_t x = h.hash ^ (static_cast<std::uint64_t>(b.place) * 64 + b.code + 1);
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  out.hash = x ^ (x >> 31);
  return out;
}

}  // namespace mineloop::mapper
