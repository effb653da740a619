#pragma once
/// Grading that does not care which matcher: the funnel of its stages, ROC and PR with their
/// areas, maximum F1, recall at 100 % precision, precision at 100 % recall, Recall@1 per query,
/// the operating point's counts, the error of the estimated transforms and the time per pair.
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "results/funnel.hpp"

#include "matcher/matcher.hpp"
#include "results/curves.hpp"

namespace mineloop::results {

/// The truth grading needs, by position of the observations (never given to a matcher).
struct PairTruth {
  std::vector<int> ids;                    ///< observation id per position
  std::vector<std::vector<char>> correct;  ///< [i][j]: the same junction
  std::vector<int> degree;                 ///< true degree per position (per-degree funnels)
  std::vector<Eigen::Isometry3d> T_world_node;  ///< true node frames; empty when unknown
};

/// The true target node frame from source node frame of positions i, j (p_j = T p_i).
Eigen::Isometry3d trueTransform(const PairTruth& truth, std::size_t i, std::size_t j);


struct OperatingPoint {
  int tp = 0, fp = 0, fn = 0, tn = 0;  ///< accepted true / false, rejected true / false
  double precision = 0.0, recall = 0.0;
};

/// Translation: |t_estimated - t_true| (where the source node lands in the target's frame);
/// rotation: the angle of R_true^T R_estimated.
struct TransformError {
  int pairs = 0;  ///< accepted true matches with an estimated transform
  double translation_median_m = 0.0, translation_p95_m = 0.0;
  double rotation_median_deg = 0.0, rotation_p95_deg = 0.0;
};

struct Grade {
  Funnel funnel;                   ///< "original", then one row per stage of the matcher
  std::map<int, Funnel> per_degree;  ///< by the source's true degree
  RankingCurves curves;            ///< over every ordered pair, by score
  double max_f1 = 0.0, max_f1_threshold = 0.0;
  double recall_at_full_precision = 0.0;  ///< largest recall with no false positive
  double precision_at_full_recall = 0.0;  ///< precision when every true match is kept
  double recall_at_1 = 0.0;  ///< share of queries whose top-scored candidate is a true match
  int queries = 0;           ///< observations with at least one true match
  OperatingPoint operating_point;
  std::optional<TransformError> transform;  ///< when the matcher estimates transforms
  double positive_ratio = 0.0;  ///< positives / negatives: precision depends on it
};

/// Grades `pairs` (each ordered pair of `truth.ids` exactly once, any order; the caller has
/// checked that) against the truth. `stages` names the matcher's cascade (funnel rows). With
/// `transforms_as_written`, each transform is graded as scores.csv holds it
/// (asWrittenInScores), so that grading that file gives the same figures to the last bit.
Grade gradePairs(const matcher::PairScores& pairs, const std::vector<std::string>& stages,
                 const PairTruth& truth, bool transforms_as_written = false);

/// The funnel of pairs that stopped at `stopped` (stage indices, one per pair): "original",
/// then the pairs remaining after each stage.
Funnel funnelOf(const std::vector<int>& stopped, const std::vector<std::string>& stages,
                const std::vector<bool>& labels);

}  // namespace mineloop::results
