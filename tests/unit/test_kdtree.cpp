// The closest-point k-d tree (matcher/kdtree.hpp) on tie-heavy point sets: grid points,
// duplicates, a plane and far queries. It must return what nanoflann's single-nearest search
// returns, point for point (the matcher's bytes depend on it), with or without a hint, and that
// point must be a nearest one up to single precision (against a brute-force scan).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <random>

#include "matcher/kdtree.hpp"

namespace mineloop::matcher {
namespace {

/// nanoflann's own single-nearest search over float copies, as the matcher used it before.
template <int D>
class NanoflannNearest {
 public:
  explicit NanoflannNearest(const PointList<D>& points) : points_(points) {
    for (const Point<D>& p : points_) floats_.push_back(p.template cast<float>());
    adaptor_.points = &floats_;
    tree_ = std::make_unique<Tree>(D, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_->buildIndex();
  }
  std::pair<unsigned, double> nearest(const Point<D>& q) const {
    unsigned index = 0;
    float d2 = std::numeric_limits<float>::infinity();
    const Eigen::Matrix<float, D, 1> qf = q.template cast<float>();
    tree_->knnSearch(qf.data(), 1, &index, &d2);
    return {index, (points_[index] - q).squaredNorm()};
  }

 private:
  struct Adaptor {
    const std::vector<Eigen::Matrix<float, D, 1>>* points = nullptr;
    std::size_t kdtree_get_point_count() const { return points->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][d]; }
    template <class B>
    bool kdtree_get_bbox(B&) const {
      return false;
    }
  };
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, D>;
  PointList<D> points_;
  std::vector<Eigen::Matrix<float, D, 1>> floats_;
  Adaptor adaptor_;
  std::unique_ptr<Tree> tree_;
};

/// A third of the points on a 0.1 m grid, a third duplicates, a third on a plane (z = 0).
template <int D>
PointList<D> tieHeavy(int n, std::mt19937& rng) {
  std::uniform_int_distribution<int> cell(-20, 20);
  std::uniform_real_distribution<double> u(-25.0, 25.0);
  PointList<D> p;
  for (int k = 0; k < n; ++k) {
    Point<D> q;
    if (k % 3 == 0) {
      for (int d = 0; d < D; ++d) q[d] = 0.1 * cell(rng);
    } else if (k % 3 == 1 && !p.empty()) {
      q = p[rng() % p.size()];
    } else {
      for (int d = 0; d < D; ++d) q[d] = d == 2 ? 0.0 : u(rng);
    }
    p.push_back(q);
  }
  return p;
}

template <int D>
void expectNanoflannsAnswers(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cell(-20, 20);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (const int n : {1, 7, 150, 2000}) {
    const PointList<D> points = tieHeavy<D>(n, rng);
    const NanoflannNearest<D> reference(points);
    const KdTree<D> tree(points);
    for (int k = 0; k < 3000; ++k) {
      Point<D> q;
      for (int d = 0; d < D; ++d) q[d] = k % 3 == 0 ? 0.05 * cell(rng) : u(rng);
      if (k % 3 == 1) q = points[k % points.size()] + Point<D>::Constant(1e-7 * (k % 5));
      const auto want = reference.nearest(q), got = tree.nearest(q);
      ASSERT_EQ(got.first, want.first) << "n " << n << " query " << k;
      ASSERT_EQ(got.second, want.second);
      // A hint changes how fast, never what: the answer itself, a random point (a duplicate of
      // the answer among them), a point far off, none.
      const auto far = static_cast<unsigned>((k * 7919u) % points.size());
      for (const unsigned hint : {want.first, far, static_cast<unsigned>(rng() % points.size()),
                                  static_cast<unsigned>(points.size())}) {
        const auto hinted = tree.nearest(q, hint);
        ASSERT_EQ(hinted.first, want.first) << "n " << n << " query " << k << " hint " << hint;
        ASSERT_EQ(hinted.second, want.second);
      }
      double best = std::numeric_limits<double>::infinity();  // brute force
      for (const Point<D>& p : points) best = std::min(best, (p - q).squaredNorm());
      ASSERT_LE(got.second, best * (1.0 + 1e-5) + 1e-9) << "not a nearest point";
    }
  }
}

/// nearestCleared: nanoflann's point, and a clearance that no other point beats, computed as
/// the tree computes distances (single precision, dimension by dimension). A point equal to the
/// one found counts as another point: its clearance is then the distance itself.
template <int D>
void expectClearances(std::uint32_t seed, float guard) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (const int n : {2, 9, 300, 3000}) {
    const PointList<D> points = tieHeavy<D>(n, rng);
    const NanoflannNearest<D> reference(points);
    const KdTree<D> tree(points);
    int cleared = 0;
    for (int k = 0; k < 2000; ++k) {
      Point<D> q;
      for (int d = 0; d < D; ++d) q[d] = u(rng);
      if (k % 2 == 1) q = points[k % points.size()] + Point<D>::Constant(0.01 * (k % 7));
      const auto want = reference.nearest(q);
      const auto got = tree.nearestCleared(q, static_cast<unsigned>(rng() % points.size()), guard);
      ASSERT_EQ(got.index, want.first) << "n " << n << " query " << k;
      ASSERT_EQ(got.squared_distance, want.second);
      float others = std::numeric_limits<float>::infinity();  // brute force, in floats
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (i == got.index) continue;
        float sum = 0.0f;
        for (int d = 0; d < D; ++d) {
          const float t = static_cast<float>(q[d]) - static_cast<float>(points[i][d]);
          sum = d == 0 ? t * t : sum + t * t;
        }
        others = std::min(others, sum);
      }
      ASSERT_LE(got.others2, others) << "a point nearer than the clearance, n " << n;
      cleared += got.others2 > static_cast<float>(got.squared_distance);
    }
    if (n > 2) {
      EXPECT_GT(cleared, 1000) << "the clearance is useless, n " << n;
    }
  }
}

TEST(KdTree, ClearanceIsNeverBeatenIn2d) {
  expectClearances<2>(4, 0.0f);
  expectClearances<2>(5, 0.05f);
}
TEST(KdTree, ClearanceIsNeverBeatenIn3d) {
  expectClearances<3>(6, 0.0f);
  expectClearances<3>(7, 0.01f);
}

TEST(KdTree, ReturnsNanoflannsNearestOnTiesIn2d) { expectNanoflannsAnswers<2>(1); }
TEST(KdTree, ReturnsNanoflannsNearestOnTiesIn3d) { expectNanoflannsAnswers<3>(2); }

TEST(KdTree, EmptyTreeAndCoherentOrderIsAPermutation) {
  const KdTree<3> none(PointList<3>{});
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(std::isinf(none.nearest(Point<3>::Zero()).second));
  std::mt19937 rng(3);
  PointList<2> p = tieHeavy<2>(500, rng);
  p.push_back(Point<2>(std::numeric_limits<double>::quiet_NaN(), 0.0));
  std::vector<std::uint32_t> order = coherentOrder<2>(p);
  ASSERT_EQ(order.size(), p.size());
  EXPECT_EQ(order.back(), p.size() - 1);  // the non-finite point last
  std::sort(order.begin(), order.end());
  for (std::uint32_t k = 0; k < order.size(); ++k) ASSERT_EQ(order[k], k);
}

}  // namespace
}  // namespace mineloop::matcher
