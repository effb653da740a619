#include "matcher/voxel_thin.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace mineloop::matcher {

std::vector<Eigen::Vector3f> voxelCentroids(const std::vector<Eigen::Vector3d>& points,
                                            double max_range, double voxel) {
  std::vector<std::pair<std::array<long long, 3>, std::size_t>> keyed;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& p = points[k];
    if (!p.allFinite() || p.head<2>().norm() > max_range) continue;
    keyed.push_back({{static_cast<long long>(std::floor(p.x() / voxel)),
                      static_cast<long long>(std::floor(p.y() / voxel)),
                      static_cast<long long>(std::floor(p.z() / voxel))},
                     k});
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Eigen::Vector3f> out;
  for (std::size_t a = 0; a < keyed.size();) {
    std::size_t b = a;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; b < keyed.size() && keyed[b].first == keyed[a].first; ++b) sum += points[keyed[b].second];
    out.push_back((sum / static_cast<double>(b - a)).cast<float>());
    a = b;
  }
  return out;
}

}  // namespace mineloop::matcher
