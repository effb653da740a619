#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "matcher/compare.hpp"
#include "matcher/parallel.hpp"
#include "matcher/strided.hpp"

namespace mineloop::matcher {
namespace {

/// A 2D cell's hash: the two cell indices mixed (splitmix64's finaliser on the second).
struct CellHash {
  std::size_t operator()(const std::pair<long long, long long>& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.second) + 0x9e3779b97f4a7c15ull;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    return static_cast<std::size_t>((h ^ (h >> 31)) ^ static_cast<std::uint64_t>(c.first));
  }
};

/// The 3D points within scan3d_range of the node (horizontally), with their normals (zero
/// where the record has none). The scan is already in the node frame.
void cropped3d(const NodeRecord& node, const PrepareSettings& s, PointList<3>& points,
               std::vector<Eigen::Vector3d>& normals) {
  points.reserve(node.points3d.size());
  normals.reserve(node.points3d.size());
  for (std::size_t k = 0; k < node.points3d.size(); ++k) {
    const Eigen::Vector3d& p = node.points3d[k];
    if (!p.allFinite() || p.head<2>().norm() > s.scan3d_range) continue;
    points.push_back(p);
    normals.push_back(k < node.normals3d.size() ? node.normals3d[k] : Eigen::Vector3d::Zero());
  }
}

}  // namespace

PreparedNode prepareNode(const NodeRecord& node, const PrepareSettings& s, bool with_target3d) {
  PreparedNode out;
  out.id = node.id;
  out.degree = node.degree;
  out.radius = node.radius;
  // 2D: centred on the Voronoi node, cropped, one point per cell (first in scan order).
  PointList<2> centred;
  std::unordered_set<std::pair<long long, long long>, CellHash> seen;
  seen.reserve(node.map2d.size());
  for (const Eigen::Vector2d& p : node.map2d) {
    const Eigen::Vector2d q = p - node.position;
    if (!q.allFinite() || q.norm() > s.map2d_range) continue;
    if (s.map2d_cell > 0.0) {
      const std::pair<long long, long long> cell{std::llround(std::floor(q.x() / s.map2d_cell)),
                                                 std::llround(std::floor(q.y() / s.map2d_cell))};
      if (!seen.insert(cell).second) continue;
    }
    centred.push_back(q);
  }
  out.source2d = strided(centred, s.max_source2d);
  out.order2d = coherentOrder<2>(out.source2d);
  out.tree2d = KdTree<2>(std::move(centred));
  // 3D: cropped; the source strided from the points, normals kept beside their points.
  PointList<3> points;
  std::vector<Eigen::Vector3d> normals;
  cropped3d(node, s, points, normals);
  out.source3d = strided(points, s.max_source3d);
  out.order3d = coherentOrder<3>(out.source3d);
  out.source_normals3d = strided(normals, s.max_source3d);
  if (with_target3d) {
    out.target3d.normals = std::move(normals);
    out.target3d.tree = KdTree<3>(std::move(points));
  }
  return out;
}

Target3d prepareTarget3d(const NodeRecord& node, const PrepareSettings& s) {
  PointList<3> points;
  Target3d out;
  cropped3d(node, s, points, out.normals);
  out.tree = KdTree<3>(std::move(points));
  return out;
}

std::vector<PreparedNode> prepareNodes(const std::vector<NodeRecord>& nodes,
                                       const PrepareSettings& settings) {
  std::vector<PreparedNode> out(nodes.size());
  parallelFor(nodes.size(), [&](std::size_t k) { out[k] = prepareNode(nodes[k], settings); });
  return out;
}

}  // namespace mineloop::matcher
