#pragma once
/// The GVD as a plain graph, between CGAL's segment Delaunay graph (gvd.cpp builds it) and the
/// corridor graph read from it (topology.cpp, corridors.cpp): Voronoi vertices with their
/// clearances, the kept Voronoi edges, and the interior points of the curved ones. Internal to
/// worldgen.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include "common/geometry.hpp"
#include "worldgen/gvd.hpp"

namespace mineloop::worldgen::detail {

/// Canonical order of the topology's parts. The segment Delaunay graph of a degenerate
/// layout (four co-circular pillar corners at every crossing of a uniform grid) is not
/// unique, and which triangulation CGAL builds depends on the heap layout; so the order in
/// which chains are walked, and with it the corridor ids, must not. Keys are coordinates
/// rounded to a micrometre, so last-bit differences do not reorder exact ties.
inline long long quantized(double v) {
  return std::llround(v * 1e6);
}

inline std::pair<long long, long long> quantized(const Vec2& p) {
  return {quantized(p.x()), quantized(p.y())};
}

/// Disjoint sets with path halving; a set's root is its smallest element.
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = i;
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

/// The raw GVD graph: Voronoi vertices (finite SDG faces) joined by kept Voronoi edges.
struct RawGraph {
  std::vector<Vec2> position;     ///< [m]
  std::vector<double> clearance;  ///< distance to the vertex's sites [m]; 0 with no position
  std::vector<std::vector<int>> adjacency;
  std::vector<std::pair<int, int>> edges;
  /// Interior points of curved edges (parabolic arcs between a corner and a rib segment),
  /// keyed by (a, b) with a < b and ordered from a to b.
  std::map<std::pair<int, int>, std::vector<Vec2>> arcs;

  /// The points strictly between a and b along their edge, in the order a -> b.
  std::vector<Vec2> between(int a, int b) const;
};

/// The GVD of the obstacles from CGAL's segment Delaunay graph, in free space only, with the
/// branches into contacts between labelled solids removed (gvd.cpp).
RawGraph buildRawGraph(const std::vector<GvdObstacle>& obstacles, double same_rib_ratio);

/// The graph without the removed vertices; ids keep their order. `new_id` maps old to new.
RawGraph compact(const RawGraph& g, const std::vector<bool>& removed,
                 std::vector<int>* new_id_out);

/// A branch of the GVD that ends without reaching a meet point: from its tip up to the first
/// vertex of degree >= 3. Marks the branch's vertices removed and returns them tip first.
std::vector<int> cutBranch(const RawGraph& g, int tip, std::vector<bool>& removed,
                           std::vector<int>& degree, bool stop_at_original_meet = false);

/// Removes the GVD branches that run into a contact between two labelled solids (a roof fall
/// against a pillar): chains from a tip of (near) zero clearance up to the first vertex of
/// degree >= 3. What is left of a blocked corridor then ends at a dead end, as in Choset's
/// GVD.
RawGraph pruneContactBranches(RawGraph g, double eps = 0.05);

/// Length of a polyline [m].
double polylineLength(const std::vector<Vec2>& line);

}  // namespace mineloop::worldgen::detail
