#pragma once
/// Thinning a 3D scan to one point per voxel (the registration baselines' input).
#include <Eigen/Core>
#include <vector>

namespace mineloop::matcher {

/// The points within `max_range` [m] of the node horizontally (finite ones only), thinned to
/// the centroid of each `voxel` [m] cube: cubes in key order, points summed in scan order, so
/// the result does not depend on anything but the input.
std::vector<Eigen::Vector3f> voxelCentroids(const std::vector<Eigen::Vector3d>& points_node,
                                            double max_range, double voxel);

}  // namespace mineloop::matcher
