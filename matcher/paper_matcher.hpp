#pragma once
/// The paper's pipeline (Silver, Carsten and Thayer, Sec. 3-4) as a matcher: degree, Voronoi
/// radius, 2D TrICP and its MSE threshold, 3D TrICP, the error vector and the per-degree
/// classifier. Score: P for the pairs that reached the classifier, -1 for the others.
#include "matcher/paper_model.hpp"
#include "matcher/registry.hpp"

namespace mineloop::matcher {

class PaperMatcher : public Matcher {
 public:
  explicit PaperMatcher(const ParamValues& params);
  std::string name() const override { return "paper"; }
  std::vector<std::string> stages() const override;
  std::vector<FeatureDecl> features() const override;
  void train(const std::vector<LabelledNodes>& sets) override;
  nlohmann::json modelJson() const override { return model_json_; }
  void loadModel(const nlohmann::json& model, const std::string& source) override;
  using Matcher::scoreAll;
  ScoreRun scoreAll(const NodeSource& nodes) const override { return scoreSources(nodes, {}); }
  /// Every node is prepared (any may be a target), only the part's pairs are compared.
  ScoreRun scoreSources(const NodeSource& nodes, SourceRange sources) const override;
  /// From the counts training saw per degree (model.json "degrees"): pairs stopped by the
  /// radius and the 2D MSE thresholds, and the classifier's posterior at the weighted base
  /// rate it was fitted at, w c / (w c + n - c) (positive_weight w, Sec. 4.5).
  /// With retrieval, a pair it stopped carries the ratio of the training pairs it stops
  /// (model.json "after_retrieval", counted with the same k on each training mine).
  Calibration calibration() const override;

 private:
  bool retrievalOn() const { return model_.config.retrieval.k > 0; }
  void addRetrievalCounts(const std::vector<LabelledNodes>& sets, const MatcherModel& model);

  PaperModel model_;
  nlohmann::json model_json_;  ///< what training saw and learnt, as model.json holds it
};

/// The stages of the paper's cascade in order, with the retrieval stage when it is on.
std::vector<Stage> paperStages(bool retrieval);
/// A PairResult's stage as an index into paperStages(retrieval) (its size: accepted).
int paperStageIndex(Stage stage, bool retrieval);

/// A PairResult of CompareNodes as the interface's PairScore (features in features()' order).
PairScore toPairScore(const PairResult& pair, bool retrieval = false);

MatcherInfo paperInfo();

}  // namespace mineloop::matcher
