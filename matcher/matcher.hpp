#pragma once
/// The node-matcher interface every matcher of the harness implements: the paper's, the
/// baselines and any other. A matcher sees only what the robot sensed (NodeRecord), trains on
/// labelled observations into a model that round-trips through JSON, and scores every ordered
/// pair of observations. Matchers are built by name from the registry (registry.hpp).
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "matcher/calibration.hpp"
#include "matcher/node.hpp"
#include "matcher/params.hpp"

namespace mineloop::matcher {

/// A named value a matcher computes for each pair: one column of its pairs.csv.
struct FeatureDecl {
  std::string name;                 ///< column name, unit in it (e.g. "radius_diff_m")
  int digits = 6;                   ///< decimals written
  std::vector<std::string> labels;  ///< non-empty: the value indexes these (NaN: empty field)
};

/// One ordered pair (source i, target j) as a matcher scored it.
struct PairScore {
  int i = 0, j = 0;       ///< observation ids (source, target)
  double score = 0.0;     ///< higher: more alike
  bool accepted = false;  ///< a match at the matcher's operating point
  /// Index into Matcher::stages() of the stage that stopped the pair; stages().size() when it
  /// passed every stage (for the built-in matchers: exactly the accepted pairs).
  int stage = 0;
  /// Estimated target node frame from source node frame (p_target = T * p_source), if any.
  std::optional<Eigen::Isometry3d> T_target_source;
  std::vector<double> features;  ///< Matcher::features()' order
};

/// One training set: observations and the truth of each ordered pair, correct[i][j] by
/// position in `nodes` (training only; scoring never sees truth).
struct LabelledNodes {
  const std::vector<NodeRecord>* nodes = nullptr;
  const std::vector<std::vector<char>>* correct = nullptr;
};

/// Everything scoreAll gives: every ordered pair (i != j by position, i major, j minor), and
/// the wall time of each of its steps [s] (not reproducible; kept apart from the scores).
struct ScoreRun {
  std::vector<PairScore> pairs;
  std::vector<std::pair<std::string, double>> timing;
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  /// The stages of its cascade, in order; the last one decides acceptance.
  virtual std::vector<std::string> stages() const = 0;
  virtual std::vector<FeatureDecl> features() const = 0;
  /// Learns the model (thresholds, classifiers, operating point) from labelled sets.
  virtual void train(const std::vector<LabelledNodes>& sets) = 0;
  /// The trained model with the settings it was trained with ("format", "matcher", ...).
  virtual nlohmann::json modelJson() const = 0;
  /// Reads what modelJson writes; InputError naming `source` and the field when it is wrong.
  virtual void loadModel(const nlohmann::json& model, const std::string& source) = 0;
  /// Scores every ordered pair; the same bytes whatever the number of threads.
  virtual ScoreRun scoreAll(const std::vector<NodeRecord>& nodes) const = 0;
  /// What the trained model's outputs mean as evidence for a mapper (calibration.hpp), from
  /// what train() saw and kept in the model; no degrees before training.
  virtual Calibration calibration() const = 0;
};

/// The stage name of a pair: stages[stage], or "accepted" past the last one.
std::string stageName(const std::vector<std::string>& stages, int stage);

}  // namespace mineloop::matcher
