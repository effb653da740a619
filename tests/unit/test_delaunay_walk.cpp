// The walk on the Delaunay graph (matcher/delaunay_walk.hpp) against a brute-force scan: a
// point it returns must be the one nearest point in the tree's single-precision arithmetic,
// nearer than every other point, on random points, on a grid (cocircular everywhere), on walls
// (points on lines, as a 2D map's are) and with points repeated; and it must answer most
// queries, or it would be no faster than the tree.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "matcher/delaunay_walk.hpp"

namespace mineloop::matcher {
namespace {

using Points = std::vector<Eigen::Vector2f>;

float treeDistance(const Eigen::Vector2f& q, const Eigen::Vector2f& p) {
  const float t0 = q.x() - p.x(), t1 = q.y() - p.y();
  return t0 * t0 + t1 * t1;
}

Points randomPoints(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  Points p;
  for (int k = 0; k < n; ++k) p.emplace_back(u(rng), u(rng));
  return p;
}
Points gridPoints(int side) {  // 0.1 m apart
  Points p;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) p.emplace_back(0.1f * i - 3.0f, 0.1f * j + 7.0f);
  return p;
}
Points walls(int n) {  // two ribs of a 5 m corridor and a cross-cut, 0.1 m apart
  Points p;
  for (int k = 0; k < n; ++k) {
    p.emplace_back(0.1f * k, 0.0f);
    p.emplace_back(0.1f * k, 5.0f);
    p.emplace_back(2.0f, 0.1f * k - 4.0f);
  }
  return p;
}
Points withRepeats(Points p, std::mt19937& rng) {
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n / 4; ++k) p.push_back(p[rng() % n]);
  return p;
}

std::uint32_t bruteForceNearest(const Points& points, const Eigen::Vector2f& q) {
  std::uint32_t best = 0;
  for (std::uint32_t i = 1; i < points.size(); ++i)
    if (treeDistance(q, points[i]) < treeDistance(q, points[best])) best = i;
  return best;
}

/// The walk's answer to `q` from `start`, checked against every point; `got` is a nearest
/// point either way (the brute-force one when the walk declines, as the tree's search would
/// give it). False: the walk declined.
bool walkAndCheck(const DelaunayWalk& walk, const Points& points, const Eigen::Vector2f& q,
                  std::uint32_t start, std::uint32_t& got) {
  got = walk.nearest(q, start);
  if (got == DelaunayWalk::kNone) {
    got = bruteForceNearest(points, q);
    return false;
  }
  const float d = treeDistance(q, points[got]);
  for (std::uint32_t i = 0; i < points.size(); ++i)
    if (i != got) {
      EXPECT_LT(d, treeDistance(q, points[i])) << "point " << i << " as near as " << got;
    }
  return true;
}

/// Queries anywhere from random starts (long walks, which may decline), then queries moving a
/// few centimetres at a time from the last answer, as an alignment's iterations make them.
/// Returns the share of those answered.
double answeredShare(const Points& points, std::mt19937& rng) {
  const DelaunayWalk walk(points);
  EXPECT_TRUE(walk.usable());
  std::uniform_real_distribution<float> u(-25.0f, 25.0f), step(-0.03f, 0.03f);
  std::uint32_t got = 0;
  for (int k = 0; k < 2000 && !::testing::Test::HasFailure(); ++k)
    walkAndCheck(walk, points, Eigen::Vector2f(u(rng), u(rng)),
                 static_cast<std::uint32_t>(rng() % points.size()), got);
  int answered = 0, asked = 0;
  for (int path = 0; path < 40 && !::testing::Test::HasFailure(); ++path) {
    Eigen::Vector2f q = points[rng() % points.size()] + Eigen::Vector2f(5.0f * step(rng), 0.0f);
    std::uint32_t last = bruteForceNearest(points, q);
    for (int k = 0; k < 100; ++k, ++asked) {
      q += Eigen::Vector2f(step(rng), step(rng));
      answered += walkAndCheck(walk, points, q, last, got);
      last = got;
    }
  }
  return asked > 0 ? static_cast<double>(answered) / asked : 0.0;
}

TEST(DelaunayWalk, ReturnsTheOneNearestPointOnRandomPoints) {
  std::mt19937 rng(11);
  EXPECT_GT(answeredShare(randomPoints(1500, rng), rng), 0.99);
  EXPECT_GT(answeredShare(randomPoints(5, rng), rng), 0.99);
}

TEST(DelaunayWalk, ReturnsTheOneNearestPointOnAGridAndOnWalls) {
  std::mt19937 rng(12);
  EXPECT_GT(answeredShare(gridPoints(40), rng), 0.99);
  EXPECT_GT(answeredShare(walls(200), rng), 0.99);
}

TEST(DelaunayWalk, DeclinesAtRepeatedPointsAndTies) {
  std::mt19937 rng(13);
  const Points points = withRepeats(walls(100), rng);
  EXPECT_GT(answeredShare(points, rng), 0.7);  // a quarter of the points repeated
  // On a repeated point: two points are nearest.
  EXPECT_EQ(DelaunayWalk(points).nearest(points.back(), 0), DelaunayWalk::kNone);
  // Half-way between two points of a grid 0.25 m apart (every coordinate exact in floats).
  Points grid;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) grid.emplace_back(0.25f * i, 0.25f * j);
  const DelaunayWalk walk(grid);
  const Eigen::Vector2f between(0.125f, 1.0625f);  // (0, 1) and (0.25, 1): points 4 and 14
  ASSERT_EQ(treeDistance(between, grid[4]), treeDistance(between, grid[14]));
  for (const std::uint32_t start : {0u, 4u, 14u, 99u})
    EXPECT_EQ(walk.nearest(between, start), DelaunayWalk::kNone);
  EXPECT_EQ(walk.nearest(Eigen::Vector2f(0.1f, 1.0625f), 99), 4u);
}

TEST(DelaunayWalk, NoGraphWithoutATriangleOrWithNonFinitePoints) {
  for (const Points& p :
       {Points{}, Points{{0.0f, 0.0f}, {1.0f, 0.0f}},
        Points{{0.0f, 0.0f}, {1.0f, 1.0f}, {2.0f, 2.0f}, {3.0f, 3.0f}},  // on a line
        Points{{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, std::numeric_limits<float>::quiet_NaN()}}}) {
    const DelaunayWalk walk(p);
    EXPECT_FALSE(walk.usable()) << p.size() << " points";
    EXPECT_EQ(walk.nearest(Eigen::Vector2f(0.2f, 0.1f), 0), DelaunayWalk::kNone);
  }
  const DelaunayWalk triangle(Points{{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}});
  EXPECT_EQ(triangle.nearest(Eigen::Vector2f(0.9f, 0.1f), 2), 1u);
  EXPECT_EQ(triangle.nearest(Eigen::Vector2f(0.9f, 0.1f), 3), DelaunayWalk::kNone);  // no start
  const Eigen::Vector2f nan(std::numeric_limits<float>::quiet_NaN(), 0.0f);
  EXPECT_EQ(triangle.nearest(nan, 0), DelaunayWalk::kNone);
}

}  // namespace
}  // namespace mineloop::matcher
