#pragma once
/// The corridors of the GVD graph, once its vertices are grouped into junction clusters:
/// every chain leaving a cluster walked to the next one, the loops with no junction on them,
/// the heading of each corridor at each of its junctions, a canonical numbering and the
/// corridors' bends. Internal to worldgen (topology.cpp).
#include <vector>

#include "worldgen/gvd_graph.hpp"

namespace mineloop::worldgen::detail {

/// A corridor leaving a junction cluster.
struct Exit {
  int cluster;
  int corridor;
  std::vector<Vec2> outward;  ///< the corridor's GVD points from the junction outwards [m]
};

struct TracedCorridors {
  /// `from` and `to` hold cluster indices (-1: none) until the junctions are numbered.
  std::vector<Corridor> corridors;
  std::vector<Exit> exits;
};

/// Walks each chain leaving a cluster (`cluster[v]`: the cluster of vertex v, -1 for none)
/// until it reaches a cluster or ends, then the loops that meet no cluster (around the single
/// pillar of a 1 x 1 mine).
TracedCorridors traceCorridors(const RawGraph& g, const std::vector<int>& cluster);

/// Adds each exit to its junction's degree, corridors and headings. A heading is the
/// direction of the corridor's own GVD chain just outside the junction (from 1 to 2.5 radii
/// out), not the direction from the junction centre, which for a T lies off the
/// through-corridor's centre line.
void addExits(const std::vector<Exit>& exits, std::vector<Junction>& junctions);

/// Orients each corridor from the lower junction id to the higher (a loop through one
/// junction by the lexicographic order of its quarter points), sorts corridors by their
/// ends and their midpoint, renumbers them and remaps the junctions' corridor lists, which
/// end sorted by heading.
void canonicalizeCorridors(std::vector<Corridor>& corridors, std::vector<Junction>& junctions);

/// Bends along the corridors, away from the junctions at their ends; a loop without
/// junctions is walked twice so that a bend at its arbitrary start is seen once.
std::vector<Bend> findAllBends(const std::vector<Corridor>& corridors,
                               const std::vector<Junction>& junctions,
                               const GvdSettings& settings);

}  // namespace mineloop::worldgen::detail
