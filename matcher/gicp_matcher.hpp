#pragma once
/// gicp: 3D registration alone, without the paper's error vector and classifier. Each pair of
/// equal degree is aligned by PCL's Generalized-ICP (Segal, Haehnel and Thrun 2009) from the
/// paper's initialisation (Sec. 3.2: the node frames coincide; `start_rotations` yaws about
/// the node), the start of lowest fitness (PCL's getFitnessScore: mean squared distance of
/// the source points to their nearest target points) is kept, and the score is the overlap:
/// the fraction of the thinned source scan within `inlier_distance` of the target after it.
/// Accepted above the threshold of maximum F1 learnt on the training mines.
#include "matcher/registry.hpp"
#include "matcher/threshold_matcher.hpp"

namespace mineloop::matcher {

class GicpMatcher : public ThresholdMatcher {
 public:
  explicit GicpMatcher(ParamValues params);
  /// fitness_m2, overlap, best_start_deg, converged (0/1).
  std::vector<FeatureDecl> features() const override;

 protected:
  ScoreRun scorePairs(const std::vector<NodeRecord>& nodes) const override;
};

MatcherInfo gicpInfo();

}  // namespace mineloop::matcher
