#pragma once
/// The sensing model of the mapper (mapper/README.md, eq. 1): how the corridors an arrival
/// sees map onto the corridors of a place. A place's corridors are in cyclic order; at an
/// arrival each of them is seen, or hidden (a curtain, a parked machine, a corridor the
/// detector missed) with the hidden-exit rate, and the detector adds a corridor that the place
/// did not have (a phantom, or one hidden at every earlier visit) with the phantom rate. An
/// explanation keeps the cyclic order and has at most `max_errors` such differences.
#include <utility>
#include <vector>

namespace mineloop::mapper {

/// Calibrated on the training mines' labelled surveys (calibrateSensing), or set by the
/// scenario keys mapper.hidden_exit_rate and mapper.phantom_exit_rate.
struct SensingModel {
  double hidden_exit_rate = 0.0;   ///< P(a corridor of the place is not seen at an arrival)
  double phantom_exit_rate = 0.0;  ///< P(an arrival sees one corridor the place does not have)
  int max_errors = 1;              ///< 0: exact sensing (a degree mismatch never merges); 1
};

/// One way to put an arrival of degree d onto a place of n corridors (`order`: the place's
/// corridor ids in counter-clockwise order). With `hidden` and `added` both -1 (d == n):
/// arrival corridor k is order[(k + rotation) mod n]. With `hidden` (d == n - 1): the same on
/// `order` without position `hidden`. With `added` (d == n + 1): arrival corridor `added` is
/// new to the place, and the others, taken counter-clockwise from added + 1, are
/// order[(i + rotation) mod n]; the new corridor goes into the order before position
/// `rotation`.
struct Explanation {
  int rotation = 0;
  int hidden = -1;  ///< position in the place's order of the corridor not seen
  int added = -1;   ///< the arrival's corridor that the place did not have
  /// log P(this labelled observation | the place): the sensing likelihood of eq. 1.
  double log_probability = 0.0;
  /// The record of the decision in a hypothesis: rotation + 16 (hidden + 1) + 256 (added + 1),
  /// so that an exact explanation's code is its rotation.
  int code() const { return rotation + 16 * (hidden + 1) + 256 * (added + 1); }
  static Explanation fromCode(int code);  ///< log_probability not set
};

/// log P(seen degree d | n corridors), over the explanations kept (at most `max_errors`
/// differences, renormalised): -inf when none explains d.
double logSeenDegree(int n, int d, const SensingModel& m);

/// Every explanation of an arrival of degree d at a place of n corridors with a non-zero
/// probability, in the order (hidden, added, rotation); their probabilities sum to
/// exp(logSeenDegree(n, d)).
std::vector<Explanation> explanations(int n, int d, const SensingModel& m);

/// The place corridor id of each arrival corridor under `e` (`fresh`: the id a corridor new to
/// the place gets).
std::vector<int> corridorIds(const Explanation& e, const std::vector<int>& order, int d,
                             int fresh);
/// The same into `ids` (resized to d), so that a caller can reuse its storage.
void corridorIds(const Explanation& e, const std::vector<int>& order, int d, int fresh,
                 std::vector<int>& ids);

/// The place's order after `e` (a new corridor inserted as the explanation says).
std::vector<int> orderAfter(const Explanation& e, const std::vector<int>& order, int fresh);

/// Degrees of the training mines' observations: (true degree, detected degree) each.
using DegreePairs = std::vector<std::pair<int, int>>;

/// The rates from labelled surveys (truth read at training only): hidden = the true corridors
/// not seen over all true corridors, phantom = the corridors seen beyond the true degree over
/// the observations, each count smoothed by one half (Jeffreys). With no observation, exact
/// sensing (both 0).
SensingModel calibrateSensing(const DegreePairs& pairs, int max_errors);

}  // namespace mineloop::mapper
