#pragma once
/// The mapper graded against the true map: at each arrival, where the true map stands among
/// the live hypotheses and whether the best one placed the arrival right; at the end, the
/// best map's wrong and missed merges and how many arrivals each loop closure took to be
/// settled. The truth (a junction per arrival) is read here only, never by the mapper.
#include <vector>

#include "mapper/mapper.hpp"

namespace mineloop::results {

/// One arrival (every field reproducible; wall time is kept apart).
struct LocalizationRow {
  int arrival = 0, id = 0, degree = 0;
  mapper::StepReport step;
  int truth_rank = 0;            ///< 1-based rank of the best hypothesis with the true
                                 ///< partition; 0 when none is held
  double truth_posterior = 0.0;  ///< sum over the held hypotheses with the true partition
  int top_place = 0;   ///< id of the first arrival of the best map's place of this arrival
  int true_place = 0;  ///< id of the first arrival at its true junction
  bool top_right = false;
  int final_place = 0;  ///< id of the first arrival of its place in the best final map
};

/// A loop closure: an arrival at a junction seen before.
struct ClosureDelay {
  int arrival = 0, id = 0;
  /// The first arrival from which on the best map always places it with exactly its true
  /// earlier visits; -1 when it is wrong at the last arrival.
  int settled_at = -1;
  int delay() const { return settled_at < 0 ? -1 : settled_at - arrival; }
};

struct LocalizationGrade {
  std::vector<LocalizationRow> rows;
  std::vector<ClosureDelay> closures;
  bool truth_on_top = false;
  int truth_rank = 0;  ///< final
  double truth_posterior = 0.0;
  /// Arrival index at which the true map left the hypotheses (-1: never). When
  /// `truth_contradicted_at` is the same arrival, no pruning was to blame: what was sensed
  /// contradicts the true map there (a wrong degree or corridor).
  int truth_lost_at = -1;
  int truth_contradicted_at = -1;
  int false_merges = 0, missed_merges = 0;  ///< pairs of arrivals in the best final map
  int places = 0, true_places = 0;
};

/// Runs `mapper` over `arrivals` (which must be empty of them so far) and grades each step
/// against `junction` (true junction per arrival, same order). `seconds`, when given,
/// receives the wall time of each arrival [s].
LocalizationGrade localizeAndGrade(mapper::Mapper& mapper,
                                   const std::vector<mapper::Arrival>& arrivals,
                                   const std::vector<int>& junction,
                                   std::vector<double>* seconds = nullptr);

/// The arrival at which the true map is first contradicted by what was sensed (no branch of
/// the true partition is consistent), or -1; a true-map search beside the mapper's, keeping
/// the best `width` rotations.
int truthContradictedAt(const std::vector<mapper::Arrival>& arrivals,
                        const std::vector<int>& junction, const mapper::PairEvidence& evidence,
                        const mapper::MapperSettings& settings, int width = 64);

}  // namespace mineloop::results
