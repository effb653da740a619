#pragma once
/// One hypothesis of the multi-hypothesis topological mapper: every arrival so far assigned to
/// a place, and the map as an edge-ordered graph (Tully, Kantor, Choset and Werner, IROS
/// 2009): each place has its corridors in cyclic order, and a corridor end may be known to
/// lead to a corridor end of another (or the same) place, with the odometry of that corridor.
/// An arrival joins a place through a rotation r: its corridor k is the place's corridor
/// (k + r) mod degree, so the cyclic order is kept.
#include <cstdint>
#include <vector>

#include "mapper/arrival.hpp"

namespace mineloop::mapper {

struct CorridorEnd {
  int place = -1, corridor = -1;
  bool operator==(const CorridorEnd&) const = default;
};

/// What one end of a corridor is known to lead to: `to.place` -1 while unknown.
struct Link {
  CorridorEnd to;
  double length = 0.0;  ///< [m] odometry, as first driven
  double turn = 0.0;    ///< [rad] as driven from this end to `to`
};

struct Place {
  int degree = 0;
  std::vector<int> members;      ///< arrival indices, in order
  std::vector<double> headings;  ///< [rad] odometry frame, per place corridor, latest arrival
  double odometer = 0.0;         ///< [m] at the latest arrival
  std::vector<Link> links;       ///< per place corridor
};

struct Hypothesis {
  std::vector<int> place;     ///< per arrival: the place (numbered in order of first arrival)
  std::vector<int> rotation;  ///< per arrival: r (0 for a place's first arrival)
  std::vector<Place> places;
  double log_posterior = 0.0;  ///< normalised over the live hypotheses
  std::uint64_t hash = 0;      ///< of (place, rotation) per arrival: the map, canonical
};

/// One way to extend a hypothesis by an arrival: a new place, or place `place` with rotation
/// `rotation`, and the log of its factor in the posterior (mapper/README.md, eq. 1-5).
struct Branch {
  int place = -1;  ///< == places.size(): a new place
  int rotation = 0;
  double log_prior = 0.0, log_matcher = 0.0, log_odometry = 0.0, log_heading = 0.0;
  double logFactor() const { return log_prior + log_matcher + log_odometry + log_heading; }
};

class PairEvidence;
struct MapperSettings;

/// Every branch of `h` at arrival `a` (`previous`: the arrival before it, null for the
/// first) that contradicts nothing known: same degree, the corridor left by and the corridor
/// arrived by either both unknown ends or already each other's. `candidates` receives M,
/// the number of (place, rotation) options of the arrival's degree before any check.
std::vector<Branch> branches(const Hypothesis& h, const std::vector<Arrival>& arrivals,
                             std::size_t t, const PairEvidence& evidence,
                             const MapperSettings& settings, int* candidates = nullptr);

/// `h` extended by branch `b` at arrival t (log_posterior: h's plus the branch's factor).
Hypothesis extend(const Hypothesis& h, const std::vector<Arrival>& arrivals, std::size_t t,
                  const Branch& b);

}  // namespace mineloop::mapper
