#pragma once
/// What the matcher knows of one node observation: only what a robot sensed, in its own frames
/// (no simulator type), so that the matcher runs on real robot data as well.
#include <Eigen/Core>
#include <vector>

namespace mineloop::matcher {

struct NodeRecord {
  int id = 0;
  int degree = 0;                                      ///< detected
  double radius = 0.0;                                 ///< [m] Voronoi radius, detected
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< node in the 2D map's frame [m]
  std::vector<Eigen::Vector2d> map2d;                  ///< 2D local map, 360 deg [m]
  /// 3D scan at the node, in the node frame: the 2D map's axes (x, y; z up from the vehicle)
  /// with the origin moved to the node [m]; one unit normal per point.
  std::vector<Eigen::Vector3d> points3d;
  std::vector<Eigen::Vector3d> normals3d;
};

}  // namespace mineloop::matcher
