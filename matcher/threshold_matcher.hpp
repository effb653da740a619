#pragma once
/// The shape every baseline shares: pairs of unequal detected degree are not compared
/// (stage "degree", score -1); every other pair gets a score in [0, 1] from the baseline's own
/// rule, and is accepted when the score reaches a threshold learnt on the training sets (the
/// score of maximum F1 over their pairs of equal degree). A new baseline derives from this
/// class and implements scorePairs(); training, the model file and acceptance come from here.
#include <string>
#include <vector>

#include "matcher/matcher.hpp"

namespace mineloop::matcher {

/// The operating point learnt from scored training pairs (score, correct): the threshold t
/// among the scores that maximises F1 = 2 TP / (2 TP + FP + FN) of "score >= t"; on ties the
/// lowest such t (the most recall). No correct pair: +infinity (nothing accepted).
double maxF1Threshold(std::vector<std::pair<double, bool>> scored);

class ThresholdMatcher : public Matcher {
 public:
  static constexpr double kNotCompared = -1.0;  ///< the score of a pair of unequal degree

  ThresholdMatcher(std::string name, std::string threshold_stage, ParamValues params);
  std::string name() const override { return name_; }
  std::vector<std::string> stages() const override { return {"degree", threshold_stage_}; }
  void train(const std::vector<LabelledNodes>& sets) override;
  nlohmann::json modelJson() const override;
  void loadModel(const nlohmann::json& model, const std::string& source) override;
  using Matcher::scoreAll;
  ScoreRun scoreAll(const NodeSource& nodes) const override;
  Calibration calibration() const override { return calibration_; }

  double threshold() const { return threshold_; }
  const ParamValues& params() const { return params_; }

 protected:
  /// Every ordered pair (by position, i major) with `score` and, for pairs it compared,
  /// stage 1, the transform and the features; pairs of unequal degree: stage 0, score
  /// kNotCompared. `accepted` is set by the caller from the threshold.
  virtual ScoreRun scorePairs(const std::vector<NodeRecord>& nodes) const = 0;

 private:
  std::string name_, threshold_stage_;
  ParamValues params_;
  double threshold_;
  int training_pairs_ = 0, training_correct_ = 0;
  Calibration calibration_;  ///< Platt on the training pairs' scores
};

}  // namespace mineloop::matcher
