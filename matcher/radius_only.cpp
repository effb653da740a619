#include "matcher/radius_only.hpp"

#include <chrono>
#include <cmath>

namespace mineloop::matcher {

RadiusOnlyMatcher::RadiusOnlyMatcher(ParamValues params)
    : ThresholdMatcher("radius_only", "radius", std::move(params)) {}

std::vector<FeatureDecl> RadiusOnlyMatcher::features() const { return {{"radius_diff_m", 6, {}}}; }

ScoreRun RadiusOnlyMatcher::scorePairs(const std::vector<NodeRecord>& nodes) const {
  const auto t0 = std::chrono::steady_clock::now();
  ScoreRun run;
  for (const NodeRecord& a : nodes) {
    for (const NodeRecord& b : nodes) {
      if (&a == &b) continue;
      PairScore p;
      p.i = a.id;
      p.j = b.id;
      const double dr = std::abs(a.radius - b.radius);
      p.features = {dr};
      p.stage = a.degree == b.degree ? 1 : 0;
      p.score = p.stage == 1 ? 1.0 / (1.0 + dr) : kNotCompared;
      run.pairs.push_back(std::move(p));
    }
  }
  run.timing = {{"score", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                              .count()}};
  return run;
}

MatcherInfo radiusOnlyInfo() {
  return {"radius_only",
          "Detected degree and Voronoi-radius difference alone, no alignment: the floor every "
          "matcher must beat",
          {},
          [](const ParamValues& p) { return std::make_unique<RadiusOnlyMatcher>(p); }};
}

}  // namespace mineloop::matcher
