// The corridor graph of a plan (gvd.hpp): the GVD graph of gvd.cpp with its dead-end stubs cut
// off, its meet points grouped into junctions, its corridors traced between them
// (corridors.cpp), and every part numbered in a canonical order.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <map>
#include <utility>

#include "worldgen/corridors.hpp"
#include "worldgen/gvd_graph.hpp"

namespace mineloop::worldgen {
namespace detail {
namespace {

/// Bucket grid over points for radius queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec2>& points, const std::vector<int>& ids, double cell)
      : cell_(cell) {
    for (std::size_t k = 0; k < ids.size(); ++k) {
      buckets_[key(points[ids[k]])].push_back(ids[k]);
    }
  }
  template <typename F>
  void near(const Vec2& p, F&& visit) const {
    const auto [cx, cy] = cellOf(p);
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = buckets_.find(pack(cx + dx, cy + dy));
        if (it == buckets_.end()) continue;
        for (int id : it->second) visit(id);
      }
    }
  }

 private:
  std::pair<long, long> cellOf(const Vec2& p) const {
    return {static_cast<long>(std::floor(p.x() / cell_)),
            static_cast<long>(std::floor(p.y() / cell_))};
  }
  static long long pack(long x, long y) {
    return (static_cast<long long>(x) << 32) ^ (y & 0xFFFFFFFF);
  }
  long long key(const Vec2& p) const {
    const auto [x, y] = cellOf(p);
    return pack(x, y);
  }
  double cell_;
  std::map<long long, std::vector<int>> buckets_;
};

/// A dead-end stub: a branch from a tip to its branch point. It is a dead end, not a
/// corridor: a stub does not count in a junction's degree (a roof fall turns an X into a T).
struct Stub {
  DeadEnd dead_end;
  int branch = -1;  // vertex in the reduced graph
};

struct Reduced {
  RawGraph graph;  // the GVD without its stubs
  std::vector<Stub> stubs;
};

/// Junction clusters: meet points (GVD vertices of degree >= 3) whose clearance disks overlap,
/// with the GVD points inside their disks.
struct Clusters {
  std::vector<int> of;                  // the cluster of each vertex; -1: none
  std::vector<std::vector<int>> meets;  // the meet points of each cluster
};

/// Every kept Voronoi edge as drawn segments, its arc's points included.
std::vector<GvdSegment> drawnGvd(const RawGraph& full) {
  std::vector<GvdSegment> gvd;
  for (auto [a, b] : full.edges) {
    Vec2 prev = full.position[a];
    for (const Vec2& p : full.between(a, b)) {
      gvd.push_back({prev, p});
      prev = p;
    }
    gvd.push_back({prev, full.position[b]});
  }
  return gvd;
}

/// The dead end of a stub, from its chain of vertices (tip first).
DeadEnd deadEndOf(const RawGraph& full, const std::vector<int>& chain) {
  std::vector<Vec2> line;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    if (k > 0) {
      for (const Vec2& p : full.between(chain[k - 1], chain[k])) line.push_back(p);
    }
    line.push_back(full.position[chain[k]]);
  }
  DeadEnd d;
  d.position = full.position[chain.front()];
  const Vec2 out_dir = line.size() >= 2 ? line[1] - line[0] : Vec2(1, 0);
  d.direction = out_dir.norm() > 0 ? out_dir.normalized() : Vec2(1, 0);
  d.stub_length = polylineLength(line);
  return d;
}

/// Cuts every branch that starts at a tip of the GVD as built, up to its branch point.
Reduced cutStubs(const RawGraph& full, double same_rib_ratio) {
  const int nf = static_cast<int>(full.position.size());
  std::vector<bool> removed(nf, false);
  std::vector<int> degree(nf);
  for (int v = 0; v < nf; ++v) degree[v] = static_cast<int>(full.adjacency[v].size());
  std::vector<std::pair<std::vector<int>, int>> cut;  // chain, branch (old ids)
  for (int tip = 0; tip < nf; ++tip) {
    if (removed[tip] || full.adjacency[tip].size() != 1) continue;  // original tips only
    std::vector<int> chain = cutBranch(full, tip, removed, degree, true);
    const int branch = chain.size() >= 2 && !removed[chain.back()] ? chain.back() : -1;
    cut.emplace_back(std::move(chain), branch);
  }
  Reduced out;
  std::vector<int> new_id;
  out.graph = compact(full, removed, &new_id);
  for (const auto& [chain, branch] : cut) {
    // A piece of GVD joined to nothing (two tips): with same-rib edges, the few kept past
    // where a dead end's GVD stops. It is no corridor and no dead end.
    if (same_rib_ratio > 0.0 && (branch < 0 || removed[branch])) continue;
    out.stubs.push_back({deadEndOf(full, chain), branch >= 0 ? new_id[branch] : -1});
  }
  return out;
}

/// Independent cycles of a graph: E - V + components (its first Betti number).
int countCycles(const RawGraph& g) {
  const int n = static_cast<int>(g.position.size());
  UnionFind uf(static_cast<std::size_t>(n));
  for (auto [a, b] : g.edges) uf.unite(a, b);
  int components = 0;
  for (int v = 0; v < n; ++v) components += uf.find(v) == static_cast<std::size_t>(v);
  return static_cast<int>(g.edges.size()) - n + components;
}

/// Meet points whose clearance disks overlap, merged; clusters numbered in vertex order.
Clusters mergeMeetPoints(const RawGraph& g, const std::vector<int>& meets, const PointGrid& grid) {
  Clusters clusters;
  clusters.of.assign(g.position.size(), -1);
  UnionFind uf(g.position.size());
  for (int m : meets) {
    grid.near(g.position[m], [&](int o) {
      if ((g.position[m] - g.position[o]).norm() < g.clearance[m] + g.clearance[o]) uf.unite(m, o);
    });
  }
  std::map<std::size_t, int> root_to_cluster;
  for (int m : meets) {
    const auto [it, inserted] =
        root_to_cluster.emplace(uf.find(m), static_cast<int>(clusters.meets.size()));
    if (inserted) clusters.meets.emplace_back();
    clusters.of[m] = it->second;
    clusters.meets[it->second].push_back(m);
  }
  return clusters;
}

/// The junction clusters of the graph; `meet_points` is set to the number of meet points.
Clusters clusterMeetPoints(const RawGraph& g, int& meet_points) {
  const int n = static_cast<int>(g.position.size());
  std::vector<int> meets;
  double max_radius = 0.0;
  for (int v = 0; v < n; ++v) {
    if (g.adjacency[v].size() >= 3) {
      meets.push_back(v);
      max_radius = std::max(max_radius, g.clearance[v]);
    }
  }
  meet_points = static_cast<int>(meets.size());
  if (meets.empty()) return {std::vector<int>(n, -1), {}};
  const PointGrid grid(g.position, meets, std::max(2.0 * max_radius, 1e-3));
  Clusters clusters = mergeMeetPoints(g, meets, grid);
  // GVD points inside a meet point's clearance disk belong to its junction.
  std::vector<int>& cluster = clusters.of;
  for (int v = 0; v < n; ++v) {
    if (cluster[v] >= 0) continue;
    grid.near(g.position[v], [&](int m) {
      if (cluster[v] < 0 && (g.position[v] - g.position[m]).norm() < g.clearance[m]) {
        cluster[v] = cluster[m];
      }
    });
  }
  return clusters;
}

/// The junction of a cluster: at the mean of its meet points, summed in coordinate order so
/// that the mean does not depend on the vertex numbering.
Junction junctionOf(const RawGraph& g, const std::vector<int>& meets,
                    const std::vector<GvdObstacle>& obstacles) {
  Junction j;
  for (int m : meets) j.vertices.push_back(g.position[m]);
  std::sort(j.vertices.begin(), j.vertices.end(),
            [](const Vec2& a, const Vec2& b) { return quantized(a) < quantized(b); });
  Vec2 sum = Vec2::Zero();
  for (const Vec2& v : j.vertices) sum += v;
  j.position = sum / static_cast<double>(meets.size());
  j.radius = clearanceAt(obstacles, j.position);
  j.meet_points = static_cast<int>(meets.size());
  return j;
}

/// A cluster with fewer than three corridors leaving it (a T whose third corridor is a
/// dead-end stub) is no junction: dissolved, so that corridors run through it.
void dissolveThinClusters(const RawGraph& g, Clusters& clusters, std::vector<Junction>& junctions) {
  std::vector<int>& cluster = clusters.of;
  std::vector<int> exits_of(clusters.meets.size(), 0);
  for (std::size_t u = 0; u < g.position.size(); ++u) {
    if (cluster[u] < 0) continue;
    for (int v : g.adjacency[u]) exits_of[cluster[u]] += cluster[v] != cluster[u];
  }
  std::vector<int> remap(clusters.meets.size(), -1);
  std::vector<std::vector<int>> kept_meets;
  std::vector<Junction> kept;
  for (std::size_t c = 0; c < clusters.meets.size(); ++c) {
    if (exits_of[c] < 3) continue;
    remap[c] = static_cast<int>(kept.size());
    kept.push_back(junctions[c]);
    kept_meets.push_back(clusters.meets[c]);
  }
  for (int& c : cluster) c = c >= 0 ? remap[c] : -1;
  junctions = std::move(kept);
  clusters.meets = std::move(kept_meets);
}

/// The junctions in their canonical order: by the nearest naming anchor, then by position.
std::vector<int> junctionOrder(const std::vector<Junction>& junctions,
                               const std::vector<Vec2>& anchors) {
  auto anchorOf = [&](const Vec2& p) {
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < anchors.size(); ++a) {
      const double d = (anchors[a] - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(a);
      }
    }
    return best;
  };
  std::vector<int> order(junctions.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const Vec2 &pa = junctions[a].position, &pb = junctions[b].position;
    const int aa = anchorOf(pa), ab = anchorOf(pb);
    if (aa != ab) return aa < ab;
    return quantized(pa) < quantized(pb);
  });
  return order;
}

/// The dead ends, at the junctions of their stubs' branch points (`junction_of_cluster`:
/// the new id of each cluster), numbered by junction, then by position.
std::vector<DeadEnd> numberDeadEnds(const std::vector<Stub>& stubs, const std::vector<int>& cluster,
                                    const std::vector<int>& junction_of_cluster) {
  std::vector<DeadEnd> dead_ends;
  for (const Stub& st : stubs) {
    DeadEnd d = st.dead_end;
    const int c = st.branch >= 0 ? cluster[st.branch] : -1;
    d.junction = c >= 0 ? junction_of_cluster[c] : -1;
    dead_ends.push_back(d);
  }
  std::sort(dead_ends.begin(), dead_ends.end(), [](const DeadEnd& a, const DeadEnd& b) {
    return std::pair(a.junction, quantized(a.position)) <
           std::pair(b.junction, quantized(b.position));
  });
  for (std::size_t k = 0; k < dead_ends.size(); ++k) dead_ends[k].id = static_cast<int>(k);
  return dead_ends;
}

}  // namespace
}  // namespace detail

int openings(const Topology& topology, const Junction& junction) {
  int n = junction.degree;
  for (const DeadEnd& d : topology.dead_ends)
    n += d.junction == junction.id && d.stub_length > junction.radius;
  return n;
}

double clearanceAt(const std::vector<GvdObstacle>& obstacles, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const GvdObstacle& o : obstacles) {
    // Cheap cull: the distance to the bounding box bounds the distance to the outline.
    Vec2 lo = o.outline.front(), hi = lo;
    for (const Vec2& v : o.outline) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const bool inside_box =
        p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y();
    if (!inside_box) {
      const Vec2 d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec2::Zero());
      if (d.norm() >= best) continue;
    }
    best = std::min(best, distanceToOutline(p, o.outline));
  }
  return best;
}

Topology computeTopology(const std::vector<GvdObstacle>& obstacles, const GvdSettings& settings) {
  using namespace detail;
  const RawGraph full = buildRawGraph(obstacles, settings.same_rib_ratio);
  Topology topo;
  topo.gvd_vertices = static_cast<int>(full.position.size());
  topo.gvd = drawnGvd(full);
  const Reduced reduced = cutStubs(full, settings.same_rib_ratio);
  const RawGraph& g = reduced.graph;
  topo.cycles = countCycles(g);

  Clusters clusters = clusterMeetPoints(g, topo.meet_points);
  std::vector<Junction> junctions;
  for (const std::vector<int>& meets : clusters.meets) {
    junctions.push_back(junctionOf(g, meets, obstacles));
  }
  dissolveThinClusters(g, clusters, junctions);
  TracedCorridors traced = traceCorridors(g, clusters.of);
  addExits(traced.exits, junctions);

  // Stable ids: junctions, then dead ends and the corridors' ends by the junctions' new ids.
  const std::vector<int> order = junctionOrder(junctions, settings.naming_anchors);
  std::vector<int> new_id(junctions.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    new_id[order[k]] = static_cast<int>(k);
    topo.junctions.push_back(std::move(junctions[order[k]]));
    topo.junctions.back().id = static_cast<int>(k);
  }
  topo.dead_ends = numberDeadEnds(reduced.stubs, clusters.of, new_id);
  std::vector<Corridor>& corridors = traced.corridors;
  for (Corridor& c : corridors) {
    c.from = c.from >= 0 ? new_id[c.from] : -1;
    c.to = c.to >= 0 ? new_id[c.to] : -1;
  }
  canonicalizeCorridors(corridors, topo.junctions);
  topo.bends = findAllBends(corridors, topo.junctions, settings);
  topo.corridors = std::move(corridors);
  return topo;
}

}  // namespace mineloop::worldgen
