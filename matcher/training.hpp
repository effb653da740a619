#pragma once
/// Learning the per-degree thresholds and classifiers from labelled data sets (Sec. 4.2-4.5):
/// T_r^d and T_e^d are 1.5 x the largest radius difference and 2D MSE seen in a correct match
/// of degree d; the classifier is fitted on the pairs that pass both thresholds.
#include <utility>
#include <vector>

#include "matcher/compare.hpp"

namespace mineloop::matcher {

/// One data set's nodes with the truth of each ordered pair: correct[i][j] for nodes i, j.
struct LabelledSet {
  std::vector<PreparedNode> nodes;
  std::vector<std::vector<char>> correct;
};

struct TrainingSettings {
  double threshold_factor = 1.5;  ///< T = factor x the largest value in a correct match
  /// T = factor x this quantile of the correct matches' values instead of their largest
  /// (1: the largest, the paper's rule).
  double threshold_quantile = 1.0;
  GaussianFit phi_fit = GaussianFit::kMoments;  ///< the Phi_i's class Gaussians (the paper's)
  LogisticSettings logistic{};
  /// > 0: each degree's acceptance threshold is learnt by leave-one-set-out cross-validation,
  /// the P >= MatchSettings::accept_probability that minimises this x (correct matches missed)
  /// + (incorrect ones kept) over the held-out sets' pairs. 0: the fixed threshold (the
  /// paper's). Needs two training sets or more.
  double cv_missed_cost = 0.0;
};

/// What training saw for one degree.
struct DegreeTrainingReport {
  int degree = 0;
  int pairs = 0, correct = 0;                      ///< ordered pairs of equal degree
  int after_radius = 0, correct_after_radius = 0;  ///< within T_r
  int after_mse2d = 0, correct_after_mse2d = 0;    ///< within T_e: the classifier's data
  int correct_failed_2d = 0;                       ///< correct pairs whose 2D TrICP failed
  double max_correct_radius_diff = 0.0, max_correct_mse2d = 0.0;
  bool logistic_converged = false;
  int logistic_iterations = 0;
  /// Cross-validation (cv_missed_cost > 0): folds run, the held-out pairs that reached the
  /// classifier, and what the learnt threshold kept of them.
  int cv_folds = 0, cv_pairs = 0, cv_correct = 0;
  int cv_kept_incorrect = 0, cv_kept_correct = 0;
};

struct TrainingResult {
  MatcherModel model;
  std::vector<DegreeTrainingReport> degrees;
};

/// The acceptance threshold t >= floor that minimises cost x (correct pairs with P < t) +
/// (incorrect pairs with P >= t) over `scored` (P, correct); the smallest such t (the most
/// recall) on ties. Candidates: floor and every score above it.
double cheapestThreshold(std::vector<std::pair<double, bool>> scored, double cost, double floor);

TrainingResult train(const std::vector<LabelledSet>& sets, const MatchSettings& match,
                     const TrainingSettings& settings = {});

}  // namespace mineloop::matcher
