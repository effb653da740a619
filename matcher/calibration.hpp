#pragma once
/// How a matcher's output becomes evidence for a mapper: a likelihood ratio
/// LR = p(output | same place) / p(output | different places), learnt on the matcher's
/// training sets. A pair the cascade stopped before scoring carries the ratio of how often
/// training's correct and incorrect pairs stopped at that stage; a scored pair carries its
/// posterior P, converted with the base rate pi it was fitted at (Bayes: the posterior odds
/// are the likelihood ratio times the prior odds, so LR = [P/(1-P)] / [pi/(1-pi)]). A score
/// that is not a probability is first mapped to one by Platt scaling on the training pairs.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace mineloop::matcher {

struct PairScore;

struct StageCounts {
  double correct = 0.0, incorrect = 0.0;  ///< training pairs (weights allowed)
};

struct DegreeCalibration {
  std::vector<StageCounts> stopped;  ///< per stage in [first_compared, scored_from)
  StageCounts scored;                ///< training pairs that reached a score
  /// P(correct) the posterior was fitted at (the classifier's weighted training base rate).
  double base_rate = 0.0;
  bool platt = false;  ///< posterior = 1 / (1 + exp(-(a score + b))); otherwise score is P
  double a = 0.0, b = 0.0;
};

struct Calibration {
  int first_compared = 1;  ///< stages before it (the degree gate) never make a place
  int scored_from = 1;     ///< first stage whose pairs carry a score
  std::map<int, DegreeCalibration> degrees;  ///< by detected degree; 0: any degree
};

/// log LR of one scored pair of observations of detected degree `degree`: +-infinity never;
/// a pair stopped before `first_compared` gives -infinity (different degree, no place).
/// Counts are smoothed by one half per category (Jeffreys): a category training never saw
/// still has a finite ratio. A degree without an entry uses entry 0, else gives 0 (no say).
double logLikelihoodRatio(const Calibration& c, const PairScore& pair, int degree);

/// Platt scaling (Platt 1999): a, b of P = 1 / (1 + exp(-(a s + b))) maximising the
/// likelihood of the labels with Platt's targets (N+ + 1) / (N+ + 2) and 1 / (N- + 2), by
/// Newton's method. Fewer than one pair of each class: a = 0, b = logit of the base rate.
std::pair<double, double> fitPlatt(const std::vector<std::pair<double, bool>>& scored);

/// The calibration of a threshold matcher's training (`scored` at stage `scored_from`; no
/// stage stops a compared pair before its score): Platt on every degree pooled.
Calibration plattCalibration(const std::vector<std::pair<double, bool>>& scored, int scored_from);

/// The calibration of an outside program's scores (`mineloop grade --training-scores`), from
/// its (score, correct) pairs on training mines: a pair scored -inf ("not compared") is stage
/// 0, stopped before its score, with the ratio of how often correct and incorrect training
/// pairs were not compared; a finite score is stage 1, Platt-scaled on the finite training
/// scores. (A -inf pair is never -inf evidence: the mapper's sensing model may still merge it.)
Calibration outsideCalibration(const std::vector<std::pair<double, bool>>& pairs);

nlohmann::json calibrationJson(const Calibration& c);
/// InputError naming `source` and the field.
Calibration calibrationFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace mineloop::matcher
