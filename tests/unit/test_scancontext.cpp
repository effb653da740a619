#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/error.hpp"
#include "matcher/scancontext.hpp"

namespace mineloop::matcher {
namespace {

Eigen::Vector3d polar(double r, double azimuth_rad, double z) {
  return {r * std::cos(azimuth_rad), r * std::sin(azimuth_rad), z};
}

double deg(double d) {
  return d * std::numbers::pi / 180.0;
}

struct PolarPoint {
  double r, azimuth, z;
};

/// Random points, each well inside its azimuth sector (centre +- 0.4 of a sector) so that a
/// rotation by whole sectors moves every point to the same place in the rotated grid; sectors
/// [10, 15) are left empty (a column of the grid with nothing in it).
std::vector<PolarPoint> sectorCloud(std::uint64_t seed, int sectors, std::size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> sector(0, sectors - 1);
  std::vector<PolarPoint> p;
  while (p.size() < n) {
    const int s = sector(rng);
    if (s >= 10 && s < 15) continue;
    const double az = (s + 0.5 + 0.8 * (u(rng) - 0.5)) * 2.0 * std::numbers::pi / sectors;
    p.push_back({0.5 + 28.0 * u(rng), az, -1.5 + 3.0 * u(rng)});
  }
  return p;
}

/// The cloud rotated about z by `yaw` [rad].
std::vector<Eigen::Vector3d> points(const std::vector<PolarPoint>& cloud, double yaw) {
  std::vector<Eigen::Vector3d> out;
  for (const PolarPoint& q : cloud) out.push_back(polar(q.r, q.azimuth + yaw, q.z));
  return out;
}

Eigen::Matrix3d rotZ(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// ---- the descriptor ------------------------------------------------------------------------

TEST(ScanContextDescriptor, BinsHoldTheLargestHeightAboveTheFloor) {
  ScanContextSettings s;
  s.rings = 4;    // 2 m rings
  s.sectors = 8;  // 45 deg sectors
  s.max_range = 8.0;
  s.max_height = 3.0;
  s.floor_quantile = 0.1;
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 10; ++k) p.push_back(polar(6.5, deg(5 + 36 * k), -1.0));  // the floor
  p.push_back(polar(3.0, deg(100), -5.0));   // below the floor (rank 0): height 0, bin (1, 2) empty
  p.push_back(polar(1.0, deg(22.5), 0.5));   // bin (0, 0): 1.5
  p.push_back(polar(1.5, deg(10), 0.0));     // bin (0, 0): 1.0, not the largest
  p.push_back(polar(5.0, deg(157.5), 3.0));  // bin (2, 3): 4.0, clamped to 3
  p.push_back(polar(7.0, deg(-22.5), -0.5));  // bin (3, 7): 0.5 (negative atan2)
  p.push_back(polar(2.5, deg(240), 0.2));     // bin (1, 5): 1.2
  // Beyond max_range (the first exactly at it): ignored, for the floor level too (counted,
  // the z = -10 point would put the floor at -5).
  p.push_back({8.0, 0.0, 1.0});
  p.push_back(polar(9.0, deg(45), -10.0));
  const ScanContextDescriptor d = scanContext(p, s);
  EXPECT_DOUBLE_EQ(d.floor_z, -1.0);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(4, 8);
  expected(0, 0) = 1.5;
  expected(2, 3) = 3.0;
  expected(3, 7) = 0.5;
  expected(1, 5) = 1.2;
  ASSERT_EQ(d.bins.rows(), 4);
  ASSERT_EQ(d.bins.cols(), 8);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 8; ++c) EXPECT_NEAR(d.bins(r, c), expected(r, c), 1e-12) << r << "," << c;
  ASSERT_EQ(d.ring_key.size(), 4);
  for (int r = 0; r < 4; ++r) EXPECT_NEAR(d.ring_key(r), expected.row(r).sum() / 8.0, 1e-12);
}

TEST(ScanContextDescriptor, EmptyCloudIsAllZeroAndAtDistanceOneFromAnything) {
  const ScanContextSettings s;
  const ScanContextDescriptor empty = scanContext({}, s);
  EXPECT_EQ(empty.bins.rows(), s.rings);
  EXPECT_EQ(empty.bins.cols(), s.sectors);
  EXPECT_EQ(empty.bins.cwiseAbs().maxCoeff(), 0.0);
  const ScanContextDescriptor full = scanContext(points(sectorCloud(1, s.sectors, 2000), 0.0), s);
  EXPECT_EQ(scanContextDistance(empty, full).distance, 1.0);
  ScanContextSettings bad = s;
  bad.sectors = 0;
  EXPECT_THROW(scanContext({}, bad), std::invalid_argument);
}

// ---- the distance --------------------------------------------------------------------------

/// Eq. 5-6 written out: every shift, every column pair, the norms and dots by loops.
ScanContextDistance bruteForce(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const int S = static_cast<int>(a.cols()), R = static_cast<int>(a.rows());
  ScanContextDistance best;
  best.distance = 2.0;
  for (int n = 0; n < S; ++n) {
    double sum = 0.0;
    int count = 0;
    for (int s = 0; s < S; ++s) {
      double dot = 0.0, aa = 0.0, bb = 0.0;
      for (int r = 0; r < R; ++r) {
        dot += a(r, s) * b(r, (s + n) % S);
        aa += a(r, s) * a(r, s);
        bb += b(r, (s + n) % S) * b(r, (s + n) % S);
      }
      if (aa == 0.0 || bb == 0.0) continue;
      sum += 1.0 - dot / std::sqrt(aa * bb);
      ++count;
    }
    const double d = count ? sum / count : 1.0;
    if (d < best.distance) best = {d, n, 0.0};
  }
  return best;
}

TEST(ScanContextDistance, EqualsTheBruteForceMinimumOverShifts) {
  const ScanContextSettings s;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const auto a = scanContext(points(sectorCloud(100 + seed, s.sectors, 1500), 0.0), s);
    const auto b = scanContext(points(sectorCloud(200 + seed, s.sectors, 1500), 0.7 * seed), s);
    const ScanContextDistance got = scanContextDistance(a, b);
    const ScanContextDistance want = bruteForce(a.bins, b.bins);
    EXPECT_NEAR(got.distance, want.distance, 1e-12) << seed;
    EXPECT_EQ(got.shift, want.shift) << seed;
  }
}

TEST(ScanContextDistance, RotationByKSectorsIsFoundAtShiftKWithItsYaw) {
  const ScanContextSettings s;
  const double step = 2.0 * std::numbers::pi / s.sectors;
  const std::vector<PolarPoint> cloud = sectorCloud(7, s.sectors, 4000);
  const std::vector<Eigen::Vector3d> source = points(cloud, 0.0);
  const ScanContextDescriptor a = scanContext(source, s);
  for (int k : {0, 1, 17, 31, 59, 62}) {  // 31: a yaw past pi; 59: -1 sector; 62: wraps to 2
    const std::vector<Eigen::Vector3d> target = points(cloud, k * step);
    const ScanContextDistance d = scanContextDistance(a, scanContext(target, s));
    EXPECT_NEAR(d.distance, 0.0, 1e-12) << k;
    EXPECT_EQ(d.shift, k % s.sectors) << k;
    EXPECT_LE(std::abs(d.yaw_rad), std::numbers::pi) << k;
    double worst = 0.0;  // p_target = R_z(yaw) p_source, point by point
    for (std::size_t m = 0; m < source.size(); ++m)
      worst = std::max(worst, (rotZ(d.yaw_rad) * source[m] - target[m]).norm());
    EXPECT_LT(worst, 1e-9) << k;
  }
}

TEST(ScanContextDistance, IsSymmetricInTheUnitIntervalAndPositiveForADifferentCloud) {
  const ScanContextSettings s;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const auto a = scanContext(points(sectorCloud(300 + seed, s.sectors, 1500), 0.0), s);
    const auto b = scanContext(points(sectorCloud(400 + seed, s.sectors, 1500), 1.1), s);
    const ScanContextDistance ab = scanContextDistance(a, b), ba = scanContextDistance(b, a);
    EXPECT_NEAR(ab.distance, ba.distance, 1e-12);
    EXPECT_EQ(ba.shift, (s.sectors - ab.shift) % s.sectors);
    EXPECT_GE(ab.distance, 0.0);
    EXPECT_LE(ab.distance, 1.0);
    EXPECT_GT(ab.distance, 0.01);  // another cloud
    EXPECT_LT(scanContextDistance(a, a).distance, 1e-12);
  }
  ScanContextDescriptor small = scanContext({}, ScanContextSettings{4, 8, 8.0, 3.0, 0.1});
  EXPECT_THROW(scanContextDistance(small, scanContext({}, s)), std::invalid_argument);
}

// ---- the matcher ---------------------------------------------------------------------------

/// An "intersection": 30 upright obstacles (discs of 0.7 m, tops 0.3-2.8 m above a floor at
/// z = -1) within 28 m. One observation samples 3000 points anew (`obs_seed`), with 1 cm
/// noise, and sees it rotated by `yaw` [rad] about the node.
std::vector<Eigen::Vector3d> observe(std::uint64_t place, std::uint64_t obs_seed, double yaw) {
  std::mt19937_64 world(place), rng(obs_seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> objects;  // (x, y, top)
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector3d c = polar(2.0 + 26.0 * u(world), 2.0 * std::numbers::pi * u(world), 0.0);
    objects.emplace_back(c.x(), c.y(), 0.3 + 2.5 * u(world));
  }
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d q;
    if (u(rng) < 0.3) {
      q = polar(30.0 * std::sqrt(u(rng)), 2.0 * std::numbers::pi * u(rng), -1.0);
    } else {
      const Eigen::Vector3d& o = objects[static_cast<std::size_t>(u(rng) * 30) % 30];
      q = polar(0.7 * std::sqrt(u(rng)), 2.0 * std::numbers::pi * u(rng), -1.0 + o.z() * u(rng));
      q.head<2>() += o.head<2>();
    }
    p.push_back(rotZ(yaw) * (q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  }
  return p;
}

struct Places {
  std::vector<NodeRecord> nodes;
  std::vector<std::vector<char>> correct;
  std::vector<double> yaw;  ///< each observation's rotation [rad]
};

/// Three intersections (degrees 3, 3, 4), each observed twice at arbitrary yaws, interleaved.
Places places() {
  Places x;
  const double yaws[6] = {0.3, -2.0, 1.234, 2.9, 0.61, -0.45};
  for (int k = 0; k < 6; ++k) {
    NodeRecord n;
    n.id = 10 + k;
    n.degree = k % 3 == 2 ? 4 : 3;
    n.points3d = observe(1000 + k % 3, 77 + k, yaws[k]);
    x.nodes.push_back(std::move(n));
    x.yaw.push_back(yaws[k]);
  }
  x.correct.assign(6, std::vector<char>(6, 0));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) x.correct[i][j] = i != j && i % 3 == j % 3;
  return x;
}

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

TEST(ScanContextMatcher, TrainingAcceptsExactlyTheTruePairsWithTheStageConventions) {
  const Places x = places();
  ScanContextMatcher m{ParamValues(scanContextParams())};
  EXPECT_EQ(m.stages(), (std::vector<std::string>{"degree", "distance"}));
  m.train({{&x.nodes, &x.correct}});
  ASSERT_TRUE(std::isfinite(m.threshold()));
  const ScoreRun run = m.scoreAll(x.nodes);
  ASSERT_EQ(run.pairs.size(), 30u);
  ASSERT_EQ(run.timing.size(), 2u);
  EXPECT_EQ(run.timing[0].first, "descriptor");
  EXPECT_EQ(run.timing[1].first, "pairs");
  std::vector<ScanContextDescriptor> desc;
  for (const NodeRecord& n : x.nodes) desc.push_back(scanContext(n.points3d, {}));
  std::size_t k = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (i == j) continue;
      const PairScore& p = run.pairs[k++];
      EXPECT_EQ(p.i, 10 + i);
      EXPECT_EQ(p.j, 10 + j);
      ASSERT_EQ(p.features.size(), 3u);
      EXPECT_EQ(p.features[0], scanContextDistance(desc[i], desc[j]).distance);
      double key2 = 0.0;  // the ring keys' Euclidean distance, by the rows' means
      for (int r = 0; r < desc[i].bins.rows(); ++r)
        key2 += std::pow((desc[i].bins.row(r).sum() - desc[j].bins.row(r).sum()) / 60.0, 2);
      EXPECT_NEAR(p.features[2], std::sqrt(key2), 1e-12);
      if (x.nodes[i].degree != x.nodes[j].degree) {
        EXPECT_EQ(p.stage, 0);
        EXPECT_EQ(p.score, -1.0);
        EXPECT_FALSE(p.accepted);
        EXPECT_FALSE(p.T_target_source.has_value());
        continue;
      }
      EXPECT_EQ(p.accepted, x.correct[i][j] != 0) << i << " -> " << j << " score " << p.score;
      EXPECT_EQ(p.stage, p.accepted ? 2 : 1);
      EXPECT_NEAR(p.score, 1.0 - p.features[0], 1e-12);
      EXPECT_GE(p.score, 0.0);
      EXPECT_LE(p.score, 1.0);
      ASSERT_TRUE(p.T_target_source.has_value());
      const Eigen::Isometry3d& T = *p.T_target_source;
      EXPECT_LT(T.translation().norm(), 1e-15);
      EXPECT_LT((T.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
      const double yaw = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
      EXPECT_NEAR(yaw, p.features[1] * std::numbers::pi / 180.0, 1e-9);
      if (x.correct[i][j]) {  // p_target = R(yaw_j - yaw_i) p_source, to within a sector
        EXPECT_LT(std::abs(wrap(yaw - (x.yaw[j] - x.yaw[i]))), deg(6.0)) << i << " -> " << j;
      }
    }
  }
}

TEST(ScanContextMatcher, TransformMapsTheSourceScanOntoTheTarget) {
  const ScanContextSettings s;
  const std::vector<PolarPoint> cloud = sectorCloud(11, s.sectors, 3000);
  std::vector<NodeRecord> nodes(2);
  nodes[0].points3d = points(cloud, 0.0);
  nodes[1].points3d = points(cloud, 23 * 2.0 * std::numbers::pi / s.sectors);  // 138 deg
  nodes[0].degree = nodes[1].degree = 3;
  nodes[1].id = 1;
  const ScoreRun run = ScanContextMatcher(ParamValues(scanContextParams())).scoreAll(nodes);
  ASSERT_EQ(run.pairs.size(), 2u);
  for (const PairScore& p : run.pairs) {  // (0 -> 1) and (1 -> 0)
    ASSERT_TRUE(p.T_target_source.has_value());
    EXPECT_NEAR(p.score, 1.0, 1e-12);
    double worst = 0.0;
    for (std::size_t m = 0; m < cloud.size(); ++m)
      worst = std::max(
          worst, (*p.T_target_source * nodes[p.i].points3d[m] - nodes[p.j].points3d[m]).norm());
    EXPECT_LT(worst, 1e-9) << p.i << " -> " << p.j;
  }
}

void expectSameScores(const ScoreRun& a, const ScoreRun& b) {
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (std::size_t k = 0; k < a.pairs.size(); ++k) {
    const PairScore &p = a.pairs[k], &q = b.pairs[k];
    EXPECT_EQ(p.i, q.i);
    EXPECT_EQ(p.j, q.j);
    EXPECT_EQ(p.score, q.score);  // bitwise: the same computation
    EXPECT_EQ(p.stage, q.stage);
    EXPECT_EQ(p.accepted, q.accepted);
    EXPECT_EQ(p.features, q.features);
    ASSERT_EQ(p.T_target_source.has_value(), q.T_target_source.has_value());
    if (p.T_target_source) {
      EXPECT_EQ(p.T_target_source->matrix(), q.T_target_source->matrix());
    }
  }
}

TEST(ScanContextMatcher, SameScoresWhateverTheThreadCount) {
  const Places x = places();
  ScanContextMatcher m{ParamValues(scanContextParams())};
  m.train({{&x.nodes, &x.correct}});
  ScoreRun one, two;
  {
    const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = m.scoreAll(x.nodes);
  }
  {
    const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = m.scoreAll(x.nodes);
  }
  expectSameScores(one, two);
}

TEST(ScanContextMatcher, ModelRoundTripGivesTheSameScores) {
  const Places x = places();
  ParamValues p(scanContextParams());
  p.set("rings", 16);
  p.set("sectors", 72);
  p.set("floor_quantile", 0.1);
  ScanContextMatcher trained(p);
  trained.train({{&x.nodes, &x.correct}});
  const nlohmann::json model = nlohmann::json::parse(trained.modelJson().dump());
  EXPECT_EQ(model.at("matcher"), "scancontext");
  EXPECT_EQ(model.at("settings").at("sectors"), 72);
  ScanContextMatcher loaded{ParamValues(scanContextParams())};  // defaults, until loaded
  loaded.loadModel(model, "model.json");
  EXPECT_EQ(loaded.threshold(), trained.threshold());
  EXPECT_EQ(scanContextSettings(loaded.params()).sectors, 72);
  expectSameScores(trained.scoreAll(x.nodes), loaded.scoreAll(x.nodes));
}

TEST(ScanContextMatcher, ModelWithAMissingFieldThrowsInputErrorNamingIt) {
  const Places x = places();
  ScanContextMatcher m{ParamValues(scanContextParams())};
  m.train({{&x.nodes, &x.correct}});
  for (const char* field : {"threshold", "sectors", "floor_quantile"}) {
    nlohmann::json model = m.modelJson();
    if (model.contains(field))
      model.erase(field);
    else
      model.at("settings").erase(field);
    ScanContextMatcher other{ParamValues(scanContextParams())};
    try {
      other.loadModel(model, "bad.json");
      ADD_FAILURE() << "no error without " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  }
}

TEST(ScanContextMatcher, DeclaresItsParametersWithTheDescriptorDefaults) {
  const MatcherInfo info = scanContextInfo();
  EXPECT_EQ(info.name, "scancontext");
  const ScanContextSettings from_decls = scanContextSettings(ParamValues(info.params));
  const ScanContextSettings defaults;
  EXPECT_EQ(from_decls.rings, defaults.rings);
  EXPECT_EQ(from_decls.sectors, defaults.sectors);
  EXPECT_EQ(from_decls.max_range, defaults.max_range);
  EXPECT_EQ(from_decls.max_height, defaults.max_height);
  EXPECT_EQ(from_decls.floor_quantile, defaults.floor_quantile);
  for (const ParamDecl& d : info.params) {
    EXPECT_FALSE(d.doc.empty()) << d.name;
    EXPECT_GE(d.default_value, d.lo) << d.name;
    EXPECT_LE(d.default_value, d.hi) << d.name;
  }
  const auto m = info.make(ParamValues(info.params));
  EXPECT_EQ(m->name(), "scancontext");
  EXPECT_EQ(m->features().size(), 3u);
}

}  // namespace
}  // namespace mineloop::matcher
