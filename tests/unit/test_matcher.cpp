#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "matcher/classifier.hpp"
#include "matcher/compare.hpp"
#include "matcher/training.hpp"
#include "matcher/tricp.hpp"

namespace mineloop::matcher {
namespace {

/// A 2D "junction": points along the walls of four square pillars around the origin, plus a
/// ring of boundary wall, sampled every `step` metres (asymmetric so that yaw is observable).
PointList<2> junction2d(double step) {
  PointList<2> p;
  auto wall = [&](Eigen::Vector2d a, Eigen::Vector2d b) {
    const int n = static_cast<int>((b - a).norm() / step);
    for (int k = 0; k <= n; ++k) p.push_back(a + (b - a) * (static_cast<double>(k) / n));
  };
  const double c[4][4] = {{3, 3, 12, 10}, {-14, 3, -3, 9}, {-11, -12, -3, -3}, {3, -8, 9, -3}};
  for (const auto& r : c) {
    wall({r[0], r[1]}, {r[2], r[1]});
    wall({r[2], r[1]}, {r[2], r[3]});
    wall({r[2], r[3]}, {r[0], r[3]});
    wall({r[0], r[3]}, {r[0], r[1]});
  }
  return p;
}

/// 3D: random points on the walls of junction2d's pillars (z from -1 to 1) and on a floor
/// patch with a bump, so that z, roll and pitch are observable. Two calls sample the same
/// surfaces at different points, as two scans do; walls only up to `portion` of their length.
PointList<3> junction3d(std::size_t n, double portion, std::mt19937_64& rng) {
  const PointList<2> outline = junction2d(0.01);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointList<3> p;
  for (std::size_t k = 0; k < n; ++k) {
    if (u(rng) < 0.25) {
      const double x = -3.0 + 6.0 * u(rng), y = -3.0 + 6.0 * u(rng);
      p.emplace_back(x, y, -1.0 + 0.3 * std::exp(-((x - 1) * (x - 1) + y * y)));
    } else {
      const Eigen::Vector2d q =
          outline[static_cast<std::size_t>(u(rng) * portion * (outline.size() - 1))];
      p.emplace_back(q.x(), q.y(), -1.0 + 2.0 * u(rng));
    }
  }
  return p;
}

template <int D>
Rigid<D> motion(double yaw, const Point<D>& t, double roll = 0.0, double pitch = 0.0) {
  Rigid<D> T = Rigid<D>::Identity();
  if constexpr (D == 2) {
    T.linear() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  } else {
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  T.translation() = t;
  return T;
}

/// The source: a fraction `overlap` of the target's points (a contiguous part), moved by the
/// inverse of T_target_source, with noise, and outliers making up the rest.
template <int D>
PointList<D> makeSource(const PointList<D>& target, const Rigid<D>& T_target_source, double overlap,
                        double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, noise);
  std::uniform_real_distribution<double> u(-15.0, 15.0), far(20.0, 35.0);
  const std::size_t K = target.size();
  const std::size_t keep = static_cast<std::size_t>(overlap * K);
  const Rigid<D> T_source_target = T_target_source.inverse();
  PointList<D> s;
  for (std::size_t k = 0; k < keep; ++k) {
    Point<D> q = target[k];
    for (int d = 0; d < D; ++d) q[d] += n(rng);
    s.push_back(T_source_target * q);
  }
  for (std::size_t k = keep; k < K; ++k) {
    // Outliers: returns of something the target never saw, beside the junction.
    Point<D> q;
    for (int d = 0; d < D; ++d) q[d] = u(rng);
    q[0] = far(rng);
    s.push_back(T_source_target * q);
  }
  return s;
}

/// The 3D source: `overlap` of its points on the target's surfaces (sampled anew), the rest
/// outliers beside the junction, all moved by the inverse of T_target_source, with noise.
PointList<3> makeSource3d(std::size_t K, const Rigid<3>& T_target_source, double overlap,
                          double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, noise);
  std::uniform_real_distribution<double> u(-1.0, 1.0), far(20.0, 35.0);
  const std::size_t keep = static_cast<std::size_t>(overlap * K);
  PointList<3> s = junction3d(keep, std::max(0.5, overlap), rng);
  for (auto& q : s) q += Eigen::Vector3d(n(rng), n(rng), n(rng));
  for (std::size_t k = keep; k < K; ++k) s.emplace_back(far(rng), 10.0 * u(rng), u(rng));
  for (auto& q : s) q = T_target_source.inverse() * q;
  return s;
}

template <int D>
double rotationError(const Rigid<D>& a, const Rigid<D>& b) {
  return (a.linear() - b.linear()).norm();
}

// ---- psi minimisation ----------------------------------------------------------------------

TEST(TrimmedIcp, OverlapEstimateEqualsBruteForcePsiMinimum) {
  std::mt19937_64 rng(11);
  std::exponential_distribution<double> e(1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> d(50 + trial * 7);
    for (double& v : d) v = e(rng) * (trial % 3 == 0 ? 1e-3 : 1.0);
    std::sort(d.begin(), d.end());
    const double lambda = trial % 2 ? 2.0 : 1.5, min_overlap = 0.3;
    const OverlapEstimate got = estimateOverlap(d, lambda, min_overlap);
    // Brute force: psi of every admissible k from scratch.
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_k = 0;
    const std::size_t K = d.size();
    for (std::size_t k = 1; k <= K; ++k) {
      if (k < std::ceil(min_overlap * K)) continue;
      double s = 0.0;
      for (std::size_t i = 0; i < k; ++i) s += d[i];
      const double psi = (s / k) * std::pow(static_cast<double>(k) / K, -(1.0 + lambda));
      if (psi <= best) {
        best = psi;
        best_k = k;
      }
    }
    EXPECT_EQ(got.count, best_k) << "trial " << trial;
    EXPECT_NEAR(got.psi, best, 1e-12 * best);
  }
}

TEST(TrimmedIcp, OverlapEstimateTracksTheTrueOverlap) {
  // Residuals of inliers ~ 1e-4 m^2, of outliers ~ 1 m^2: xi is the inlier fraction.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> in(0.0, 1e-4), out(0.5, 2.0);
  for (double overlap : {0.5, 0.6, 0.75, 0.9, 1.0}) {
    std::vector<double> d;
    for (int k = 0; k < 1000; ++k) d.push_back(k < overlap * 1000 ? in(rng) : out(rng));
    std::sort(d.begin(), d.end());
    EXPECT_NEAR(estimateOverlap(d, 2.0, 0.4).xi, overlap, 0.02) << overlap;
  }
}

// ---- rigid fit and TrICP -------------------------------------------------------------------

TEST(TrimmedIcp, RecoversKnown2dMotionsAtPartialOverlapWithOutliers) {
  std::mt19937_64 rng(5);
  const PointList<2> target = junction2d(0.1);
  const KdTree<2> tree(target);
  for (double overlap : {0.5, 0.7, 0.85, 1.0}) {
    const Rigid<2> truth = motion<2>(0.15, Eigen::Vector2d(0.4, -0.3));
    const PointList<2> source = makeSource<2>(target, truth, overlap, 0.01, rng);
    const TrimmedIcpResult<2> r = trimmedIcp<2>(source, tree, Rigid<2>::Identity());
    ASSERT_TRUE(r.ok()) << toString(r.status);
    EXPECT_LT((r.T_target_source.translation() - truth.translation()).norm(), 0.02) << overlap;
    EXPECT_LT(rotationError(r.T_target_source, truth), 0.005) << overlap;
    EXPECT_NEAR(r.xi, overlap, 0.1) << overlap;
    EXPECT_LT(r.mse, 4.0 * 0.01 * 0.01 * 2) << overlap;
  }
}

TEST(TrimmedIcp, RecoversKnown3dMotionsAtPartialOverlapWithOutliers) {
  std::mt19937_64 rng(6);
  const KdTree<3> tree(junction3d(20000, 1.0, rng));
  TrimmedIcpSettings s;
  s.lambda = 1.5;
  // Point-to-point ICP slides slowly along walls from this far off: give it the iterations.
  s.max_iterations = 400;
  s.relative_tolerance = 1e-9;
  for (double overlap : {0.5, 0.75, 1.0}) {
    const Rigid<3> truth = motion<3>(0.1, Eigen::Vector3d(0.3, 0.2, 0.15), 0.03, -0.04);
    const PointList<3> source = makeSource3d(4000, truth, overlap, 0.01, rng);
    const TrimmedIcpResult<3> r = trimmedIcp<3>(source, tree, Rigid<3>::Identity(), s);
    ASSERT_TRUE(r.ok()) << toString(r.status);
    EXPECT_LT((r.T_target_source.translation() - truth.translation()).norm(), 0.02) << overlap;
    EXPECT_LT(rotationError(r.T_target_source, truth), 0.01) << overlap;
    EXPECT_NEAR(r.xi, overlap, 0.1) << overlap;
  }
}

TEST(TrimmedIcp, OuterLoopRecoversZRollAndPitchFromAPlanarSeed) {
  std::mt19937_64 rng(7);
  const KdTree<3> tree(junction3d(20000, 1.0, rng));
  const Rigid<3> truth = motion<3>(0.6, Eigen::Vector3d(1.0, -0.5, 0.3), 0.06, 0.05);
  const PointList<3> source = makeSource3d(4000, truth, 0.7, 0.01, rng);
  // The seed is right in x, y and yaw (as from the 2D alignment), wrong in z, roll, pitch.
  const Rigid<3> seed = motion<3>(0.6, Eigen::Vector3d(1.0, -0.5, 0.0));
  TrimmedIcpSettings s;
  s.lambda = 1.5;
  const TrimmedIcpResult<3> r = trimmedIcpReestimating<3>(source, tree, seed, s);
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r.outer_iterations, 1);
  EXPECT_NEAR(r.T_target_source.translation().z(), 0.3, 0.01);
  EXPECT_LT(rotationError(r.T_target_source, truth), 0.01);
  EXPECT_NEAR(r.xi, 0.7, 0.1);
}

TEST(TrimmedIcp, DegenerateInputsFailClearly) {
  const PointList<2> target = junction2d(0.2);
  const KdTree<2> tree(target), empty_tree(PointList<2>{});
  EXPECT_EQ(trimmedIcp<2>({}, tree, Rigid<2>::Identity()).status, IcpStatus::kEmptySource);
  EXPECT_EQ(trimmedIcp<2>(target, empty_tree, Rigid<2>::Identity()).status,
            IcpStatus::kEmptyTarget);
  EXPECT_EQ(trimmedIcp<2>({Eigen::Vector2d(1, 1)}, tree, Rigid<2>::Identity()).status,
            IcpStatus::kTooFewPoints);
  PointList<2> line;
  for (int k = 0; k < 100; ++k) line.emplace_back(0.1 * k, 0.05 * k);
  const TrimmedIcpResult<2> l =
      trimmedIcp<2>(line, tree, motion<2>(0.0, Eigen::Vector2d(0.5, 0.5)));
  EXPECT_EQ(l.status, IcpStatus::kDegenerate);
  EXPECT_FALSE(l.ok());
  EXPECT_TRUE(l.T_target_source.matrix().allFinite());
  PointList<2> bad = target;
  bad[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(trimmedIcp<2>(bad, tree, Rigid<2>::Identity()).status, IcpStatus::kNonFinite);
  // Identical clouds: the answer is the identity with zero error and full overlap, not a NaN.
  const TrimmedIcpResult<2> same = trimmedIcp<2>(target, tree, Rigid<2>::Identity());
  EXPECT_TRUE(same.converged);
  EXPECT_EQ(same.mse, 0.0);
  EXPECT_EQ(same.xi, 1.0);
  EXPECT_TRUE(same.T_target_source.isApprox(Rigid<2>::Identity()));
  // 3D collinear.
  PointList<3> line3;
  for (int k = 0; k < 50; ++k) line3.emplace_back(0.1 * k, 0.0, 0.0);
  std::mt19937_64 rng(1);
  const KdTree<3> tree3(junction3d(2000, 1.0, rng));
  EXPECT_EQ(trimmedIcp<3>(line3, tree3, motion<3>(0.0, Eigen::Vector3d(0.2, 0.2, 0.2))).status,
            IcpStatus::kDegenerate);
}

TEST(TrimmedIcp, FitRigidMatchesAKnownMotionExactly) {
  std::mt19937_64 rng(2);
  const PointList<3> src = junction3d(500, 1.0, rng);
  const Rigid<3> truth = motion<3>(1.0, Eigen::Vector3d(1, 2, 3), 0.2, -0.1);
  PointList<3> dst;
  for (const auto& p : src) dst.push_back(truth * p);
  Rigid<3> T;
  ASSERT_TRUE(fitRigid<3>(src, dst, T));
  EXPECT_TRUE(T.isApprox(truth, 1e-9));
}

// ---- CompareNodes pieces -------------------------------------------------------------------

NodeRecord recordFrom(const PointList<2>& map2d, const Eigen::Vector2d& node, int degree,
                      double radius) {
  NodeRecord r;
  r.degree = degree;
  r.radius = radius;
  r.position = node;
  r.map2d = map2d;
  return r;
}

TEST(CompareNodes, EightStartSearchRecoversAnyYaw) {
  const PointList<2> target = junction2d(0.1);
  const PreparedNode b = prepareNode(recordFrom(target, Eigen::Vector2d::Zero(), 4, 4.0));
  MatchSettings s;
  for (int k = 0; k < 16; ++k) {
    const double yaw = -std::numbers::pi + 2.0 * std::numbers::pi * (k + 0.37) / 16.0;
    // The same node seen from a frame rotated by yaw and shifted: its node position is where
    // the shifted origin went, so centring removes the shift.
    const Rigid<2> T_target_source = motion<2>(yaw, Eigen::Vector2d(0.0, 0.0));
    PointList<2> src;
    const Eigen::Vector2d shift(5.0, -2.0);
    for (const auto& p : target) src.push_back(T_target_source.inverse() * p + shift);
    const PreparedNode a = prepareNode(recordFrom(src, shift, 4, 4.0));
    const Alignment2d r = align2d(a, b, s);
    ASSERT_TRUE(r.ok);
    const double got =
        std::atan2(r.icp.T_target_source.linear()(1, 0), r.icp.T_target_source.linear()(0, 0));
    EXPECT_NEAR(std::remainder(got - yaw, 2.0 * std::numbers::pi), 0.0, 0.01) << "yaw " << yaw;
    EXPECT_LT(r.icp.T_target_source.translation().norm(), 0.05);
  }
}

// ---- training ------------------------------------------------------------------------------

/// Nodes 0-2 are one junction, 3-4 others; radii give correct |dr| of 0.1, 0.5 and 0.4 (each
/// ordered pair twice): the largest is 0.5, the nearest-rank median 0.4.
LabelledSet threeVisitsOfOneJunction(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double radii[5] = {4.0, 4.1, 4.5, 3.0, 6.0};
  LabelledSet set;
  for (int k = 0; k < 5; ++k) {
    NodeRecord r = recordFrom(junction2d(0.2), Eigen::Vector2d::Zero(), 3, radii[k]);
    r.id = k;
    r.points3d = junction3d(1500, 1.0, rng);
    r.normals3d.assign(r.points3d.size(), Eigen::Vector3d::UnitZ());
    set.nodes.push_back(prepareNode(r));
  }
  set.correct.assign(5, std::vector<char>(5, 0));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) set.correct[i][j] = i != j;
  return set;
}

TEST(Training, ThresholdsAreTheFactorTimesTheLargestOrTheQuantileOfCorrectMatches) {
  std::vector<LabelledSet> sets;
  sets.push_back(threeVisitsOfOneJunction(9));
  TrainingSettings s;
  const TrainingResult largest = train(sets, MatchSettings{}, s);
  ASSERT_TRUE(largest.model.degrees.count(3));
  EXPECT_NEAR(largest.model.degrees.at(3).radius_threshold, 1.5 * 0.5, 1e-12);
  s.threshold_quantile = 0.5;
  const TrainingResult median = train(sets, MatchSettings{}, s);
  EXPECT_NEAR(median.model.degrees.at(3).radius_threshold, 1.5 * 0.4, 1e-12);
  EXPECT_LE(median.model.degrees.at(3).mse2d_threshold,
            largest.model.degrees.at(3).mse2d_threshold);
  // No correct match of a degree: no model for it.
  for (auto& row : sets[0].correct) std::fill(row.begin(), row.end(), 0);
  EXPECT_FALSE(train(sets, MatchSettings{}, s).model.degrees.count(3));
}

TEST(Training, CrossValidationLearnsAThresholdPerDegreeAndLeavesTheModelAlone) {
  std::vector<LabelledSet> sets;
  sets.push_back(threeVisitsOfOneJunction(9));
  sets.push_back(threeVisitsOfOneJunction(10));
  TrainingSettings s;
  const TrainingResult fixed = train(sets, MatchSettings{}, s);
  ASSERT_TRUE(fixed.model.degrees.count(3));
  EXPECT_FALSE(fixed.model.degrees.at(3).accept_probability.has_value());
  s.cv_missed_cost = 10.0;
  MatchSettings match;
  match.accept_probability = 0.1;
  const TrainingResult cv = train(sets, match, s);
  const DegreeModel& m = cv.model.degrees.at(3);
  ASSERT_TRUE(m.accept_probability.has_value());
  EXPECT_GE(*m.accept_probability, 0.1);
  EXPECT_LE(*m.accept_probability, 1.0);
  // Two folds, each scoring the other set's 6 same-degree correct pairs that pass.
  ASSERT_EQ(cv.degrees.size(), 1u);
  EXPECT_EQ(cv.degrees[0].cv_folds, 2);
  EXPECT_EQ(cv.degrees[0].cv_correct, 12);
  EXPECT_EQ(cv.degrees[0].cv_kept_correct, 12);  // a correct pair costs 10: none is dropped
  // The model itself is the one trained on every set.
  const DegreeModel& f = fixed.model.degrees.at(3);
  EXPECT_EQ(m.radius_threshold, f.radius_threshold);
  EXPECT_EQ(m.mse2d_threshold, f.mse2d_threshold);
  EXPECT_EQ(m.classifier.logistic.w, f.classifier.logistic.w);
  // One set: nothing to cross-validate on.
  std::vector<LabelledSet> one;
  one.push_back(threeVisitsOfOneJunction(9));
  EXPECT_FALSE(train(one, match, s).model.degrees.at(3).accept_probability.has_value());
}

// ---- classifier ----------------------------------------------------------------------------

TEST(Classifier, LogisticRegressionMatchesTheClosedFormOfABinaryFeature) {
  // One binary feature: the weighted ML fit is w0 = logit(p0), w0 + w1 = logit(p1), with p_x
  // the weighted fraction of positives among samples with feature x (positives count 2x).
  // x = 0: 3 positives, 6 negatives -> p0 = 6 / 12 = 0.5;
  // x = 1: 4 positives, 2 negatives -> p1 = 8 / 10 = 0.8.
  Eigen::MatrixXd x(15, 1);
  std::vector<int> y;
  int r = 0;
  auto add = [&](double v, int label, int count) {
    for (int k = 0; k < count; ++k, ++r) {
      x(r, 0) = v;
      y.push_back(label);
    }
  };
  add(0, 1, 3);
  add(0, 0, 6);
  add(1, 1, 4);
  add(1, 0, 2);
  LogisticSettings s;
  s.ridge = 0.0;
  const LogisticFit fit = fitLogistic(x, y, s);
  ASSERT_TRUE(fit.converged);
  auto logit = [](double p) { return std::log(p / (1.0 - p)); };
  EXPECT_NEAR(fit.model.w(0), logit(0.5), 1e-8);
  EXPECT_NEAR(fit.model.w(0) + fit.model.w(1), logit(0.8), 1e-8);
  // Unweighted, the same data give p0 = 1/3 and p1 = 2/3.
  s.positive_weight = 1.0;
  const LogisticFit plain = fitLogistic(x, y, s);
  EXPECT_NEAR(plain.model.w(0), logit(1.0 / 3.0), 1e-8);
  EXPECT_NEAR(plain.model.w(1), logit(2.0 / 3.0) - logit(1.0 / 3.0), 1e-8);
}

TEST(Classifier, SeparableDataKeepFiniteWeightsAndRankCorrectly) {
  Eigen::MatrixXd x(6, 1);
  x << 0.1, 0.2, 0.3, 0.7, 0.8, 0.9;
  const std::vector<int> y = {0, 0, 0, 1, 1, 1};
  const LogisticFit fit = fitLogistic(x, y);
  EXPECT_TRUE(fit.model.w.allFinite());
  EXPECT_LT(fit.model.probability(Eigen::VectorXd::Constant(1, 0.2)), 0.1);
  EXPECT_GT(fit.model.probability(Eigen::VectorXd::Constant(1, 0.8)), 0.9);
}

TEST(Classifier, GaussianPhiIsTheClassPosteriorWithEqualPriors) {
  const std::vector<double> v = {1, 2, 3, 10, 12, 14};
  const std::vector<int> l = {1, 1, 1, 0, 0, 0};
  const GaussianTwoClass g = fitGaussianTwoClass(v, l);
  EXPECT_NEAR(g.mu_pos, 2.0, 1e-12);
  EXPECT_NEAR(g.sigma_pos, std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(g.mu_neg, 12.0, 1e-12);
  auto N = [](double e, double mu, double s) {
    return std::exp(-0.5 * (e - mu) * (e - mu) / (s * s)) / (s * std::sqrt(2 * std::numbers::pi));
  };
  for (double e : {0.0, 2.0, 5.0, 7.0}) {
    const double want =
        N(e, g.mu_pos, g.sigma_pos) / (N(e, g.mu_pos, g.sigma_pos) + N(e, g.mu_neg, g.sigma_neg));
    EXPECT_NEAR(g.phi(e), want, 1e-12) << e;
  }
  EXPECT_NEAR(g.phi(1e6), 0.0, 1e-12);  // far tails: no 0 / 0
}

TEST(Classifier, RobustGaussianIsMedianAndScaledMad) {
  // Positives 1, 2, 3, 4, 100: median 3, absolute deviations 2, 1, 0, 1, 97, MAD 1.
  // Negatives 10, 20, 30, 40: median 25, deviations 15, 5, 5, 15, MAD 10 (even counts: the
  // mean of the two middle values).
  const std::vector<double> v = {1, 100, 2, 3, 4, 10, 20, 40, 30};
  const std::vector<int> l = {1, 1, 1, 1, 1, 0, 0, 0, 0};
  const GaussianTwoClass g = fitGaussianTwoClass(v, l, GaussianFit::kRobust);
  EXPECT_NEAR(g.mu_pos, 3.0, 1e-12);
  EXPECT_NEAR(g.sigma_pos, 1.4826022185056, 1e-9);
  EXPECT_NEAR(g.mu_neg, 25.0, 1e-12);
  EXPECT_NEAR(g.sigma_neg, 14.826022185056, 1e-8);
  EXPECT_EQ(g.n_pos, 5);
  EXPECT_EQ(g.n_neg, 4);
  // The moments of the same values: the one far-off positive drags the mean to 22 and the
  // standard deviation to 39, so an error of 50, past every negative, looks like a match.
  const GaussianTwoClass m = fitGaussianTwoClass(v, l, GaussianFit::kMoments);
  EXPECT_NEAR(m.mu_pos, 22.0, 1e-12);
  EXPECT_NEAR(m.sigma_pos, std::sqrt(7610.0 / 5.0), 1e-12);
  EXPECT_GT(m.phi(50.0), 0.5);
  EXPECT_LT(g.phi(50.0), 1e-6);
  // At the positives' median: N+ = 1 / (1.4826 sqrt(2 pi)), N- 1.484 sigma- from its centre.
  EXPECT_NEAR(g.phi(3.0), 0.96781471308849, 1e-9);
}

TEST(Classifier, RobustGaussianFallsBackToTheStandardDeviationWhenMostValuesAreEqual) {
  // 5, 5, 5, 7: median 5, MAD 0; the standard deviation about the mean 5.5 is sqrt(0.75).
  const std::vector<double> v = {5, 5, 7, 5, 1, 3};
  const std::vector<int> l = {1, 1, 1, 1, 0, 0};
  const GaussianTwoClass g = fitGaussianTwoClass(v, l, GaussianFit::kRobust);
  EXPECT_NEAR(g.mu_pos, 5.0, 1e-12);
  EXPECT_NEAR(g.sigma_pos, std::sqrt(0.75), 1e-12);
  EXPECT_NEAR(g.mu_neg, 2.0, 1e-12);
  EXPECT_NEAR(g.sigma_neg, 1.4826022185056, 1e-9);
  EXPECT_TRUE(std::isfinite(g.phi(5.0)));
}

TEST(Classifier, RobustPhiIsPassedThroughTraining) {
  // One element; the correct matches' far-off value moves the moments' Gaussian only.
  Eigen::MatrixXd e(9, 1);
  e << 1, 100, 2, 3, 4, 10, 20, 40, 30;
  const std::vector<int> l = {1, 1, 1, 1, 1, 0, 0, 0, 0};
  const ClassifierFit robust = trainClassifier(e, l, {}, GaussianFit::kRobust);
  const ClassifierFit moments = trainClassifier(e, l);
  ASSERT_EQ(robust.classifier.phi.size(), 1u);
  EXPECT_NEAR(robust.classifier.phi[0].mu_pos, 3.0, 1e-12);
  EXPECT_NEAR(moments.classifier.phi[0].mu_pos, 22.0, 1e-12);
  EXPECT_GT(robust.classifier.probability(Eigen::VectorXd::Constant(1, 3.0)),
            robust.classifier.probability(Eigen::VectorXd::Constant(1, 20.0)));
}

TEST(Training, CheapestThresholdAgreesWithBruteForce) {
  std::mt19937_64 rng(20061);  // fixed seed: the same cases every run
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::pair<double, bool>> scored;
    const int n = 1 + trial % 40;
    for (int k = 0; k < n; ++k) {
      // Coarse scores so that ties occur; correct pairs score higher on average.
      const bool correct = u(rng) < 0.3;
      const double p = std::round((correct ? 0.4 + 0.6 * u(rng) : u(rng)) * 20.0) / 20.0;
      scored.emplace_back(p, correct);
    }
    const double cost = 1.0 + trial % 12, floor = 0.1;
    auto total = [&](double t) {
      double c = 0.0;
      for (const auto& [p, correct] : scored)
        c += correct ? (p < t ? cost : 0.0) : (p >= t ? 1.0 : 0.0);
      return c;
    };
    double want_t = floor, want = total(floor);
    std::vector<double> ts;
    for (const auto& [p, correct] : scored)
      if (p >= floor) ts.push_back(p);
    std::sort(ts.begin(), ts.end());
    for (double t : ts) {
      if (total(t) < want) {
        want = total(t);
        want_t = t;
      }
    }
    const double got = cheapestThreshold(scored, cost, floor);
    EXPECT_EQ(got, want_t) << "trial " << trial;
    EXPECT_GE(got, floor);
  }
  // Hand case: correct pairs at 0.9 and 0.3, incorrect ones at 0.5, 0.4 and 0.2. Cost 1:
  // t = 0.9 misses one correct pair and keeps no incorrect one (1); t = 0.3 keeps two (2).
  // Cost 10: missing the 0.3 costs 10, so t = 0.3 (2), the smallest t with the least cost.
  const std::vector<std::pair<double, bool>> hand = {
      {0.9, true}, {0.3, true}, {0.5, false}, {0.4, false}, {0.2, false}};
  EXPECT_EQ(cheapestThreshold(hand, 1.0, 0.1), 0.9);
  EXPECT_EQ(cheapestThreshold(hand, 10.0, 0.1), 0.3);
  EXPECT_EQ(cheapestThreshold(hand, 10.0, 0.95), 0.95);  // never below the floor
  EXPECT_EQ(cheapestThreshold({}, 10.0, 0.1), 0.1);
}

}  // namespace
}  // namespace mineloop::matcher
