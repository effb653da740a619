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
#include "matcher/node_source.hpp"
#include "matcher/pair_scores.hpp"
#include "matcher/params.hpp"

namespace mineloop::matcher {

/// A named value a matcher computes for each pair: one column of its pairs.csv.
struct FeatureDecl {
  std::string name;                 ///< column name, unit in it (e.g. "radius_diff_m")
  int digits = 6;                   ///< decimals written
  std::vector<std::string> labels;  ///< non-empty: the value indexes these (NaN: empty field)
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
  PairScores pairs;
  std::vector<std::pair<std::string, double>> timing;
};

/// Source positions [first, last) of a data set: the part of its pairs one process of a
/// split run scores (last past the end: to the end).
struct SourceRange {
  std::size_t first = 0;
  std::size_t last = static_cast<std::size_t>(-1);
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
  /// Scores every ordered pair; the same bytes whatever the number of threads. A matcher may
  /// load each record more than once, or hold few at a time.
  virtual ScoreRun scoreAll(const NodeSource& nodes) const = 0;
  /// scoreAll of records in memory.
  ScoreRun scoreAll(const std::vector<NodeRecord>& nodes) const {
    return scoreAll(NodeVector(nodes));
  }
  /// The pairs whose source is in `sources` (i major, j minor): the parts of a split run,
  /// concatenated in order, are scoreAll's pairs, bit for bit. The default scores every pair
  /// and keeps the part; a matcher whose pairs are independent scores only its part.
  virtual ScoreRun scoreSources(const NodeSource& nodes, SourceRange sources) const;
  /// What the trained model's outputs mean as evidence for a mapper (calibration.hpp), from
  /// what train() saw and kept in the model; no degrees before training.
  virtual Calibration calibration() const = 0;
};

/// The stage name of a pair: stages[stage], or "accepted" past the last one.
std::string stageName(const std::vector<std::string>& stages, int stage);

}  // namespace mineloop::matcher
