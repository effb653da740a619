// The matcher interface: declared parameters, the registry, the paper's model file and its
// PairScore, and the scenario keys built from the declarations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "apps/scenario.hpp"
#include "common/error.hpp"
#include "matcher/paper_matcher.hpp"
#include "matcher/radius_only.hpp"
#include "matcher/registry.hpp"

namespace mineloop::matcher {
namespace {

TEST(MatcherRegistry, EveryBuiltInMatcherPaperFirstAndUnknownNamesListed) {
  std::vector<std::string> names;
  for (const MatcherInfo& m : matcherRegistry()) names.push_back(m.name);
  EXPECT_EQ(names, (std::vector<std::string>{"paper", "scancontext", "gicp", "fpfh_ransac",
                                             "radius_only"}));
  for (const MatcherInfo& m : matcherRegistry()) {
    const auto built = makeMatcher(m.name, ParamValues(m.params));
    EXPECT_EQ(built->name(), m.name);
    EXPECT_FALSE(built->stages().empty());
    std::set<std::string> params;
    for (const ParamDecl& d : m.params) {
      EXPECT_TRUE(params.insert(d.name).second) << m.name << " declares " << d.name << " twice";
      EXPECT_FALSE(d.doc.empty()) << m.name << "." << d.name;
      if (d.type != ParamDecl::Type::kBool) {
        EXPECT_LE(d.lo, d.default_value) << m.name << "." << d.name;
        EXPECT_GE(d.hi, d.default_value) << m.name << "." << d.name;
      }
    }
  }
  try {
    matcherInfo("nope");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: paper, scancontext"), std::string::npos);
  }
}

TEST(MatcherParams, BoundsIntegersAndBooleansAreChecked) {
  const std::vector<ParamDecl> decls = {{"n", ParamDecl::Type::kInt, "", 3, 1, 10, "an int"},
                                        {"x", ParamDecl::Type::kFloat, "m", 0.5, 0, 1, "a float"},
                                        {"b", ParamDecl::Type::kBool, "", 0, 0, 1, "a bool"}};
  ParamValues v(decls);
  EXPECT_EQ(v.getInt("n"), 3);
  EXPECT_DOUBLE_EQ(v.get("x"), 0.5);
  EXPECT_FALSE(v.getBool("b"));
  v.set("n", 10);
  v.set("b", 1);
  EXPECT_EQ(v.getInt("n"), 10);
  EXPECT_TRUE(v.getBool("b"));
  EXPECT_THROW(v.set("n", 11), std::invalid_argument);
  EXPECT_THROW(v.set("n", 2.5), std::invalid_argument);
  EXPECT_THROW(v.set("x", -0.1), std::invalid_argument);
  EXPECT_THROW(v.set("b", 2), std::invalid_argument);
  EXPECT_THROW(v.set("y", 0), std::invalid_argument);
  EXPECT_THROW(v.get("y"), std::out_of_range);
}

/// A trained-looking paper model: one degree with thresholds, Phi and weights.
TrainingResult handMadeTraining() {
  TrainingResult r;
  DegreeModel m;
  m.radius_threshold = 0.25;
  m.mse2d_threshold = 0.02;
  for (int e = 0; e < kErrorElements; ++e)
    m.classifier.phi.push_back({0.1 * e, 0.01 + e, 0.3, 0.2 + e, 40 + e, 400 - e});
  m.classifier.logistic.w = Eigen::VectorXd::LinSpaced(kErrorElements + 1, -2.0, 3.0);
  m.accept_probability = 0.2424;
  r.model.degrees[3] = m;
  DegreeTrainingReport rep;
  rep.degree = 3;
  rep.pairs = 900;
  rep.correct = 60;
  r.degrees.push_back(rep);
  DegreeTrainingReport none;
  none.degree = 4;  // no correct training match: no model
  r.degrees.push_back(none);
  return r;
}

TEST(PaperModel, RoundTripsThroughJson) {
  ParamValues values(paperParams());
  values.set("robust_phi", 1);
  values.set("start_rotations", 6);
  const PaperConfig config = paperConfig(values);
  const nlohmann::json j = paperModelJson(handMadeTraining(), config);
  const PaperModel back = paperModelFromJson(nlohmann::json::parse(j.dump()), "m.json");
  EXPECT_EQ(paperModelJson(handMadeTraining(), back.config), j);
  ASSERT_EQ(back.model.degrees.count(3), 1u);
  EXPECT_EQ(back.model.degrees.count(4), 0u);
  const DegreeModel& d = back.model.degrees.at(3);
  EXPECT_DOUBLE_EQ(d.radius_threshold, 0.25);
  EXPECT_EQ(d.accept_probability.value(), 0.2424);
  EXPECT_EQ(back.config.match.start_rotations, 6);
  EXPECT_EQ(back.config.training.phi_fit, GaussianFit::kRobust);
  // Through the registry: no "matcher" key means the paper's.
  const auto m = matcherFromModel(j, "m.json");
  EXPECT_EQ(m->name(), "paper");
  EXPECT_EQ(m->modelJson(), j);
  nlohmann::json bad = j;
  bad["degrees"]["3"]["model"]["weights"] = {1.0, 2.0};
  EXPECT_THROW(paperModelFromJson(bad, "m.json"), InputError);
  bad = j;
  bad["matcher"] = "radius_only";
  EXPECT_THROW(matcherFromModel(bad, "m.json"), InputError);  // not a radius_only model
}

TEST(PaperMatcher, PairScoreOfEachStage) {
  PairResult p;
  p.i = 4;
  p.j = 9;
  p.probability = 0.8;
  p.has2d = true;
  p.status2d = IcpStatus::kMaxIterations;
  for (const Stage s : {Stage::kDegree, Stage::kRadius, Stage::kMse2d, Stage::kClassifier,
                        Stage::kAccepted}) {
    p.stage = s;
    const PairScore q = toPairScore(p);
    const std::vector<Stage> order = paperStages(false);  // the index: the stage's place in it
    EXPECT_EQ(q.stage, std::find(order.begin(), order.end(), s) - order.begin());
    // With the retrieval stage on, every stage from it on moves one place.
    EXPECT_EQ(toPairScore(p, true).stage, q.stage + (s > Stage::kRadius ? 1 : 0));
    EXPECT_EQ(q.accepted, s == Stage::kAccepted);
    // P ranks the pairs that reached the classifier; the others rank below every P.
    EXPECT_EQ(q.score, s >= Stage::kClassifier ? 0.8 : -1.0);
    const PaperMatcher m{ParamValues(paperParams())};
    ASSERT_EQ(q.features.size(), m.features().size());
    EXPECT_EQ(stageName(m.stages(), q.stage), toString(s));
    EXPECT_EQ(q.features[7], static_cast<double>(IcpStatus::kMaxIterations));  // status2d
    EXPECT_TRUE(std::isnan(q.features[8]));                                    // no 3D
  }
  p.stage = Stage::kRetrieval;
  ParamValues with(paperParams());
  with.set("retrieval.k", 5);
  EXPECT_EQ(stageName(PaperMatcher(with).stages(), toPairScore(p, true).stage), "retrieval");
  EXPECT_THROW(toPairScore(p, false), std::logic_error);  // stopped by a stage that was off
}

TEST(MatcherScenario, KeysComeFromTheDeclarations) {
  std::set<std::string> keys;
  for (const auto& p : app::scenarioSchema()) keys.insert(p.key);
  for (const MatcherInfo& m : matcherRegistry())
    for (const ParamDecl& d : m.params)
      EXPECT_TRUE(keys.count(m.name == "paper" ? "matcher." + d.name
                                               : "matcher." + m.name + "." + d.name))
          << m.name << "." << d.name;
  const app::Scenario s = app::parseScenario(
      "matcher:\n  kind: gicp\n  scancontext:\n    rings: 12\n", "s.yaml", {"matcher.robust_phi=true"});
  EXPECT_EQ(s.matcher.kind, "gicp");
  EXPECT_EQ(s.matcher.params.at("scancontext").getInt("rings"), 12);
  EXPECT_TRUE(s.matcher.params.at("paper").getBool("robust_phi"));
  EXPECT_THROW(app::parseScenario("matcher:\n  kind: nope\n", "s.yaml"), InputError);
  EXPECT_THROW(app::parseScenario("matcher:\n  scancontext:\n    rings: 0\n", "s.yaml"), InputError);
  EXPECT_THROW(app::parseScenario("matcher:\n  gicp:\n    voxel: x\n", "s.yaml"), InputError);
  EXPECT_THROW(app::parseScenario("matcher:\n  gicp:\n    voxl: 1\n", "s.yaml"), InputError);
}

}  // namespace
}  // namespace mineloop::matcher
