// The two PCL baselines (gicp, fpfh_ransac) on synthetic 3D scans of a room-and-pillar
// junction: known transforms recovered, a different junction scored lower, the degree gate,
// the model file and thread-count invariance.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "common/error.hpp"
#include "matcher/fpfh_ransac.hpp"
#include "matcher/gicp_matcher.hpp"
#include "matcher/registry.hpp"

namespace mineloop::matcher {
namespace {

constexpr double kFloor = -0.5, kRoof = 1.5;  ///< [m] in the node frame (a 2 m seam)

struct Box {
  Eigen::Vector3d lo, hi;
};

/// A junction: convex pillars (counter-clockwise outlines) around the node, clutter boxes
/// standing on the floor and a dome in the roof, so that no rotation maps it onto itself.
struct Junction {
  std::vector<std::vector<Eigen::Vector2d>> pillars;
  std::vector<Box> boxes;
  Eigen::Vector2d dome;
};

/// A T junction (degree 3: no rotation maps it onto itself): a through corridor east-west
/// against a solid rib on its south side, a branch to the north between two pillars, the
/// north-east corner chamfered, a crate and a timber crib on the floor, a dome in the roof.
Junction tJunction() {
  Junction j;
  using V = Eigen::Vector2d;
  j.pillars.push_back({V(5.0, 2.8), V(30, 2.8), V(30, 30), V(3.0, 30), V(3.0, 4.8)});
  j.pillars.push_back({V(-30, 3.2), V(-3.1, 3.2), V(-3.1, 30), V(-30, 30)});
  j.pillars.push_back({V(-30, -30), V(30, -30), V(30, -2.9), V(-30, -2.9)});
  j.boxes = {{{5.5, -1.6, kFloor}, {6.7, -0.6, kFloor + 0.9}},  // a crate
             {{-7.8, 1.2, kFloor}, {-7.0, 2.0, kRoof}}};        // a timber crib
  j.dome = {-1.0, 8.0};
  return j;
}

/// Another T junction: a wider through corridor, a narrower branch, clutter elsewhere.
Junction otherJunction() {
  Junction j;
  using V = Eigen::Vector2d;
  j.pillars.push_back({V(2.2, 3.6), V(30, 3.6), V(30, 30), V(2.2, 30)});
  j.pillars.push_back({V(-30, 3.6), V(-2.4, 3.6), V(-2.4, 30), V(-30, 30)});
  j.pillars.push_back({V(-30, -30), V(30, -30), V(30, -3.4), V(-30, -3.4)});
  j.boxes = {{{-1.0, 6.0, kFloor}, {0.2, 7.5, kFloor + 1.2}},
             {{9.0, 0.5, kFloor}, {9.8, 1.3, kRoof}}};
  j.dome = {8.0, -1.0};
  return j;
}

bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector2d e = poly[(k + 1) % poly.size()] - poly[k], q = p - poly[k];
    if (e.x() * q.y() - e.y() * q.x() < 0.0) return false;
  }
  return true;
}

bool inBox(const Box& b, const Eigen::Vector2d& p) {
  return p.x() >= b.lo.x() && p.x() <= b.hi.x() && p.y() >= b.lo.y() && p.y() <= b.hi.y();
}

double roofAt(const Junction& j, const Eigen::Vector2d& p) {
  return kRoof + 0.6 * std::exp(-(p - j.dome).squaredNorm() / (2.0 * 1.5 * 1.5));
}

/// A scan of `j` seen from the node: `n` points on floor, roof, pillar ribs and clutter within
/// `range` [m], with their normals, expressed in a frame S where p_S = T_S_junction * p.
NodeRecord scan(const Junction& j, std::size_t n, const Eigen::Isometry3d& T_S_junction,
                double noise, std::uint64_t seed, double range = 15.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pts;  // point, normal
  auto open = [&](const Eigen::Vector2d& p) {                    // floor and roof over it
    if (p.norm() > range) return false;
    for (const auto& poly : j.pillars)
      if (inside(poly, p)) return false;
    return true;
  };
  while (pts.size() < n) {
    const double kind = u(rng);
    if (kind < 0.65) {  // floor or roof
      const Eigen::Vector2d p(range * (2 * u(rng) - 1), range * (2 * u(rng) - 1));
      if (!open(p)) continue;
      if (kind < 0.33) {
        bool under = false;
        for (const Box& b : j.boxes) under |= inBox(b, p);
        if (!under) pts.push_back({{p.x(), p.y(), kFloor}, Eigen::Vector3d::UnitZ()});
      } else {
        const double h = 1e-4, z = roofAt(j, p);
        const Eigen::Vector3d grad((roofAt(j, p + Eigen::Vector2d(h, 0)) - z) / h,
                                   (roofAt(j, p + Eigen::Vector2d(0, h)) - z) / h, -1.0);
        pts.push_back({{p.x(), p.y(), z}, grad.normalized()});
      }
    } else if (kind < 0.93) {  // a pillar rib
      const auto& poly = j.pillars[static_cast<std::size_t>(u(rng) * j.pillars.size())];
      const std::size_t e = static_cast<std::size_t>(u(rng) * poly.size());
      const Eigen::Vector2d a = poly[e], b = poly[(e + 1) % poly.size()];
      const Eigen::Vector2d p = a + u(rng) * (b - a), d = (b - a).normalized();
      if (p.norm() > range) continue;
      const double z = kFloor + u(rng) * (roofAt(j, p) - kFloor);
      pts.push_back({{p.x(), p.y(), z}, {d.y(), -d.x(), 0.0}});
    } else {  // a side or the top of a clutter box
      const Box& b = j.boxes[static_cast<std::size_t>(u(rng) * j.boxes.size())];
      const int face = static_cast<int>(u(rng) * 5);
      Eigen::Vector3d p(b.lo.x() + u(rng) * (b.hi.x() - b.lo.x()),
                        b.lo.y() + u(rng) * (b.hi.y() - b.lo.y()),
                        b.lo.z() + u(rng) * (b.hi.z() - b.lo.z()));
      Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
      const int axis = face / 2;
      if (face == 4) {
        if (b.hi.z() >= kRoof) continue;  // a crib's top is the roof
        p.z() = b.hi.z();
        nrm.z() = 1.0;
      } else {
        p[axis] = face % 2 ? b.hi[axis] : b.lo[axis];
        nrm[axis] = face % 2 ? 1.0 : -1.0;
      }
      pts.push_back({p, nrm});
    }
  }
  NodeRecord r;
  r.degree = 3;
  r.radius = 3.0;
  for (const auto& [p, nrm] : pts) {
    r.points3d.push_back(T_S_junction * (p + Eigen::Vector3d(g(rng), g(rng), g(rng))));
    r.normals3d.push_back(T_S_junction.linear() * nrm);
  }
  return r;
}

Eigen::Isometry3d motion(double yaw_deg, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = t;
  return T;
}

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / std::numbers::pi;
}

/// Two nodes: 0 the target (junction frame), 1 the source, p_target = T_target_source * p_source.
std::vector<NodeRecord> truePair(const Eigen::Isometry3d& T_target_source, std::size_t n = 8000) {
  std::vector<NodeRecord> nodes = {scan(tJunction(), n, Eigen::Isometry3d::Identity(), 0.01, 1),
                                   scan(tJunction(), n, T_target_source.inverse(), 0.01, 2)};
  nodes[0].id = 10;
  nodes[1].id = 11;
  return nodes;
}

/// The pair (source 1, target 0) of a two-node run.
PairScore sourceOneOnZero(const ScoreRun& run) {
  return run.pairs.at(1);
}

std::unique_ptr<Matcher> make(const std::string& name,
                              const std::vector<std::pair<std::string, double>>& set = {}) {
  ParamValues p(matcherInfo(name).params);
  for (const auto& [k, v] : set) p.set(k, v);
  return makeMatcher(name, p);
}

void expectRecovers(const PairScore& p, const Eigen::Isometry3d& truth, double metres, double deg) {
  ASSERT_EQ(p.stage, 1);
  ASSERT_TRUE(p.T_target_source.has_value());
  EXPECT_LT((p.T_target_source->translation() - truth.translation()).norm(), metres);
  EXPECT_LT(rotationErrorDeg(*p.T_target_source, truth), deg);
}

TEST(PclBaselineFpfhRansac, RecoversAKnownTransformWithNoInitialGuess) {
  const Eigen::Isometry3d truth = motion(75.0, {0.4, -0.3, 0.05});
  const std::vector<NodeRecord> nodes = truePair(truth);
  const ScoreRun run = make("fpfh_ransac")->scoreAll(nodes);
  const PairScore& p = sourceOneOnZero(run);
  expectRecovers(p, truth, 0.2, 4.0);
  EXPECT_GT(p.score, 0.6);
  EXPECT_EQ(p.features.at(2), 1.0);  // converged
  EXPECT_DOUBLE_EQ(p.features.at(0), p.score);
  // PCL's pose alone: the same score (it is PCL's), a transform no closer than refined.
  const ScoreRun raw = make("fpfh_ransac", {{"refine_iterations", 0}})->scoreAll(nodes);
  const PairScore& q = sourceOneOnZero(raw);
  ASSERT_TRUE(q.T_target_source.has_value());
  EXPECT_EQ(q.score, p.score);
  EXPECT_LE((p.T_target_source->translation() - truth.translation()).norm(),
            (q.T_target_source->translation() - truth.translation()).norm());
}

TEST(PclBaselineGicp, RecoversKnownYawsFromTheEightStartsButNotFromOne) {
  for (const double yaw : {90.0, 135.0}) {
    const Eigen::Isometry3d truth = motion(yaw, {0.3, 0.2, 0.0});
    const std::vector<NodeRecord> nodes = truePair(truth);
    const PairScore p = sourceOneOnZero(make("gicp")->scoreAll(nodes));
    SCOPED_TRACE(yaw);
    expectRecovers(p, truth, 0.1, 2.0);
    EXPECT_GT(p.score, 0.8);
    EXPECT_NEAR(p.features.at(2), std::round(yaw / 45.0) * 45.0, 45.0);  // best start
    // From the identity alone GICP stops in a wrong minimum.
    const PairScore one = sourceOneOnZero(make("gicp", {{"start_rotations", 1}})->scoreAll(nodes));
    ASSERT_TRUE(one.T_target_source.has_value());
    EXPECT_GT(rotationErrorDeg(*one.T_target_source, truth), 20.0);
    EXPECT_LT(one.score, p.score);
  }
}

TEST(PclBaseline, ADifferentJunctionScoresLowerThanTheSameOne) {
  const Eigen::Isometry3d truth = motion(100.0, {-0.3, 0.4, 0.0});
  std::vector<NodeRecord> nodes = truePair(truth);
  nodes.push_back(scan(otherJunction(), 8000, truth.inverse(), 0.01, 3));
  nodes[2].id = 12;
  for (const char* name : {"gicp", "fpfh_ransac"}) {
    const ScoreRun run = make(name)->scoreAll(nodes);
    // Pairs, i major: (0,1) (0,2) (1,0) (1,2) (2,0) (2,1).
    SCOPED_TRACE(name);
    EXPECT_GT(run.pairs.at(2).score, run.pairs.at(4).score + 0.1);  // 1 on 0 above 2 on 0
    EXPECT_GT(run.pairs.at(0).score, run.pairs.at(5).score + 0.1);  // 0 on 1 above 2 on 1
  }
}

TEST(PclBaseline, UnequalDegreeIsNotCompared) {
  std::vector<NodeRecord> nodes = truePair(motion(30.0, {0, 0, 0}), 1500);
  nodes[1].degree = nodes[0].degree + 1;
  for (const char* name : {"gicp", "fpfh_ransac"}) {
    const std::unique_ptr<Matcher> m = make(name);
    const ScoreRun run = m->scoreAll(nodes);
    ASSERT_EQ(run.pairs.size(), 2u);
    for (const PairScore& p : run.pairs) {
      EXPECT_EQ(p.stage, 0);
      EXPECT_EQ(p.score, -1.0);
      EXPECT_FALSE(p.T_target_source.has_value());
      ASSERT_EQ(p.features.size(), m->features().size());
      for (const double f : p.features) EXPECT_TRUE(std::isnan(f));
    }
    EXPECT_EQ(run.timing.at(0).first, "prepare");
    EXPECT_EQ(run.timing.at(1).first, "pairs");
  }
}

TEST(PclBaseline, ModelRoundTripsThroughJsonAndScoresTheSame) {
  std::vector<NodeRecord> nodes = truePair(motion(60.0, {0.2, 0.1, 0.0}), 1500);
  nodes.push_back(scan(otherJunction(), 1500, Eigen::Isometry3d::Identity(), 0.01, 4));
  nodes[2].id = 12;
  const std::vector<std::vector<char>> correct = {{0, 1, 0}, {1, 0, 0}, {0, 0, 0}};
  for (const auto& [name, key] : {std::pair{"gicp", "voxel"}, std::pair{"fpfh_ransac", "seed"}}) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Matcher> m = make(name, {{key, std::string(key) == "seed" ? 7 : 0.3}});
    m->train({{&nodes, &correct}});
    const nlohmann::json model = m->modelJson();
    EXPECT_EQ(model.at("matcher"), name);
    EXPECT_EQ(model.at("training_pairs"), 6);
    const std::unique_ptr<Matcher> back = matcherFromModel(model, "model.json");
    EXPECT_EQ(back->modelJson(), model);
    const ScoreRun a = m->scoreAll(nodes), b = back->scoreAll(nodes);
    for (std::size_t k = 0; k < a.pairs.size(); ++k) {
      EXPECT_EQ(a.pairs[k].score, b.pairs[k].score);
      EXPECT_EQ(a.pairs[k].accepted, b.pairs[k].accepted);
    }
    nlohmann::json bad = model;
    bad["settings"].erase(key);
    EXPECT_THROW(matcherFromModel(bad, "bad.json"), InputError);
  }
}

bool sameBytes(const PairScore& a, const PairScore& b) {
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  bool ok = a.i == b.i && a.j == b.j && a.stage == b.stage && same(a.score, b.score) &&
            a.features.size() == b.features.size() &&
            a.T_target_source.has_value() == b.T_target_source.has_value();
  for (std::size_t k = 0; ok && k < a.features.size(); ++k) ok = same(a.features[k], b.features[k]);
  if (ok && a.T_target_source) ok = a.T_target_source->matrix() == b.T_target_source->matrix();
  return ok;
}

TEST(PclBaseline, SameResultsOnOneAndTwoThreads) {
  std::vector<NodeRecord> nodes = truePair(motion(120.0, {0.1, -0.2, 0.0}), 2000);
  for (std::uint64_t s = 5; s < 7; ++s) {
    nodes.push_back(scan(s == 5 ? otherJunction() : tJunction(), 2000,
                         motion(40.0 * s, {0.3, 0.0, 0.0}), 0.01, s));
    nodes.back().id = static_cast<int>(20 + s);
  }
  for (const char* name : {"gicp", "fpfh_ransac"}) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Matcher> m = make(name);
    ScoreRun one, two;
    {
      const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = m->scoreAll(nodes);
    }
    {
      const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = m->scoreAll(nodes);
    }
    ASSERT_EQ(one.pairs.size(), 12u);
    ASSERT_EQ(two.pairs.size(), 12u);
    for (std::size_t k = 0; k < one.pairs.size(); ++k)
      EXPECT_TRUE(sameBytes(one.pairs[k], two.pairs[k])) << k;
  }
}

TEST(PclBaseline, APairScoresTheSameAloneAndAmongOthers) {
  // fpfh_ransac seeds std::rand() per pair from the ids: the pairs scored before do not matter.
  std::vector<NodeRecord> nodes = truePair(motion(50.0, {0.2, 0.3, 0.0}), 3000);
  nodes.insert(nodes.begin(), scan(otherJunction(), 3000, motion(10.0, {0, 0, 0}), 0.01, 8));
  nodes[0].id = 30;
  for (const char* name : {"gicp", "fpfh_ransac"}) {
    SCOPED_TRACE(name);
    const ScoreRun all = make(name)->scoreAll(nodes),
                   two = make(name)->scoreAll({nodes[1], nodes[2]});
    // (source 11, target 10): pair (2, 1), slot 5 of three nodes; pair (1, 0), slot 1 of two.
    ASSERT_EQ(all.pairs.at(5).i, 11);
    ASSERT_EQ(all.pairs.at(5).j, 10);
    EXPECT_TRUE(sameBytes(all.pairs.at(5), two.pairs.at(1)));
    EXPECT_GT(two.pairs.at(1).score, 0.5);
  }
}

TEST(PclBaselineFpfhRansac, PairSeedsDependOnTheOrderAndTheSeed) {
  EXPECT_EQ(fpfhPairSeed(1, 3, 4), fpfhPairSeed(1, 3, 4));
  EXPECT_NE(fpfhPairSeed(1, 3, 4), fpfhPairSeed(1, 4, 3));
  EXPECT_NE(fpfhPairSeed(1, 3, 4), fpfhPairSeed(2, 3, 4));
}

TEST(PclBaseline, RegisteredWithTheirStagesAndFeatures) {
  const std::unique_ptr<Matcher> g = make("gicp"), f = make("fpfh_ransac");
  EXPECT_EQ(g->stages(), (std::vector<std::string>{"degree", "fitness"}));
  EXPECT_EQ(f->stages(), (std::vector<std::string>{"degree", "inliers"}));
  ASSERT_EQ(g->features().size(), 4u);
  EXPECT_EQ(g->features()[0].name, "fitness_m2");
  EXPECT_EQ(g->features()[3].digits, 0);
  ASSERT_EQ(f->features().size(), 3u);
  EXPECT_EQ(f->features()[0].name, "inlier_fraction");
}

}  // namespace
}  // namespace mineloop::matcher
