#pragma once
/// The k-d tree TrICP's closest points come from: nanoflann's tree over single-precision
/// copies of the points, built once per point set and then laid out flat for the queries.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace mineloop::matcher {

template <int D>
using Point = Eigen::Matrix<double, D, 1>;
template <int D>
using PointList = std::vector<Point<D>>;

/// A k-d tree over a fixed point set: built once, queried by every alignment. The split
/// planes are nanoflann's (leaves of at most 10 points); the search is nanoflann's
/// single-nearest search step for step (same visiting order, same float arithmetic, same
/// pruning, ties to the first point met), so it returns the point nanoflann returns, but it
/// walks a flat node array and reads the leaves' points from one contiguous block in leaf
/// order instead of through nanoflann's index permutation.
template <int D>
class KdTree {
 public:
  /// `walk`: in 2D, hinted queries are answered by a walk on the points' Delaunay graph
  /// wherever the walk can certify its answer (delaunay_walk.hpp), and by the search
  /// otherwise: the same answers, in a few distance computations. False: always the search
  /// (to measure one against the other).
  explicit KdTree(PointList<D> points, bool walk = true);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  const PointList<D>& points() const;
  bool empty() const { return points().empty(); }
  /// Index and squared distance [m^2] of the point nearest `query`: the tree searches in
  /// single precision, the distance to the point found is then computed in double.
  std::pair<unsigned, double> nearest(const Point<D>& query) const;
  /// The same point as `nearest(query)`, found faster when the point of index `hint` is near
  /// it (the previous iteration's closest point in an alignment): the search starts with that
  /// point's distance as the bound to beat, so it prunes from its first leaf on. Of equally
  /// near points it still returns the first the unbounded search meets. `hint` out of range:
  /// no hint. In 2D the walk (see the constructor) answers first when it can.
  std::pair<unsigned, double> nearest(const Point<D>& query, unsigned hint) const;
  /// nearest(query, hint), and a lower bound `others2` [m^2] on the single-precision squared
  /// distance from `query` to every other point: the search goes on `guard` [m] past the
  /// nearest point, so the bound is at least the second nearest's distance or
  /// (d + guard)^2, whichever is less. An alignment uses it to keep a closest point while the
  /// query moves less than the clearance allows (tricp.cpp).
  struct Cleared {
    unsigned index = 0;
    double squared_distance = 0.0;  ///< [m^2] as nearest() returns it
    float others2 = 0.0f;           ///< [m^2]
  };
  Cleared nearestCleared(const Point<D>& query, unsigned hint, float guard) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The points' indices in Morton (Z-curve) order of their coordinates: a k-d tree answers
/// queries made in this order faster (consecutive queries walk nearly the same path, so its
/// nodes are in cache and its branches predicted). A rigid motion keeps neighbours neighbours,
/// so the order of a source cloud serves every iteration of an alignment. Queries are
/// independent: the order changes no result. Non-finite points come last.
template <int D>
std::vector<std::uint32_t> coherentOrder(const PointList<D>& points);

}  // namespace mineloop::matcher
