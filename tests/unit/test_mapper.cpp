// The multi-hypothesis topological mapper against its specification (mapper/README.md,
// eq. 1-5): an exhaustive enumeration of every consistent map on small room-and-pillar
// mines, the consistency rules, pruning, determinism, and the arrivals built from odometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/rng.hpp"
#include "mapper/arrival.hpp"
#include "mapper/evidence.hpp"
#include "mapper/geometry.hpp"
#include "mapper/mapper.hpp"
#include "mapper/sensing.hpp"
#include "mapper/settings.hpp"

namespace mineloop::mapper {
namespace {

constexpr double kPi = std::numbers::pi;

/// (-pi, pi], written here so the oracle does not lean on the library's wrapAngle.
double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

double logNormal(double x, double sigma) {
  return -0.5 * (x / sigma) * (x / sigma) - std::log(sigma * std::sqrt(2.0 * kPi));
}

/// The declared defaults with exact sensing (no hidden or phantom exit): the model of the
/// mapper before its sensing model, where a degree mismatch never merges.
MapperSettings exactSensing() {
  MapperSettings s = defaultMapperSettings();
  s.sensing.hidden_exit_rate = 0.0;
  s.sensing.phantom_exit_rate = 0.0;
  s.loop_sigma_rel = 0.0;       // no geometry term
  s.corridor_error_rate = 0.0;  // a contradiction rules a map out
  return s;
}

// ---------------------------------------------------------------------------------------
// A room-and-pillar mine and a robot touring it.

/// Junctions on the grid points xs x ys, a corridor between each pair of neighbours (the
/// pillars are the cells). Unequal spacings give the corridors unequal lengths, so the
/// odometry term tells corridors apart.
struct Lattice {
  std::vector<double> xs, ys;
  int cols() const { return static_cast<int>(xs.size()); }
  int id(int c, int r) const { return r * cols() + c; }
  Eigen::Vector2d at(int j) const { return {xs[j % cols()], ys[j / cols()]}; }
  /// Lattice direction of each corridor of j: 0 east, pi/2 north, pi west, -pi/2 south.
  std::vector<double> directions(int j) const {
    const int c = j % cols(), r = j / cols(), rows = static_cast<int>(ys.size());
    std::vector<double> d;
    if (c + 1 < cols()) d.push_back(0.0);
    if (r + 1 < rows) d.push_back(kPi / 2);
    if (c > 0) d.push_back(kPi);
    if (r > 0) d.push_back(-kPi / 2);
    return d;
  }
  /// The lattice direction from j to its neighbour k.
  double toward(int j, int k) const {
    const Eigen::Vector2d d = at(k) - at(j);
    if (d.x() > 0) return 0.0;
    if (d.x() < 0) return kPi;
    return d.y() > 0 ? kPi / 2 : -kPi / 2;
  }
};

struct Tour {
  std::vector<Arrival> arrivals;
  std::vector<int> junction;              ///< the truth of each arrival
  std::vector<std::vector<double>> dirs;  ///< lattice direction of each sorted heading
};

int indexOf(const std::vector<double>& dirs, double dir) {
  for (std::size_t k = 0; k < dirs.size(); ++k)
    if (dirs[k] == dir) return static_cast<int>(k);
  throw std::logic_error("no corridor in that direction");
}

/// What a robot driving `route` senses (it reached route[0] from `came_from`, unrecorded).
Tour drive(const Lattice& m, int came_from, const std::vector<int>& route) {
  Tour tour;
  double odometer = 0.0;
  for (std::size_t t = 0; t < route.size(); ++t) {
    const int j = route[t], from = t == 0 ? came_from : route[t - 1];
    const double td = static_cast<double>(t);
    // The odometry frame's yaw error changes sign irregularly (not with the parity of t: a
    // lattice is bipartite, so a junction is always revisited at the same parity), so a west
    // corridor is sorted first at some visits and last at others: rotations are not all 0.
    const double yaw = 0.04 * std::sin(2.3 * td + 0.5);
    std::vector<std::pair<double, double>> corridors;  // (odometry heading, lattice direction)
    for (const double d : m.directions(j))
      corridors.push_back({wrap(d + yaw + 0.004 * std::cos(2.1 * td + 1.7 * d)), d});
    std::sort(corridors.begin(), corridors.end());
    Arrival a;
    a.id = 100 + 7 * static_cast<int>(t);  // ids are not indices: evidence is keyed by id
    a.degree = static_cast<int>(corridors.size());
    std::vector<double> dirs;
    for (const auto& [heading, dir] : corridors) a.headings.push_back(heading), dirs.push_back(dir);
    a.entry = indexOf(dirs, m.toward(j, from));
    if (t > 0) {
      const Arrival& prev = tour.arrivals.back();
      a.previous_exit = indexOf(tour.dirs.back(), m.toward(from, j));
      a.length = (m.at(j) - m.at(from)).norm() * (1.0 + 0.01 * std::sin(2.7 * td));
      a.turn =
          wrap(a.headings[a.entry] + kPi - prev.headings[a.previous_exit] + 0.01 * std::cos(td));
      odometer += a.length;
    }
    a.odometer = odometer;
    // The odometry position drifts slowly (about 1 m per 100 m) from the lattice position.
    a.position = m.at(j) + odometer * 0.01 * Eigen::Vector2d(std::cos(0.7 * td), std::sin(1.3 * td));
    tour.arrivals.push_back(a);
    tour.junction.push_back(j);
    tour.dirs.push_back(dirs);
  }
  return tour;
}

using Key = std::pair<std::vector<int>, std::vector<int>>;  ///< (place, rotation) per arrival

/// The true map of the first n arrivals: places in order of first visit, and the rotation
/// that puts each arrival's corridors onto its place's (numbered at the first visit).
Key truthMap(const Tour& tour, std::size_t n) {
  Key k;
  std::map<int, std::size_t> first;  // junction -> its first arrival
  for (std::size_t t = 0; t < n; ++t) {
    const auto [it, fresh] = first.insert({tour.junction[t], t});
    int place = 0;
    for (std::size_t s = 0; s < it->second; ++s) place += first.at(tour.junction[s]) == s;
    const std::vector<double>& mine = tour.dirs[t];
    const std::vector<double>& theirs = tour.dirs[it->second];
    k.first.push_back(place);
    const bool found = std::count(theirs.begin(), theirs.end(), mine[0]) > 0;
    k.second.push_back(fresh ? 0 : found ? indexOf(theirs, mine[0]) : -1);
  }
  return k;
}

std::vector<int> canonical(const std::vector<int>& place) {
  std::map<int, int> label;
  std::vector<int> out;
  for (const int p : place)
    out.push_back(label.insert({p, static_cast<int>(label.size())}).first->second);
  return out;
}

// ---------------------------------------------------------------------------------------
// The matcher's evidence, recorded by the test itself.

using LogLrs = std::map<std::pair<int, int>, double>;  ///< (current id, earlier id)

/// Leaning the right way for most pairs, unscored (no evidence) for some and misleading for
/// some, so that the truth is not trivially on top.
LogLrs noisyEvidence(const Tour& tour, std::uint64_t seed) {
  Rng rng(seed, "test.mapper.evidence");
  LogLrs out;
  for (std::size_t t = 1; t < tour.arrivals.size(); ++t)
    for (std::size_t s = 0; s < t; ++s) {
      const double u = rng.uniform(), size = rng.uniform(0.5, 4.0);
      if (u < 0.2) continue;
      const bool same = tour.junction[t] == tour.junction[s];
      out[{tour.arrivals[t].id, tour.arrivals[s].id}] = (same == (u < 0.8) ? size : -size);
    }
  return out;
}

/// +-`size` by the truth: a perfect matcher.
LogLrs perfectEvidence(const Tour& tour, double size) {
  LogLrs out;
  for (std::size_t t = 1; t < tour.arrivals.size(); ++t)
    for (std::size_t s = 0; s < t; ++s)
      out[{tour.arrivals[t].id, tour.arrivals[s].id}] =
          tour.junction[t] == tour.junction[s] ? size : -size;
  return out;
}

PairEvidence toEvidence(const LogLrs& lrs, double max_log_lr) {
  PairEvidence e;
  e.setMaxLogLr(max_log_lr);
  for (const auto& [ij, v] : lrs) e.set(ij.first, ij.second, v);
  return e;
}

// ---------------------------------------------------------------------------------------
// The oracle: every map of every prefix, from mapper/README.md alone (no mapper code).

/// maps[n]: each consistent map of the first n arrivals and its normalised log posterior.
using Posteriors = std::vector<std::map<Key, double>>;

class Oracle {
 public:
  Oracle(const std::vector<Arrival>& arrivals, const LogLrs& log_lr, const MapperSettings& s)
      : arrivals_(arrivals), log_lr_(log_lr), s_(s), maps_(arrivals.size() + 1) {}

  Posteriors run() {
    grow(State{});
    for (std::map<Key, double>& maps : maps_) {
      double best = -1e300, sum = 0.0;
      for (const auto& [key, lw] : maps) best = std::max(best, lw);
      for (const auto& [key, lw] : maps) sum += std::exp(lw - best);
      for (auto& [key, lw] : maps) lw -= best + std::log(sum);
    }
    return maps_;
  }

 private:
  struct End {
    int place = -1, corridor = -1;  // corridor: the place's id, in order of first sight
    auto operator<=>(const End&) const = default;
  };
  struct Corridor {
    End to;
    double length = 0.0, turn = 0.0;  // as driven from the end that holds it
  };
  struct PlaceState {
    std::vector<int> order;        // ids, counter-clockwise
    std::vector<double> heading;   // per id, when last seen
    double odometer = 0.0;         // at the latest arrival
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  // at the latest arrival
  };
  struct State {
    std::vector<int> place, code;
    std::vector<PlaceState> places;
    std::vector<int> last;  // the latest arrival's corridors as ids
    std::map<End, Corridor> links;
    double log_weight = 0.0;  // the product of the factors so far
  };
  /// One way to see a place: the position in its order of each arrival corridor (-1: new to
  /// the place), the README's code of it and its probability (eq. 1).
  struct Way {
    std::vector<int> pos;
    int code = 0;
    double p = 0.0;
  };

  /// Every map of the arrival's corridors to the place's, by brute force over all
  /// assignments, kept when injective, in cyclic order and within the allowed differences.
  std::vector<Way> ways(const PlaceState& place, const Arrival& a) const {
    const int n = static_cast<int>(place.order.size()), d = a.degree;
    const double h = s_.sensing.hidden_exit_rate, f = s_.sensing.phantom_exit_rate;
    const bool errors = s_.sensing.max_errors >= 1;
    const double exact = std::pow(1 - h, n) * (1 - f);
    const double z = exact + (errors ? (n >= 2 ? n * h * std::pow(1 - h, n - 1) * (1 - f) : 0.0) +
                                           std::pow(1 - h, n) * f
                                     : 0.0);
    std::vector<Way> out;
    std::vector<int> pos(d, -1);
    const int combos = static_cast<int>(std::pow(n + 1, d));
    for (int c = 0; c < combos; ++c) {
      for (int k = 0, x = c; k < d; ++k, x /= n + 1) pos[k] = x % (n + 1) - 1;
      std::vector<int> matched;
      for (const int q : pos)
        if (q >= 0) matched.push_back(q);
      if (matched.empty() || std::set<int>(matched.begin(), matched.end()).size() != matched.size())
        continue;
      const int m = static_cast<int>(matched.size()), hidden = n - m, added = d - m;
      if (hidden + added > (errors ? 1 : 0)) continue;
      int descents = 0;  // a cyclic order read from any corridor rises but once
      for (int k = 0; k < m; ++k) descents += matched[(k + 1) % m] < matched[k];
      if (m >= 2 && descents != 1) continue;
      Way w;
      w.pos = pos;
      if (hidden == 0 && added == 0) {
        w.p = exact / (z * n);
        w.code = pos[0];
      } else if (hidden == 1) {
        w.p = h * std::pow(1 - h, n - 1) * (1 - f) / (z * d);
        int gap = 0;
        while (std::count(pos.begin(), pos.end(), gap)) ++gap;
        w.code = (pos[0] - (pos[0] > gap)) + 16 * (gap + 1);
      } else {
        w.p = std::pow(1 - h, n) * f / (z * n * d);
        const int q = static_cast<int>(std::find(pos.begin(), pos.end(), -1) - pos.begin());
        w.code = pos[(q + 1) % d] + 256 * (q + 1);
      }
      if (w.p > 0.0) out.push_back(w);
    }
    return out;
  }

  /// Depth first: a prefix that contradicts the map has no consistent extension either.
  void grow(const State& s) {
    const std::size_t t = s.place.size();
    maps_[t][{s.place, s.code}] = s.log_weight;
    if (t == arrivals_.size()) return;
    const Arrival& a = arrivals_[t];
    const int places = static_cast<int>(s.places.size());
    std::vector<std::vector<Way>> all(places);
    double seen = 0.0;  // eq. 1: the sum over the places of P(what was seen | the place)
    int options = 0;
    for (int p = 0; p < places; ++p) {
      all[p] = ways(s.places[p], a);
      for (const Way& w : all[p]) seen += w.p, ++options;
    }
    State fresh = s;
    if (apply(fresh, places, nullptr)) {
      fresh.log_weight += options > 0 ? std::log(s_.new_place_prior) : 0.0;
      grow(fresh);
    }
    for (int p = 0; p < places; ++p)
      for (const Way& w : all[p]) {
        State next = s;
        const std::optional<Corridor> again = apply(next, p, &w);
        if (!again) continue;
        next.log_weight += std::log((1.0 - s_.new_place_prior) / seen) + std::log(w.p) +
                           matcher(s, p);
        if (again->to.place >= 0) next.log_weight += odometry(*again, a);
        if (s_.heading_sigma > 0.0) next.log_weight += heading(s, p, w);
        if (s_.loop_sigma_rel > 0.0) next.log_weight += loop(s.places[p], a);
        grow(next);
      }
  }

  /// Arrival t = s.place.size() at place p (`way`: null for a new place) recorded in `s`;
  /// nullopt when the map contradicts it (eq. 2), else the corridor driven when it was driven
  /// before (to.place -1 otherwise).
  std::optional<Corridor> apply(State& s, int p, const Way* way) const {
    const std::size_t t = s.place.size();
    const Arrival& a = arrivals_[t];
    const bool is_new = way == nullptr;
    if (is_new) s.places.push_back({});
    PlaceState& place = s.places[p];
    std::vector<int> ids(a.degree);
    for (int k = 0; k < a.degree; ++k) {
      const int q = is_new ? -1 : way->pos[k];
      ids[k] = q >= 0 ? place.order[q] : static_cast<int>(place.heading.size()) + (is_new ? k : 0);
    }
    Corridor again;
    if (t > 0 && a.previous_exit >= 0) {
      const End left{s.place[t - 1], s.last[a.previous_exit]};
      const End entry{p, ids[a.entry]};
      const auto known = s.links.find(left);
      const bool contradiction = known != s.links.end()
                                     ? is_new || known->second.to != entry
                                     : s.links.count(entry) || entry == left;
      if (contradiction) {  // kept at the corridor error rate, no edge recorded
        if (s_.corridor_error_rate <= 0.0) return std::nullopt;
        s.log_weight += std::log(s_.corridor_error_rate);
      } else if (known != s.links.end()) {
        again = known->second;
      } else {
        s.links[left] = {entry, a.length, a.turn};
        s.links[entry] = {left, a.length, -a.turn};
      }
    }
    if (is_new) {
      for (int k = 0; k < a.degree; ++k) place.order.push_back(k);
      place.heading.assign(a.degree, 0.0);
    } else if (const auto q = std::find(way->pos.begin(), way->pos.end(), -1);
               q != way->pos.end()) {  // the new corridor between its two neighbours
      const int k = static_cast<int>(q - way->pos.begin());
      place.order.insert(place.order.begin() + way->pos[(k + 1) % a.degree], ids[k]);
      place.heading.push_back(0.0);
    }
    for (int k = 0; k < a.degree; ++k) place.heading[ids[k]] = a.headings[k];
    place.odometer = a.odometer;
    place.position = a.position;
    s.place.push_back(p);
    s.code.push_back(is_new ? 0 : way->code);
    s.last = ids;
    return again;
  }

  /// Eq. 4: the mean of the clamped log LRs against the place's earlier arrivals.
  double matcher(const State& s, int p) const {
    const std::size_t t = s.place.size();
    double sum = 0.0;
    int n = 0;
    for (std::size_t q = 0; q < t; ++q) {
      if (s.place[q] != p) continue;
      const auto it = log_lr_.find({arrivals_[t].id, arrivals_[q].id});
      const double v = it == log_lr_.end() ? 0.0 : it->second;
      sum += std::clamp(v, -s_.max_log_lr, s_.max_log_lr);
      ++n;
    }
    return sum / n;
  }

  /// Eq. 3: a corridor driven again, against the uniform density of a new one.
  double odometry(const Corridor& c, const Arrival& a) const {
    const double sigma = std::max(s_.length_sigma_min, s_.length_sigma_rel * c.length);
    return logNormal(a.length - c.length, sigma) + logNormal(wrap(a.turn - c.turn), s_.turn_sigma) +
           std::log(s_.length_range) + std::log(2.0 * kPi);
  }

  /// Eq. 6: the loop closed, the odometry position against the place's last visit: a 2D
  /// normal mixed with the outliers' uniform disc, against that disc.
  double loop(const PlaceState& place, const Arrival& a) const {
    const double sigma = std::max(s_.loop_sigma_min, s_.loop_sigma_rel * (a.odometer - place.odometer));
    const double r = (a.position - place.position).norm();
    const double normal = std::exp(-0.5 * r * r / (sigma * sigma)) / (2.0 * kPi * sigma * sigma);
    const double disc = 1.0 / (kPi * s_.loop_range * s_.loop_range);
    return std::log((1.0 - s_.loop_outlier) * normal / disc + s_.loop_outlier);
  }

  /// Eq. 5: the root mean square heading difference over the corridors the place had, each
  /// against its heading when last seen.
  double heading(const State& s, int p, const Way& w) const {
    const Arrival& now = arrivals_[s.place.size()];
    const PlaceState& place = s.places[p];
    double squares = 0.0;
    int n = 0;
    for (int k = 0; k < now.degree; ++k) {
      if (w.pos[k] < 0) continue;
      const double diff = wrap(now.headings[k] - place.heading[place.order[w.pos[k]]]);
      squares += diff * diff;
      ++n;
    }
    const double sigma =
        s_.heading_sigma + s_.heading_drift * (now.odometer - place.odometer) / 100.0;
    return logNormal(std::sqrt(squares / n), sigma) + std::log(2.0 * kPi);
  }

  const std::vector<Arrival>& arrivals_;
  const LogLrs& log_lr_;
  MapperSettings s_;
  Posteriors maps_;
};

// ---------------------------------------------------------------------------------------
// The two mines and their tours: loops around pillars, junctions seen again from other
// corridors, and corridors driven again (both ways).

/// 1 x 2 pillars: junctions A B C (south row) and D E F (north row); degrees 2 and 3.
Tour onePillarPairTour() {
  const Lattice m{{0.0, 32.0, 70.0}, {0.0, 45.0}};
  enum { A, B, C, D, E, F };
  // A B E D A closes the west loop; B again along A-B; C F E closes the east loop, E seen
  // again from the east; B again along B-E, driven the other way.
  return drive(m, D, {A, B, E, D, A, B, C, F, E, B, A, D, E, F, C, B});
}

/// 2 x 2 pillars: a 3 x 3 lattice with a degree-4 junction in the middle.
Tour twoByTwoTour() {
  const Lattice m{{0.0, 35.0, 65.0}, {0.0, 40.0, 85.0}};
  auto j = [&](int c, int r) { return m.id(c, r); };
  return drive(m, j(0, 1),
               {j(0, 0), j(1, 0), j(1, 1), j(0, 1), j(0, 0), j(1, 0), j(2, 0), j(2, 1), j(1, 1),
                j(1, 2), j(0, 2), j(0, 1), j(1, 1), j(1, 0)});
}

/// 2 x 2 pillars all alike: every corridor 40 m long, so that a corridor's odometry cannot tell
/// one junction from another of its degree. The tour snakes through every junction once and
/// comes back to one (the east junction of the middle row) along another corridor.
Tour uniformTwoByTwoTour() {
  const Lattice m{{0.0, 40.0, 80.0}, {0.0, 40.0, 80.0}};
  auto j = [&](int c, int r) { return m.id(c, r); };
  return drive(m, j(0, 1),
               {j(0, 2), j(1, 2), j(2, 2), j(2, 1), j(1, 1), j(0, 1), j(0, 0), j(1, 0), j(2, 0),
                j(2, 1)});
}

/// The 1 x 2 tour with every third corridor left by unsensed: far fewer edges constrain the
/// maps, so there are thousands of them (13 arrivals keep the enumeration short).
Tour sparseExitTour() {
  Tour tour = onePillarPairTour();
  tour.arrivals.resize(13);
  for (std::size_t t = 2; t < tour.arrivals.size(); t += 3) tour.arrivals[t].previous_exit = -1;
  return tour;
}

MapperSettings exhaustive(MapperSettings s) {
  s.max_hypotheses = 1000000;
  s.prune_ratio = 0.0;
  return s;
}

/// The sensing model on: hidden and phantom exits possible and paid for.
MapperSettings withSensing(MapperSettings s) {
  s.sensing.hidden_exit_rate = 0.04;
  s.sensing.phantom_exit_rate = 0.03;
  return s;
}

/// Arrival t's corridors replaced by `dirs` (lattice directions; kPhantom for one that is not
/// there, with its odometry heading `phantom`): its entry, and the next arrival's corridor
/// left by, found again by direction.
constexpr double kPhantom = 99.0;

void resense(Tour& tour, std::size_t t, std::vector<double> dirs, double phantom = 0.0) {
  Arrival& a = tour.arrivals[t];
  const double entry = tour.dirs[t][a.entry];
  const double exit = t + 1 < tour.arrivals.size()
                          ? tour.dirs[t][tour.arrivals[t + 1].previous_exit]
                          : kPhantom;
  std::vector<std::pair<double, double>> corridors;  // (odometry heading, direction)
  for (const double d : dirs) {
    double h = phantom;
    for (std::size_t k = 0; k < tour.dirs[t].size(); ++k)
      if (tour.dirs[t][k] == d) h = a.headings[k];
    corridors.push_back({h, d});
  }
  std::sort(corridors.begin(), corridors.end());
  a.headings.clear();
  tour.dirs[t].clear();
  for (const auto& [h, d] : corridors) a.headings.push_back(h), tour.dirs[t].push_back(d);
  a.degree = static_cast<int>(dirs.size());
  a.entry = indexOf(tour.dirs[t], entry);
  if (t + 1 < tour.arrivals.size())
    tour.arrivals[t + 1].previous_exit = indexOf(tour.dirs[t], exit);
}

/// The 2 x 2 tour with the middle junction's south exit hidden at its second visit (a
/// curtain): a degree 3 at a place of degree 4.
Tour hiddenExitTour() {
  Tour tour = twoByTwoTour();
  resense(tour, 8, {0.0, kPi / 2, kPi});
  tour.arrivals.resize(12);
  return tour;
}

/// The 2 x 2 tour with the middle junction's east exit missed at its first visit: the place
/// grows a corridor at the second visit, which arrives along that very corridor.
Tour grownPlaceTour() {
  Tour tour = twoByTwoTour();
  resense(tour, 2, {kPi / 2, kPi, -kPi / 2});
  tour.arrivals.resize(12);
  return tour;
}

/// The 1 x 2 tour with a phantom corridor to the south at junction B's second visit.
Tour phantomExitTour() {
  Tour tour = onePillarPairTour();
  resense(tour, 5, {0.0, kPi / 2, kPi, kPhantom}, -kPi / 2 + 0.1);
  tour.arrivals.resize(13);
  return tour;
}

/// After every arrival: the live hypotheses are exactly the consistent maps, with the
/// oracle's posteriors.
void expectMatchesOracle(const Tour& tour, const LogLrs& lrs, const MapperSettings& settings) {
  const Posteriors oracle = Oracle(tour.arrivals, lrs, settings).run();
  const PairEvidence evidence = toEvidence(lrs, settings.max_log_lr);
  Mapper mapper(settings, evidence);
  double least_certain = 1.0;  // the lowest posterior of the best map over the arrivals
  for (std::size_t t = 0; t < tour.arrivals.size(); ++t) {
    mapper.add(tour.arrivals[t]);
    const std::map<Key, double>& want = oracle[t + 1];
    const std::vector<Hypothesis>& hs = mapper.hypotheses();
    ASSERT_EQ(hs.size(), want.size()) << "arrival " << t;
    std::set<Key> seen;
    for (const Hypothesis& h : hs) {
      const Key key{h.place, h.code};
      ASSERT_TRUE(seen.insert(key).second) << "arrival " << t << ": a map held twice";
      const auto it = want.find(key);
      ASSERT_NE(it, want.end()) << "arrival " << t << ": an inconsistent map is live";
      EXPECT_NEAR(std::exp(h.log_posterior), std::exp(it->second), 1e-9) << "arrival " << t;
      if (it->second > -100.0) {  // the small factors too, where they are representable
        EXPECT_NEAR(h.log_posterior, it->second, 1e-8) << "arrival " << t;
      }
    }
    const std::vector<int> truth = truthMap(tour, t + 1).first;
    ASSERT_TRUE(std::any_of(want.begin(), want.end(),
                            [&](const auto& m) { return m.first.first == truth; }))
        << "arrival " << t << ": the true map is inconsistent";
    double best = -1e300;
    for (const auto& [key, lp] : want) best = std::max(best, lp);
    least_certain = std::min(least_certain, std::exp(best));
  }
  // Somewhere the posterior is spread over several maps, or the comparison would be of a
  // near-certain map and negligible ones only.
  EXPECT_LT(least_certain, 0.99);
}

TEST(MapperOracle, OnePillarPairExactPosteriorWithHeadings) {
  const Tour tour = onePillarPairTour();
  expectMatchesOracle(tour, noisyEvidence(tour, 11), exhaustive(exactSensing()));
}

TEST(MapperOracle, OnePillarPairExactPosteriorWithoutHeadings) {
  const Tour tour = onePillarPairTour();
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  expectMatchesOracle(tour, noisyEvidence(tour, 12), s);
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithHeadings) {
  const Tour tour = twoByTwoTour();
  expectMatchesOracle(tour, noisyEvidence(tour, 21), exhaustive(exactSensing()));
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithoutHeadings) {
  const Tour tour = twoByTwoTour();
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  expectMatchesOracle(tour, noisyEvidence(tour, 22), s);
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithAnUnknownExit) {
  // A sensing gap: the corridor left by is unknown at arrival 5, so no edge is recorded and
  // arrival 5 is no longer forced along the known corridor.
  Tour tour = twoByTwoTour();
  tour.arrivals[5].previous_exit = -1;
  expectMatchesOracle(tour, noisyEvidence(tour, 23), exhaustive(exactSensing()));
}

TEST(MapperOracle, OnePillarPairExactPosteriorWithManyUnknownExits) {
  const Tour tour = sparseExitTour();
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  expectMatchesOracle(tour, noisyEvidence(tour, 13), s);
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithAHiddenExit) {
  const Tour tour = hiddenExitTour();
  expectMatchesOracle(tour, noisyEvidence(tour, 24), exhaustive(withSensing(exactSensing())));
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithAPlaceThatGrows) {
  const Tour tour = grownPlaceTour();
  MapperSettings s = exhaustive(withSensing(exactSensing()));
  s.heading_sigma = 0.0;
  expectMatchesOracle(tour, noisyEvidence(tour, 25), s);
}

TEST(MapperOracle, OnePillarPairExactPosteriorWithAPhantomExit) {
  const Tour tour = phantomExitTour();
  expectMatchesOracle(tour, noisyEvidence(tour, 14), exhaustive(withSensing(exactSensing())));
}

TEST(MapperOracle, TwoByTwoExactPosteriorWithTheLoopGeometry) {
  const Tour tour = hiddenExitTour();
  MapperSettings s = exhaustive(withSensing(exactSensing()));
  s.loop_sigma_rel = 0.05;
  s.loop_sigma_min = 2.0;
  expectMatchesOracle(tour, noisyEvidence(tour, 26), s);
}

TEST(MapperOracle, OnePillarPairExactPosteriorWithCorridorErrors) {
  // Every map is possible, the ones that contradict a known corridor at the error rate; the
  // tour is cut short, as every option now branches.
  Tour tour = onePillarPairTour();
  tour.arrivals.resize(8);
  MapperSettings s = exhaustive(exactSensing());
  s.corridor_error_rate = 1e-3;
  expectMatchesOracle(tour, noisyEvidence(tour, 15), s);
}

TEST(MapperOracle, WithExactSensingEachFaultContradictsTheTruth) {
  // With exact sensing each fault contradicts the true map: no live map has its partition.
  for (const Tour& tour : {hiddenExitTour(), grownPlaceTour(), phantomExitTour()}) {
    const MapperSettings s = exhaustive(exactSensing());
    const Posteriors oracle = Oracle(tour.arrivals, noisyEvidence(tour, 3), s).run();
    const std::vector<int> truth = truthMap(tour, tour.arrivals.size()).first;
    const std::map<Key, double>& maps = oracle.back();
    EXPECT_FALSE(std::any_of(maps.begin(), maps.end(),
                             [&](const auto& m) { return m.first.first == truth; }));
  }
}

TEST(MapperOracle, ToursRevisitJunctionsWithOtherRotations) {
  // The tours are only a test of the rotations if some revisit's corridors are sorted from
  // a different corridor than the first visit's.
  for (const Tour& tour : {onePillarPairTour(), twoByTwoTour()}) {
    const Key truth = truthMap(tour, tour.arrivals.size());
    EXPECT_NE(std::count(truth.second.begin(), truth.second.end(), 0),
              static_cast<long>(truth.second.size()));
    EXPECT_LT(*std::max_element(truth.first.begin(), truth.first.end()) + 1,
              static_cast<int>(truth.first.size()));
  }
}

TEST(MapperOracle, HypothesesBestFirstAndNormalised) {
  // Without headings and with few edges, rotations of one place tie exactly: the smaller
  // (place, rotation) sequence must come first.
  const Tour tour = sparseExitTour();
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  const PairEvidence evidence = toEvidence(noisyEvidence(tour, 13), s.max_log_lr);
  Mapper mapper(s, evidence);
  int ties = 0;
  for (const Arrival& a : tour.arrivals) {
    mapper.add(a);
    const std::vector<Hypothesis>& hs = mapper.hypotheses();
    double sum = 0.0;
    for (std::size_t i = 0; i < hs.size(); ++i) {
      sum += std::exp(hs[i].log_posterior);
      if (i == 0) continue;
      const Hypothesis &before = hs[i - 1], &h = hs[i];
      EXPECT_GE(before.log_posterior, h.log_posterior);
      if (before.log_posterior == h.log_posterior) {
        ++ties;
        EXPECT_LT(Key(before.place, before.code), Key(h.place, h.code));
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  EXPECT_GT(ties, 0);
}

// ---------------------------------------------------------------------------------------
// The rules, one at a time, on hand-made arrivals.

Arrival arrival(int id, std::vector<double> headings, int entry, int previous_exit = -1,
                double length = 20.0, double turn = 0.0, double odometer = 0.0) {
  Arrival a;
  a.id = id;
  a.degree = static_cast<int>(headings.size());
  a.headings = std::move(headings);
  a.entry = entry;
  a.previous_exit = previous_exit;
  a.length = length;
  a.turn = turn;
  a.odometer = odometer;
  return a;
}

std::set<Key> liveMaps(const Mapper& m) {
  std::set<Key> out;
  for (const Hypothesis& h : m.hypotheses()) out.insert({h.place, h.code});
  return out;
}

TEST(MapperRules, AKnownCorridorForcesPlaceAndCorridor) {
  // Arrival 1 leaves arrival 0 by corridor 2; arrival 2 drives straight back along it, so
  // the end left by is known to lead to place 0's corridor 2 in every hypothesis. The
  // matcher says the opposite as loudly as it can: it has no say against an edge.
  PairEvidence evidence;
  evidence.set(3, 2, 13.0);
  evidence.set(3, 1, -13.0);
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  m.add(arrival(1, {-1.5, 0.0, 1.6}, 0));
  m.add(arrival(2, {-1.6, 0.05, 1.55}, 1, 2, 20.0, 0.1, 20.0));
  // Rotation 1 would make arrival 1 enter by the corridor it just left by (E == X).
  EXPECT_EQ(liveMaps(m), (std::set<Key>{{{0, 1}, {0, 0}}, {{0, 0}, {0, 0}}, {{0, 0}, {0, 2}}}));
  const StepReport rep = m.add(arrival(3, {-1.55, 0.02, 1.58}, 0, 1, 20.4, -0.1, 40.4));
  // Place 0 with (entry 0 + r) mod 3 == 2 only: no new place, no other place or corridor.
  EXPECT_EQ(
      liveMaps(m),
      (std::set<Key>{{{0, 1, 0}, {0, 0, 2}}, {{0, 0, 0}, {0, 0, 2}}, {{0, 0, 0}, {0, 2, 2}}}));
  EXPECT_FALSE(rep.edge_dropped);
  EXPECT_EQ(rep.branches, 3);
  // Of each parent's M + 1 options (new place included) all but one are contradictions.
  EXPECT_EQ(rep.contradictions, (6 + 1 - 1) + 2 * (3 + 1 - 1));
}

TEST(MapperRules, AContradictionEverywhereDropsTheEdge) {
  // As above, but the junction driven back to is sensed with 4 corridors: the known
  // corridor leads to a place of degree 3 in every hypothesis, and a new place is not
  // allowed at its end. The corridor left by is forgotten for this arrival instead.
  const PairEvidence evidence;
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  m.add(arrival(1, {-1.5, 0.0, 1.6}, 0));
  m.add(arrival(2, {-1.6, 0.05, 1.55}, 1, 2, 20.0, 0.1, 20.0));
  std::map<Key, double> before;
  for (const Hypothesis& h : m.hypotheses()) before[{h.place, h.code}] = h.log_posterior;
  const StepReport rep = m.add(arrival(3, {-3.0, -1.5, 0.0, 1.6}, 0, 1, 20.4, -0.1, 40.4));
  EXPECT_TRUE(rep.edge_dropped);
  EXPECT_EQ(m.arrivals().back().previous_exit, -1);
  // Each parent gets the only option left, a new place (factor 1: no place of degree 4).
  ASSERT_EQ(m.hypotheses().size(), before.size());
  for (const Hypothesis& h : m.hypotheses()) {
    const int places = *std::max_element(h.place.begin(), h.place.end() - 1) + 1;
    EXPECT_EQ(h.place.back(), places);
    const Key parent{{h.place.begin(), h.place.end() - 1},
                     {h.code.begin(), h.code.end() - 1}};
    ASSERT_TRUE(before.count(parent));
    EXPECT_NEAR(h.log_posterior, before.at(parent), 1e-12);
  }
}

TEST(MapperRules, ADegreeMismatchNeverMergesWithExactSensing) {
  const std::vector<Arrival> arrivals = {
      arrival(1, {-2.0, 0.1, 2.2}, 0), arrival(2, {-3.0, -1.4, 0.2, 1.7}, 1),
      arrival(3, {-2.1, 0.0, 2.1}, 2), arrival(4, {-2.9, -1.3, 0.1, 1.6}, 3)};
  PairEvidence evidence;
  for (int i = 2; i <= 4; ++i)
    for (int j = 1; j < i; ++j) evidence.set(i, j, 13.8);  // "the same place", every pair
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  for (const Arrival& a : arrivals) m.add(a);
  // Per degree: the second arrival is new or one of d rotations: 4 x 5 maps.
  EXPECT_EQ(m.hypotheses().size(), 20u);
  for (const Hypothesis& h : m.hypotheses())
    for (std::size_t t = 0; t < arrivals.size(); ++t)
      for (std::size_t u = 0; u < t; ++u)
        if (h.place[t] == h.place[u]) {
          EXPECT_EQ(arrivals[t].degree, arrivals[u].degree) << t << " and " << u;
        }
}

TEST(MapperRules, ADegreeMismatchMergesAtItsSensingCost) {
  // A place of 3 corridors and an arrival that sees 4: 12 explanations of one corridor new to
  // the place, each of probability (1 - h)^3 f / (Z 12). Eq. 1 normalises over what the
  // places explain, so with no other evidence each merge gets (1 - pi_new) / 12 whatever the
  // rates, and the new place pi_new.
  const PairEvidence evidence;
  MapperSettings s = exhaustive(withSensing(exactSensing()));
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  m.add(arrival(1, {-2.0, 0.1, 2.2}, 0));
  m.add(arrival(2, {-3.0, -1.4, 0.2, 1.7}, 1));
  ASSERT_EQ(m.hypotheses().size(), 13u);
  for (const Hypothesis& h : m.hypotheses()) {
    const double want = h.place[1] == 1 ? s.new_place_prior : (1.0 - s.new_place_prior) / 12.0;
    EXPECT_NEAR(std::exp(h.log_posterior), want, 1e-12);
    if (h.place[1] == 0) {
      EXPECT_EQ(h.places[0].degree(), 4);  // the place grew
    }
  }
  // A third arrival of degree 3 at a grown place: one corridor hidden, at the sensing cost.
  const double h = s.sensing.hidden_exit_rate, f = s.sensing.phantom_exit_rate;
  const double z4 = std::pow(1 - h, 4) * (1 - f) + 4 * h * std::pow(1 - h, 3) * (1 - f) +
                    std::pow(1 - h, 4) * f;
  EXPECT_NEAR(std::exp(logSeenDegree(4, 3, s.sensing)), 4 * h * std::pow(1 - h, 3) * (1 - f) / z4,
              1e-12);
}

TEST(MapperSensing, ExplanationsSumToTheSeenDegree) {
  SensingModel m;
  m.hidden_exit_rate = 0.07;
  m.phantom_exit_rate = 0.02;
  for (int n = 1; n <= 5; ++n) {
    double total = 0.0;
    for (int d = 1; d <= 6; ++d) {
      double sum = 0.0;
      std::set<std::vector<int>> distinct;
      const std::vector<int> order = [&] {
        std::vector<int> o;
        for (int k = n - 1; k >= 0; --k) o.push_back(k);  // ids in any order
        return o;
      }();
      for (const Explanation& e : explanations(n, d, m)) {
        sum += std::exp(e.log_probability);
        EXPECT_EQ(Explanation::fromCode(e.code()).code(), e.code());
        const std::vector<int> ids = corridorIds(e, order, d, n);
        EXPECT_TRUE(distinct.insert(ids).second) << "two explanations, one correspondence";
        // The corridors in the order after it, read from the arrival's, rise but once.
        const std::vector<int> after = orderAfter(e, order, n);
        std::vector<int> pos;
        for (const int id : ids)
          pos.push_back(static_cast<int>(std::find(after.begin(), after.end(), id) - after.begin()));
        int descents = 0;
        for (int k = 0; k < d; ++k) descents += pos[(k + 1) % d] < pos[k];
        if (d >= 2) {
          EXPECT_EQ(descents, 1) << "n " << n << " d " << d;
        }
      }
      const double want = std::exp(logSeenDegree(n, d, m));
      EXPECT_NEAR(sum, want, 1e-12) << "n " << n << " d " << d;
      EXPECT_EQ(want > 0.0, std::abs(n - d) <= 1 && !(d == n - 1 && n < 2));
      total += sum;
    }
    EXPECT_NEAR(total, 1.0, 1e-12) << "n " << n;
  }
  m.max_errors = 0;
  EXPECT_TRUE(explanations(3, 4, m).empty());
  EXPECT_EQ(explanations(3, 3, m).size(), 3u);
}

TEST(MapperSensing, CalibrationCountsHiddenAndPhantomExits) {
  // 4 observations of 14 true corridors: one 4-way seen as 3 (one hidden), one 3-way seen as
  // 4 (one phantom); a pair without truth is not counted.
  const SensingModel m = calibrateSensing({{4, 4}, {4, 3}, {3, 4}, {3, 3}, {0, 3}}, 1);
  EXPECT_NEAR(m.hidden_exit_rate, 1.5 / 15.0, 1e-15);
  EXPECT_NEAR(m.phantom_exit_rate, 1.5 / 5.0, 1e-15);
  const SensingModel none = calibrateSensing({}, 1);
  EXPECT_EQ(none.hidden_exit_rate, 0.0);
  EXPECT_EQ(none.phantom_exit_rate, 0.0);
}

TEST(MapperSensing, UncalibratedRatesAreRefused) {
  const PairEvidence evidence;
  EXPECT_THROW(Mapper(defaultMapperSettings(), evidence), std::invalid_argument);
}

TEST(MapperGeometry, TheLoopResidualRejectsAnAliasedQuotient) {
  // No matcher, pillars all alike: the corridors' odometry and headings leave maps that merge
  // two junctions of one degree (an aliased quotient of the grid) within a factor of 100 of the
  // true map. The loops those merges close do not close in the odometry frame.
  const Tour tour = uniformTwoByTwoTour();
  const std::vector<int> truth = truthMap(tour, tour.arrivals.size()).first;
  const PairEvidence none;
  const auto final = [&](const MapperSettings& s) {
    Mapper m(s, none);
    for (const Arrival& a : tour.arrivals) m.add(a);
    std::pair<double, double> out{0.0, 0.0};  // (the truth's posterior, the best quotient's)
    for (const Hypothesis& h : m.hypotheses()) {
      bool quotient = false;  // two junctions in one place
      for (std::size_t t = 0; t < h.place.size(); ++t)
        for (std::size_t u = 0; u < t; ++u)
          quotient |= h.place[t] == h.place[u] && tour.junction[t] != tour.junction[u];
      if (h.place == truth) out.first += std::exp(h.log_posterior);
      if (quotient) out.second = std::max(out.second, std::exp(h.log_posterior));
    }
    return out;
  };
  MapperSettings s = exhaustive(exactSensing());
  const auto [truth_without, quotient_without] = final(s);
  EXPECT_GT(quotient_without, 1e-2 * truth_without);
  s.loop_sigma_rel = 0.02;
  const auto [truth_with, quotient_with] = final(s);
  EXPECT_GT(truth_with, 0.99);
  EXPECT_LT(quotient_with, 1e-6 * truth_with);
}

TEST(MapperGeometry, LoopDriftIsLearntFromConsecutiveVisits) {
  std::vector<Arrival> as(4);
  const std::vector<int> junction = {7, 8, 7, 7};
  const double odometer[] = {0, 30, 100, 102}, x[] = {0, 30, 3, 3.2};
  for (int k = 0; k < 4; ++k) as[k].odometer = odometer[k], as[k].position = {x[k], 0.0};
  const std::vector<LoopSample> loops = loopSamples(as, junction);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_NEAR(loops[0].residual, 3.0, 1e-12);
  EXPECT_NEAR(loops[0].path, 100.0, 1e-12);
  // The 2 m loop is too short to learn from: rel^2 = (3 / 100)^2 / 2.
  EXPECT_NEAR(calibrateLoopDrift(loops, 10.0), 0.03 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(calibrateLoopDrift({}, 10.0), 0.0);
}

TEST(MapperRules, APerfectMatcherPutsTheTruthOnTop) {
  const Tour tour = twoByTwoTour();
  MapperSettings s = exactSensing();
  s.max_log_lr = 30.0;
  const PairEvidence evidence = toEvidence(perfectEvidence(tour, 30.0), 30.0);
  Mapper m(s, evidence);
  for (std::size_t t = 0; t < tour.arrivals.size(); ++t) {
    m.add(tour.arrivals[t]);
    const Hypothesis& top = m.hypotheses().front();
    const Key truth = truthMap(tour, t + 1);
    EXPECT_EQ(canonical(top.place), truth.first) << "arrival " << t;
    EXPECT_EQ(top.code, truth.second) << "arrival " << t;
    EXPECT_GT(std::exp(top.log_posterior), 1.0 - 1e-6) << "arrival " << t;
  }
}

TEST(MapperRules, NoEvidenceGivesThePriorAlone) {
  // No edges (no corridor left by is known), no headings, no matcher: only eq. 1 remains.
  // Its options at each arrival sum to one (pi_new + M (1 - pi_new) / M), so the product of
  // a map's factors is already its posterior.
  const std::vector<Arrival> arrivals = {
      arrival(1, {-2.0, 0.1, 2.2}, 0), arrival(2, {-2.1, 0.0, 2.1}, 1), arrival(3, {-1.5, 0.0}, 0),
      arrival(4, {-2.0, 0.2, 2.0}, 2), arrival(5, {-1.6, 0.1}, 1)};
  const PairEvidence evidence;
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  for (const Arrival& a : arrivals) m.add(a);
  // Degree 3: 1 x (1 + 3) partial maps, then new (1) or a rotation of either place (6) after
  // a split, or new (1) or a rotation (3) after a merge: 7 + 3 x 4 = 19. Degree 2: 1 + 2.
  EXPECT_EQ(m.hypotheses().size(), 19u * 3u);
  const double pi = s.new_place_prior, q = 1.0 - pi;
  const std::map<Key, double> want = {
      {{{0, 1, 2, 3, 4}, {0, 0, 0, 0, 0}}, pi * pi * pi},  // M = 3, 6, 2 at arrivals 1, 3, 4
      {{{0, 0, 1, 0, 1}, {0, 1, 0, 2, 1}}, (q / 3) * (q / 3) * (q / 2)},
      {{{0, 1, 2, 0, 2}, {0, 0, 0, 1, 0}}, pi * (q / 6) * (q / 2)},
      {{{0, 1, 2, 1, 3}, {0, 0, 0, 2, 0}}, pi * (q / 6) * pi}};
  for (const auto& [key, p] : want) {
    const auto it = std::find_if(
        m.hypotheses().begin(), m.hypotheses().end(),
        [&](const Hypothesis& h) { return h.place == key.first && h.code == key.second; });
    ASSERT_NE(it, m.hypotheses().end());
    EXPECT_NEAR(std::exp(it->log_posterior), p, 1e-12);
  }
}

TEST(MapperRules, EvidenceIsClampedToTheSettingsMaxLogLr) {
  // The README's eq. 4 clamps each log LR to +-max_log_lr of the settings; this evidence
  // was built without a clamp of its own.
  PairEvidence evidence;
  evidence.set(2, 1, 50.0);
  MapperSettings s = exhaustive(exactSensing());
  s.heading_sigma = 0.0;
  Mapper m(s, evidence);
  m.add(arrival(1, {-2.0, 0.1, 2.2}, 0));
  m.add(arrival(2, {-2.1, 0.0, 2.1}, 1));
  const double pi = s.new_place_prior;
  const double p_new = pi / (pi + 3.0 * (1.0 - pi) / 3.0 * std::exp(s.max_log_lr));
  for (const Hypothesis& h : m.hypotheses())
    if (h.place == std::vector<int>{0, 1}) {
      EXPECT_NEAR(h.log_posterior, std::log(p_new), 1e-9);
    }
}

/// Runs `pruned` and an exhaustive twin side by side; at the first arrival where pruning
/// bites (before it the two are identical), the survivors are the twin's best, renormalised.
void expectPrunedToBest(const MapperSettings& settings, bool by_ratio) {
  const Tour tour = sparseExitTour();
  const PairEvidence evidence = toEvidence(noisyEvidence(tour, 13), settings.max_log_lr);
  Mapper pruned(settings, evidence), full(exhaustive(settings), evidence);
  bool bitten = false;
  for (const Arrival& a : tour.arrivals) {
    const StepReport rep = pruned.add(a);
    full.add(a);
    const std::vector<Hypothesis>& hs = pruned.hypotheses();
    EXPECT_EQ(rep.live, static_cast<int>(hs.size()));
    EXPECT_LE(static_cast<int>(hs.size()), settings.max_hypotheses);
    double sum = 0.0;
    for (const Hypothesis& h : hs) {
      sum += std::exp(h.log_posterior);
      EXPECT_GE(h.log_posterior, hs.front().log_posterior + std::log(settings.prune_ratio) - 1e-12);
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    if (bitten || hs.size() == full.hypotheses().size()) continue;
    bitten = true;
    EXPECT_GT(by_ratio ? rep.pruned_ratio : rep.pruned_count, 0);
    double kept = 0.0;  // the twin's mass on the survivors
    for (std::size_t i = 0; i < hs.size(); ++i)
      kept += std::exp(full.hypotheses()[i].log_posterior);
    for (std::size_t i = 0; i < hs.size(); ++i) {
      const Hypothesis& f = full.hypotheses()[i];
      EXPECT_EQ(hs[i].place, f.place);
      EXPECT_EQ(hs[i].code, f.code);
      EXPECT_NEAR(hs[i].log_posterior, f.log_posterior - std::log(kept), 1e-10);
    }
    if (by_ratio) {  // the best one dropped was below the ratio
      const double floor = full.hypotheses().front().log_posterior + std::log(settings.prune_ratio);
      EXPECT_LT(full.hypotheses()[hs.size()].log_posterior, floor);
    }
  }
  EXPECT_TRUE(bitten);
}

TEST(MapperRules, PruningKeepsAtMostKTheBest) {
  MapperSettings s = exactSensing();
  s.prune_ratio = 0.0;
  s.max_hypotheses = 4;
  expectPrunedToBest(s, false);
}

TEST(MapperRules, PruningDropsBelowTheRatioOfTheBest) {
  MapperSettings s = exhaustive(exactSensing());
  s.prune_ratio = 1e-2;
  expectPrunedToBest(s, true);
}

/// The floor of `branches` (what lets the mapper skip branches that cannot be among its K
/// best): with the floor at any branch's factor, that branch and every branch at least as
/// good are still returned, with the same factors, and only worse ones are left out. Over
/// every live map of an exhaustive run of the hidden-exit tour, sensing model and geometry on.
TEST(MapperRules, TheFloorLeavesOutOnlyBranchesBelowIt) {
  const Tour tour = hiddenExitTour();
  MapperSettings s = exhaustive(withSensing(exactSensing()));
  s.loop_sigma_rel = 0.05;
  const PairEvidence evidence = toEvidence(noisyEvidence(tour, 26), s.max_log_lr);
  Mapper mapper(s, evidence);
  std::vector<Arrival> seen;
  int left_out = 0;
  for (std::size_t t = 0; t < tour.arrivals.size(); ++t) {
    seen.push_back(tour.arrivals[t]);
    for (const Hypothesis& h : mapper.hypotheses()) {
      BranchCounts all_n;
      const std::vector<Branch> all = branches(h, seen, t, evidence, s, &all_n);
      ASSERT_EQ(all_n.below_floor, 0);
      for (const Branch& f : all) {
        BranchCounts n;
        const std::vector<Branch> kept = branches(h, seen, t, evidence, s, &n, f.logFactor());
        ASSERT_EQ(n.options, all_n.options);
        ASSERT_EQ(kept.size() + static_cast<std::size_t>(n.below_floor), all.size());
        left_out += n.below_floor;
        for (const Branch& b : all) {
          const bool in = std::any_of(kept.begin(), kept.end(), [&](const Branch& k) {
            return k.place == b.place && k.code == b.code &&
                   k.corridor_error == b.corridor_error && k.logFactor() == b.logFactor();
          });
          if (b.logFactor() >= f.logFactor()) {
            ASSERT_TRUE(in) << "arrival " << t;
          }
        }
      }
    }
    mapper.add(tour.arrivals[t]);
  }
  EXPECT_GT(left_out, 0);  // the floor did leave branches out
}

TEST(MapperRules, SameInputSameHypotheses) {
  const Tour tour = sparseExitTour();
  const LogLrs lrs = noisyEvidence(tour, 31);
  const MapperSettings s = exactSensing();
  const PairEvidence e1 = toEvidence(lrs, s.max_log_lr), e2 = toEvidence(lrs, s.max_log_lr);
  Mapper a(s, e1), b(s, e2);
  for (const Arrival& x : tour.arrivals) {
    a.add(x);
    b.add(x);
    ASSERT_EQ(a.hypotheses().size(), b.hypotheses().size());
    for (std::size_t i = 0; i < a.hypotheses().size(); ++i) {
      const Hypothesis &ha = a.hypotheses()[i], &hb = b.hypotheses()[i];
      EXPECT_EQ(ha.place, hb.place);
      EXPECT_EQ(ha.code, hb.code);
      EXPECT_EQ(ha.hash, hb.hash);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(ha.log_posterior),
                std::bit_cast<std::uint64_t>(hb.log_posterior));
    }
  }
}

// ---------------------------------------------------------------------------------------
// Arrivals from the sensed stops and the odometry.

/// The robot approaches stop 0 from the south, drives east 10 m and north 6 m to stop 1,
/// then west 6 m to stop 2, at 1 m/s, sampled every 0.5 s (the corner is a sample).
std::vector<OdometrySample> lShapedOdometry() {
  std::vector<OdometrySample> odo;
  auto add = [&](double t, double x, double y, double yaw) {
    odo.push_back({t, Eigen::Vector3d(x, y, yaw)});
  };
  for (int i = -10; i < 0; ++i) add(0.5 * i, 0.0, 0.5 * i, kPi / 2);
  for (int i = 0; i <= 20; ++i) add(0.5 * i, 0.5 * i, 0.0, 0.0);
  for (int i = 1; i <= 12; ++i) add(10.0 + 0.5 * i, 10.0, 0.5 * i, kPi / 2);
  for (int i = 1; i <= 12; ++i) add(16.0 + 0.5 * i, 10.0 - 0.5 * i, 6.0, kPi);
  return odo;
}

SensedStop stop(int id, double time, Eigen::Vector3d odom, Eigen::Vector2d node,
                std::vector<double> odom_headings, double arrival_heading) {
  SensedStop s;
  s.id = id;
  s.degree = static_cast<int>(odom_headings.size());
  s.time = time;
  s.odom_local = odom;
  s.node_local = node;
  for (const double h : odom_headings) s.headings_local.push_back(h - odom.z());  // stop frame
  s.arrival_heading = arrival_heading;
  return s;
}

/// Stop 0: a T (north, east, south) at the origin; stop 1: a T (east, west, south) at
/// (10, 6) with its node 0.8 m off the robot; stop 2: a corner (east, south) at (4, 6).
std::vector<SensedStop> lShapedStops() {
  return {stop(5, 0.0, {0.0, 0.0, 0.3}, {0.0, 0.0}, {kPi / 2, 0.0, -kPi / 2}, kPi / 2),
          stop(9, 16.0, {10.0, 6.0, -2.0}, {0.8, 0.0}, {0.02, kPi - 0.05, -kPi / 2}, kPi / 2),
          stop(12, 22.0, {4.0, 6.0, 0.0}, {0.0, 0.0}, {0.01, -kPi / 2 + 0.01}, kPi)};
}

void expectHeadings(const Arrival& a, const std::vector<double>& want) {
  ASSERT_EQ(a.headings.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(a.headings[k], want[k], 1e-12) << k;
}

TEST(MapperArrivals, AnLShapedDriveBetweenStops) {
  const std::vector<Arrival> as = arrivalsFromOdometry(lShapedStops(), lShapedOdometry(), 3.0);
  ASSERT_EQ(as.size(), 3u);
  // Headings in the odometry frame, counter-clockwise from -pi.
  expectHeadings(as[0], {-kPi / 2, 0.0, kPi / 2});
  expectHeadings(as[1], {-kPi / 2, 0.02, kPi - 0.05});
  expectHeadings(as[2], {-kPi / 2 + 0.01, 0.01});
  EXPECT_EQ(as[0].id, 5);
  EXPECT_EQ(as[0].degree, 3);
  EXPECT_EQ(as[0].entry, 0);  // arrived moving north: along the south corridor
  EXPECT_EQ(as[0].previous_exit, -1);
  EXPECT_DOUBLE_EQ(as[0].odometer, 0.0);
  // Stop 0 -> 1: left east (3 m out the path is due east), arrived moving north.
  EXPECT_EQ(as[1].entry, 0);
  EXPECT_EQ(as[1].previous_exit, 1);
  EXPECT_NEAR(as[1].length, 16.0, 1e-6);  // 10 + 6; the approach to stop 0 does not count
  EXPECT_NEAR(as[1].turn, kPi / 2, 1e-12);
  EXPECT_NEAR(as[1].odometer, 16.0, 1e-6);
  // Stop 1 -> 2: departure measured from stop 1's node, to the first sample 3 m from it.
  const Eigen::Vector2d node(10.0 + 0.8 * std::cos(-2.0), 6.0 + 0.8 * std::sin(-2.0));
  ASSERT_LT((Eigen::Vector2d(7.0, 6.0) - node).norm(), 3.0);
  ASSERT_GE((Eigen::Vector2d(6.5, 6.0) - node).norm(), 3.0);
  const double departure = std::atan2(6.0 - node.y(), 6.5 - node.x());
  EXPECT_EQ(as[2].entry, 1);          // arrived moving west: along the east corridor
  EXPECT_EQ(as[2].previous_exit, 2);  // stop 1's west corridor
  // The corridor: the circle's 3 m plus the path from the way out (6.5, 6) to the stop (4, 6);
  // the path inside the circle is the junction's.
  EXPECT_NEAR(as[2].length, 3.0 + 2.5, 1e-6);
  EXPECT_NEAR(as[2].turn, wrap(kPi - departure), 1e-12);
  EXPECT_NEAR(as[2].odometer, 22.0, 1e-6);
}

TEST(MapperArrivals, AThreePointTurnAtTheJunctionIsNotTheWayOut) {
  // From stop 0 at the origin the robot first drives 4 m north (out of the 3 m circle), backs
  // to the node, then leaves east for 12 m to stop 1.
  std::vector<OdometrySample> odo;
  double t = 0.0;
  for (int i = 0; i <= 8; ++i) odo.push_back({t += 0.5, Eigen::Vector3d(0.0, 0.5 * i, kPi / 2)});
  for (int i = 7; i >= 0; --i) odo.push_back({t += 0.5, Eigen::Vector3d(0.0, 0.5 * i, kPi / 2)});
  for (int i = 1; i <= 24; ++i) odo.push_back({t += 0.5, Eigen::Vector3d(0.5 * i, 0.0, 0.0)});
  const std::vector<SensedStop> stops = {
      stop(1, 0.0, {0.0, 0.0, 0.0}, {0.0, 0.0}, {kPi / 2, 0.0, -kPi / 2}, 0.0),
      stop(2, t, {12.0, 0.0, 0.0}, {0.0, 0.0}, {kPi, kPi / 2}, 0.0)};
  const std::vector<Arrival> as = arrivalsFromOdometry(stops, odo, 3.0);
  EXPECT_EQ(as[1].previous_exit, 1);  // east (headings -pi/2, 0, pi/2), not north
  EXPECT_NEAR(as[1].turn, 0.0, 1e-12);
  EXPECT_NEAR(as[1].length, 12.0, 1e-6);    // 3 + 9: the corridor
  EXPECT_NEAR(as[1].odometer, 20.0, 1e-6);  // 4 + 4 + 12: everything driven
}

TEST(MapperArrivals, ACorridorThatLoopsBackToItsJunction) {
  // From stop 0 at the origin the robot leaves east and drives round a 20 x 10 m block, back
  // into the junction from the north, and stops 1 m north of the node: the corridor left by is
  // the east one, the whole loop is the corridor (the return into the circle is its end).
  std::vector<OdometrySample> odo;
  double t = 0.0;
  for (int i = 1; i <= 40; ++i) odo.push_back({t += 0.5, Eigen::Vector3d(0.5 * i, 0.0, 0.0)});
  for (int i = 1; i <= 20; ++i) odo.push_back({t += 0.5, Eigen::Vector3d(20.0, 0.5 * i, kPi / 2)});
  for (int i = 1; i <= 40; ++i) odo.push_back({t += 0.5, Eigen::Vector3d(20.0 - 0.5 * i, 10.0, kPi)});
  for (int i = 1; i <= 18; ++i)
    odo.push_back({t += 0.5, Eigen::Vector3d(0.0, 10.0 - 0.5 * i, -kPi / 2)});
  const std::vector<double> corridors = {kPi / 2, 0.0, -kPi / 2};
  const std::vector<SensedStop> stops = {
      stop(1, 0.0, {0.0, 0.0, 0.0}, {0.0, 0.0}, corridors, kPi / 2),
      stop(2, t, {0.0, 1.0, -kPi / 2}, {1.0, 0.0}, corridors, -kPi / 2)};
  const std::vector<Arrival> as = arrivalsFromOdometry(stops, odo, 3.0);
  EXPECT_EQ(as[1].previous_exit, 1);  // east (headings -pi/2, 0, pi/2)
  EXPECT_EQ(as[1].entry, 2);          // arrived moving south: along the north corridor
  EXPECT_NEAR(as[1].length, 59.0, 1e-6);  // 3 + the 56 m from the way out to the stop
  EXPECT_NEAR(as[1].turn, -kPi / 2, 1e-12);
  EXPECT_NEAR(as[1].odometer, 59.0, 1e-6);
}

TEST(MapperArrivals, NoSampleFarEnoughLeavesTheExitUnknown) {
  const std::vector<Arrival> as = arrivalsFromOdometry(lShapedStops(), lShapedOdometry(), 50.0);
  ASSERT_EQ(as.size(), 3u);
  EXPECT_EQ(as[1].previous_exit, -1);
  EXPECT_TRUE(std::isnan(as[1].turn));
  EXPECT_NEAR(as[1].length, 16.0, 1e-6);  // the path is still measured
}

TEST(MapperArrivals, BadStopsThrow) {
  std::vector<SensedStop> late = lShapedStops();
  late[2].time = 15.0;
  EXPECT_THROW(arrivalsFromOdometry(late, lShapedOdometry(), 3.0), std::invalid_argument);
  std::vector<SensedStop> miscounted = lShapedStops();
  miscounted[1].degree = 4;
  EXPECT_THROW(arrivalsFromOdometry(miscounted, lShapedOdometry(), 3.0), std::invalid_argument);
}

}  // namespace
}  // namespace mineloop::mapper
