#pragma once
/// Grading a matcher's scores against the truth: ROC and precision-recall curves with the area
/// under each (the report's Sec. 4.4 figures, beyond the paper's single operating point).
#include <vector>

namespace mineloop::results {

struct CurvePoint {
  double threshold = 0.0;  ///< score at or above which a pair is kept
  double x = 0.0;          ///< ROC: false-positive rate; PR: recall
  double y = 0.0;          ///< ROC: true-positive rate; PR: precision
};

struct RankingCurves {
  std::vector<CurvePoint> roc;  ///< from (0, 0) to (1, 1), one point per distinct score
  std::vector<CurvePoint> pr;   ///< one point per distinct score, recall increasing
  double roc_auc = 0.0;         ///< trapezoids: the probability a match outscores a non-match
                                ///< (ties count one half)
  double pr_auc = 0.0;          ///< average precision: sum of (recall step) x precision
  int positives = 0, negatives = 0;
};

/// Curves of `scores` (higher: more likely a match) against `labels`. Equal scores form one
/// step. With no positive or no negative the curves are empty and the areas 0.
RankingCurves rankingCurves(const std::vector<double>& scores, const std::vector<bool>& labels);

}  // namespace mineloop::results
