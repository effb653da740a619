#pragma once
/// The grid node detection works on (robot/node_detection.hpp, steps 1 and 2): occupancy
/// with ray-traced free space, then the exact Euclidean feature transform of the occupied
/// cells. Internal to the robot library.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "robot/node_detection.hpp"

namespace mineloop::robot::detection {

/// A square grid of cells `res` wide whose cell (0, 0) has its corner at `lo`.
struct Grid {
  int w = 0, h = 0;
  double res = 0.05;   ///< [m]
  Eigen::Vector2d lo;  ///< corner of cell (0, 0) [m]
  int index(int x, int y) const { return y * w + x; }
  int x(int c) const { return c % w; }
  int y(int c) const { return c / w; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h; }
  std::size_t cells() const { return static_cast<std::size_t>(w) * h; }
  Eigen::Vector2i cell(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - lo.x()) / res)),
            static_cast<int>(std::floor((p.y() - lo.y()) / res))};
  }
  Eigen::Vector2d centre(int x, int y) const {
    return lo + res * Eigen::Vector2d(x + 0.5, y + 0.5);
  }
};

/// Step 1: hits where beams end, passes where they cross; a cell is occupied when its hits are
/// at least `occupied_ratio` of the beams through it and it is not an isolated return.
struct Occupancy {
  std::vector<std::uint32_t> hits, passes;
  std::vector<Eigen::Vector2d> point_sum;  ///< sum of the returns in each cell [m]
  std::vector<char> occupied, known_free;
};
Occupancy occupancy(const LocalMap2d& map, const Grid& g, double occupied_ratio);

/// Step 2: the nearest occupied cell of every cell (-1: none) and the distance to it [m]
/// (Felzenszwalb & Huttenlocher, "Distance transforms of sampled functions", 2012: columns,
/// then rows).
struct FeatureTransform {
  std::vector<int> feature;
  std::vector<double> dist;  ///< [m]
};
FeatureTransform featureTransform(const std::vector<char>& occupied, const Grid& g);

}  // namespace mineloop::robot::detection
