#pragma once
/// The nearest point of a 2D set found by walking its Delaunay graph from a point near it: the
/// k-d tree's hinted query made in a few distance computations (kdtree.cpp uses it in 2D).
///
/// Two properties of a Delaunay triangulation (any of them, when points are cocircular):
/// (a) if v is not the nearest point to q, some neighbour of v is at most as far from q as v
///     (the segment from v to q leaves v's Voronoi cell through an edge shared with a
///     neighbour u, at a point x with |x - u| = |x - v|, so |q - u| <= |q - x| + |x - v| =
///     |q - v|): descending from any vertex to a strictly nearer neighbour ends at the nearest
///     point unless ties stop it;
/// (b) the second nearest point w to q is a neighbour of the nearest v (the disc about q
///     through w, shrunk towards w until it meets v, is empty with only v and w on it).
/// So when every neighbour of v is farther than v by a clear margin, v is the one nearest point
/// and every other point is at least as far as v's nearest neighbour: no rounding of the
/// single-precision distances the tree compares can make another point as near. The walk then
/// returns v, which is the point the tree's search returns; otherwise it declines and the tree
/// is searched.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace mineloop::matcher {

class DelaunayWalk {
 public:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  /// The Delaunay graph of `points` (the tree's single-precision copies, by index). Points
  /// that are not finite, or fewer than three points not all on a line: no graph, and every
  /// walk declines.
  explicit DelaunayWalk(const std::vector<Eigen::Vector2f>& points);

  bool usable() const { return !first_.empty(); }

  /// The index of the point nearest `q`, descending from point `start`, when no other point
  /// comes within kMargin of its squared distance [m^2] (relative) and no other point has its
  /// coordinates; kNone otherwise (the caller then searches the tree), and from a start that
  /// shares its coordinates with another point.
  std::uint32_t nearest(const Eigen::Vector2f& q, std::uint32_t start) const;

  /// Relative margin on squared distances: single-precision rounding moves a squared
  /// distance by at most about 3 units in the last place (4e-7), far below it.
  static constexpr float kMargin = 1e-5f;

 private:
  struct Neighbour {
    float x, y;           ///< [m] its coordinates, next to its index for the walk's reads
    std::uint32_t index;  ///< into the points
  };
  std::vector<Eigen::Vector2f> points_;
  std::vector<std::uint32_t> first_;      ///< point k's neighbours: [first_[k], first_[k + 1])
  std::vector<Neighbour> neighbours_;
  std::vector<std::uint8_t> shared_;  ///< 1: another point has the same coordinates
};

}  // namespace mineloop::matcher
