#pragma once
/// radius_only: the floor every matcher must beat. Detected degree and the difference of the
/// Voronoi radii alone (the paper's first two stages, no alignment): score 1 / (1 + |ri - rj|
/// [m]), accepted above the threshold learnt on the training mines.
#include "matcher/registry.hpp"
#include "matcher/threshold_matcher.hpp"

namespace mineloop::matcher {

class RadiusOnlyMatcher : public ThresholdMatcher {
 public:
  explicit RadiusOnlyMatcher(ParamValues params);
  std::vector<FeatureDecl> features() const override;

 protected:
  ScoreRun scorePairs(const std::vector<NodeRecord>& nodes) const override;
};

MatcherInfo radiusOnlyInfo();

}  // namespace mineloop::matcher
