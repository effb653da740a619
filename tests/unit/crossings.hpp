#pragma once
// Synthetic cross-cut observations for matcher tests: four square pillars seen from the node,
// and a small mine of them (four places, three visits each) whose radii let impostors through
// the radius test.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "matcher/node.hpp"

namespace mineloop::matcher::test_data {

/// A cross-cut seen from its node: the faces of four square pillars of half-size h whose
/// near corners sit at (+-a, +-b), sampled every 2 cm, with a node offset `at`.
inline NodeRecord crossing(double a, double b, double h, const Eigen::Vector2d& at, double yaw) {
  NodeRecord r;
  r.degree = 4;
  r.radius = std::hypot(a, b);
  r.position = at;
  const Eigen::Rotation2Dd R(yaw);
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector2d c(sx * (a + h), sy * (b + h));  // pillar centre
      for (double t = -h; t <= h; t += 0.02)
        for (const Eigen::Vector2d& p : {Eigen::Vector2d(c.x() + t, c.y() - h),
                                         Eigen::Vector2d(c.x() + t, c.y() + h),
                                         Eigen::Vector2d(c.x() - h, c.y() + t),
                                         Eigen::Vector2d(c.x() + h, c.y() + t)})
          r.map2d.push_back(at + R * p);
    }
  return r;
}

/// Three visits of four places (ids are positions; place = id % 4), each with a 3D scan of its
/// map's points at three heights.
inline std::vector<NodeRecord> crossings() {
  std::vector<NodeRecord> nodes;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> yaw(-3.0, 3.0);
  // Radii within 0.02 m of each other, so that the radius test lets impostors through.
  const double gaps[4][2] = {{2.5, 3.0}, {3.0, 2.5}, {2.7, 2.8}, {2.6, 2.9}};
  for (int visit = 0; visit < 3; ++visit)
    for (int place = 0; place < 4; ++place) {
      NodeRecord r = crossing(gaps[place][0], gaps[place][1], 3.0,
                              Eigen::Vector2d(visit * 0.7, -visit * 0.3), yaw(rng));
      r.id = static_cast<int>(nodes.size());
      r.radius += 0.01 * visit;
      for (int k = 0; k < 400; ++k) {
        const Eigen::Vector2d& p = r.map2d[k * r.map2d.size() / 400];
        for (const double z : {0.2, 1.0, 1.8}) {
          r.points3d.emplace_back(p.x() - r.position.x(), p.y() - r.position.y(), z);
          r.normals3d.push_back(Eigen::Vector3d::UnitX());
        }
      }
      nodes.push_back(std::move(r));
    }
  return nodes;
}

}  // namespace mineloop::matcher::test_data
