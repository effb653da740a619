#pragma once
/// One hypothesis of the multi-hypothesis topological mapper: every arrival so far assigned to
/// a place, and the map as an edge-ordered graph (Tully, Kantor, Choset and Werner, IROS
/// 2009): each place has its corridors in cyclic order, and a corridor end may be known to
/// lead to a corridor end of another (or the same) place, with the odometry of that corridor.
/// An arrival joins a place through an explanation of what it saw (mapper/sensing.hpp): its
/// corridors onto the place's, keeping their cyclic order, with an exit hidden or a corridor
/// new to the place at most as the sensing model allows.
#include <cstdint>
#include <limits>
#include <vector>

#include "mapper/arrival.hpp"
#include "mapper/sensing.hpp"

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

/// A place's corridors have ids in order of first sight; `order` is their cyclic order.
struct Place {
  std::vector<int> order;        ///< corridor ids, counter-clockwise
  std::vector<int> members;      ///< arrival indices, in order
  std::vector<double> headings;  ///< [rad] odometry frame, per corridor id, when last seen
  double odometer = 0.0;         ///< [m] at the latest arrival
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [m] odometry frame, latest arrival
  std::vector<Link> links;       ///< per corridor id
  int degree() const { return static_cast<int>(order.size()); }
};

struct Hypothesis {
  std::vector<int> place;  ///< per arrival: the place (numbered in order of first arrival)
  /// per arrival: the explanation's code (Explanation::code; 0 for a place's first arrival,
  /// the rotation when every corridor was seen)
  std::vector<int> code;
  std::vector<Place> places;
  std::vector<int> last_corridors;  ///< the latest arrival's corridors as place corridor ids
  double log_posterior = 0.0;       ///< normalised over the live hypotheses
  std::uint64_t hash = 0;           ///< of (place, code) per arrival: the map, canonical
};

/// One way to extend a hypothesis by an arrival: a new place, or place `place` with the
/// explanation of code `code`, and the log of its factor in the posterior
/// (mapper/README.md, eq. 1-5).
struct Branch {
  int place = -1;  ///< == places.size(): a new place
  int code = 0;  ///< Explanation::code
  /// The corridor left by or arrived by contradicts the map: kept at the corridor error rate
  /// (the robot's corridor was sensed wrong), no edge recorded.
  bool corridor_error = false;
  double log_prior = 0.0, log_sensing = 0.0, log_matcher = 0.0, log_odometry = 0.0,
         log_heading = 0.0, log_geometry = 0.0, log_corridor = 0.0;
  double logFactor() const {
    return log_prior + log_sensing + log_matcher + log_odometry + log_heading + log_geometry +
           log_corridor;
  }
};

class PairEvidence;
struct MapperSettings;

/// What `branches` counted: the (place, explanation) options before any check, and those
/// left out because their factor was surely below the floor.
struct BranchCounts {
  int options = 0;
  int below_floor = 0;
};

/// Every branch of `h` at arrival t that contradicts nothing known: an explanation of what
/// was seen with a non-zero probability, the corridor left by and the corridor arrived by
/// either both unknown ends or already each other's (or kept at the corridor error rate).
/// A branch whose factor is bounded above by less than `log_floor` is left out: its heading
/// term (eq. 5) taken at its maximum, every other term exact. The mapper passes the K-th best
/// weight seen so far, so what is left out could not have been kept.
std::vector<Branch> branches(const Hypothesis& h, const std::vector<Arrival>& arrivals,
                             std::size_t t, const PairEvidence& evidence,
                             const MapperSettings& settings, BranchCounts* counts = nullptr,
                             double log_floor = -std::numeric_limits<double>::infinity());

/// `h` extended by branch `b` at arrival t (log_posterior: h's plus the branch's factor).
Hypothesis extend(const Hypothesis& h, const std::vector<Arrival>& arrivals, std::size_t t,
                  const Branch& b);

}  // namespace mineloop::mapper
