#pragma once
/// Retrieval before registration: a cheap stage that keeps, for each observation, only the
/// pairs with its K most similar observations of the same detected degree, so that the 2D and
/// 3D alignments run on about N K pairs instead of N^2.
///
/// The descriptor is a radius signature of the 2D local map, invariant to rotation about the
/// node: the occupied cells of the map (cell x cell), counted in rings of ring_width around
/// the node out to range, each ring's count divided by the cells on its circumference
/// (2 pi r / cell), followed by radius_weight x the Voronoi radius. A pillar corner or a rib
/// at distance r fills ring r; so the signature holds the junction's clearances, which is what
/// tells two junctions of one mine apart (matcher/README.md has the measurement that chose it
/// over Scan Context's ring key). Distances are Euclidean in that space.
#include <Eigen/Core>
#include <vector>

#include "matcher/node.hpp"
#include "matcher/params.hpp"

namespace mineloop::matcher {

struct RetrievalSettings {
  int k = 0;                   ///< neighbours kept per observation; 0: the stage is off
  double range = 15.0;         ///< [m] rings out to this distance from the node
  double ring_width = 0.25;    ///< [m]
  double cell = 0.1;           ///< [m] occupancy cell of the 2D map
  double radius_weight = 4.0;  ///< [1/m] weight of the Voronoi radius [m] in the signature
};

/// The stage's declared parameters, named "retrieval.NAME" (scenario keys matcher.retrieval.*).
const std::vector<ParamDecl>& retrievalParams();
/// The settings of declared values (the paper matcher's ParamValues hold them).
RetrievalSettings retrievalSettings(const ParamValues& values);

/// The radius signature of one observation (see above); its 2D map is read about
/// node.position. std::invalid_argument when the settings are out of their ranges.
Eigen::VectorXd radiusSignature(const NodeRecord& node, const RetrievalSettings& settings);

/// The pairs the stage keeps: (i, j) by position is kept when j is among the k nearest
/// signatures of i's degree seen from i, or i among those seen from j, so the kept set is
/// symmetric. Ties in distance go to the smaller position. Memory: N k.
class RetrievalSet {
 public:
  RetrievalSet() = default;
  explicit RetrievalSet(std::vector<std::vector<int>> nearest) : nearest_(std::move(nearest)) {}
  bool kept(int i, int j) const;
  /// Positions of the k nearest of observation i (sorted by position).
  const std::vector<int>& nearest(int i) const { return nearest_.at(i); }
  std::size_t size() const { return nearest_.size(); }

 private:
  std::vector<std::vector<int>> nearest_;
};

/// The k nearest observations of the same degree for every observation, by a k-d tree per
/// degree (nanoflann, exact search). std::invalid_argument when the sizes differ or k < 1.
RetrievalSet retrieve(const std::vector<Eigen::VectorXd>& signatures,
                      const std::vector<int>& degrees, int k);

/// radiusSignature of every node (in parallel), then retrieve.
RetrievalSet retrieveNodes(const std::vector<NodeRecord>& nodes, const RetrievalSettings& s);

}  // namespace mineloop::matcher
