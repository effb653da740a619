#pragma once
/// The 3D scan at a node as the matcher wants it (the paper, Sec. 3.3): one point per 5 cm
/// voxel, with normals. PCL's VoxelGrid does the downsampling (this is the only file that sees
/// PCL); normals are PCA of the nearest neighbours from a nanoflann k-d tree (DEPENDENCIES.md,
/// trap 1: Debian's PCL k-d tree is slow per query).
#include <Eigen/Core>
#include <vector>

namespace mineloop::robot {

struct CloudWithNormals {
  std::vector<Eigen::Vector3f> points;   ///< [m]
  std::vector<Eigen::Vector3f> normals;  ///< unit; (0, 0, 0) where too few neighbours
};

struct CloudSettings {
  double voxel = 0.05;  ///< [m] voxel edge
  int normal_neighbours = 12;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< normals are flipped to face it
};

/// Centroid of each occupied voxel, in a deterministic order (voxel index order).
std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points,
                                             double voxel);

CloudWithNormals downsampleWithNormals(const std::vector<Eigen::Vector3f>& points,
                                       const CloudSettings& settings = {});

}  // namespace mineloop::robot
