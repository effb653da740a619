#include "robot/cloud.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <nanoflann.hpp>
#include <numeric>
#include <tuple>

namespace mineloop::robot {
namespace {

struct Adaptor {
  const std::vector<Eigen::Vector3f>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, 3>;

/// The unit normal at point i: the eigenvector of the smallest eigenvalue of its k nearest
/// neighbours' covariance (PCA), turned towards the viewpoint; zero with fewer than 3.
Eigen::Vector3f pcaNormal(const std::vector<Eigen::Vector3f>& points, const Tree& tree,
                          std::size_t i, std::size_t k, const Eigen::Vector3f& viewpoint,
                          std::vector<unsigned>& idx, std::vector<float>& d2) {
  const std::size_t found = tree.knnSearch(points[i].data(), k, idx.data(), d2.data());
  if (found < 3) return Eigen::Vector3f::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < found; ++j) mean += points[idx[j]].cast<double>();
  mean /= static_cast<double>(found);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < found; ++j) {
    const Eigen::Vector3d d = points[idx[j]].cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3f n = eig.eigenvectors().col(0).cast<float>();  // smallest eigenvalue
  if (n.dot(viewpoint - points[i]) < 0.0f) n = -n;
  return n;
}

}  // namespace

std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points,
                                             double voxel) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->reserve(points.size());
  for (const auto& p : points) in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::PointXYZ> out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  grid.setLeafSize(static_cast<float>(voxel), static_cast<float>(voxel), static_cast<float>(voxel));
  grid.filter(out);
  std::vector<Eigen::Vector3f> result;
  result.reserve(out.size());
  for (const auto& p : out) result.emplace_back(p.x, p.y, p.z);
  // VoxelGrid sorts by voxel index already; sort again by the coordinates so the order does not
  // depend on PCL's internals.
  std::sort(result.begin(), result.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  });
  return result;
}

CloudWithNormals downsampleWithNormals(const std::vector<Eigen::Vector3f>& points,
                                       const CloudSettings& s) {
  CloudWithNormals out;
  out.points = voxelDownsample(points, s.voxel);
  out.normals.assign(out.points.size(), Eigen::Vector3f::Zero());
  if (out.points.size() < 3) return out;
  const Adaptor adaptor{out.points};
  Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  const std::size_t k =
      std::min<std::size_t>(static_cast<std::size_t>(s.normal_neighbours), out.points.size());
  // Each point's normal from its own neighbours: in parallel, the same values whatever the
  // number of threads.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.points.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      std::vector<unsigned> idx(k);  // nanoflann 1.4: the tree's index type
                      std::vector<float> d2(k);
                      for (std::size_t i = range.begin(); i != range.end(); ++i)
                        out.normals[i] = pcaNormal(out.points, tree, i, k, s.viewpoint, idx, d2);
                    });
  return out;
}

}  // namespace mineloop::robot
