#include "worldgen/gvd_graph.hpp"

namespace mineloop::worldgen::detail {

std::vector<Vec2> RawGraph::between(int a, int b) const {
  const auto it = arcs.find({std::min(a, b), std::max(a, b)});
  if (it == arcs.end()) return {};
  std::vector<Vec2> pts = it->second;
  if (a > b) std::reverse(pts.begin(), pts.end());
  return pts;
}

RawGraph compact(const RawGraph& g, const std::vector<bool>& removed,
                 std::vector<int>* new_id_out) {
  const int n = static_cast<int>(g.position.size());
  RawGraph out;
  std::vector<int> new_id(n, -1);
  for (int v = 0; v < n; ++v) {
    if (removed[v]) continue;
    new_id[v] = static_cast<int>(out.position.size());
    out.position.push_back(g.position[v]);
    out.clearance.push_back(g.clearance[v]);
    out.adjacency.emplace_back();
  }
  for (auto [a, b] : g.edges) {
    if (removed[a] || removed[b]) continue;
    const int na = new_id[a], nb = new_id[b];
    out.adjacency[na].push_back(nb);
    out.adjacency[nb].push_back(na);
    out.edges.emplace_back(na, nb);
    const auto it = g.arcs.find({std::min(a, b), std::max(a, b)});
    // New ids keep the old order, so the arc's lower-to-higher direction is unchanged.
    if (it != g.arcs.end()) out.arcs[{std::min(na, nb), std::max(na, nb)}] = it->second;
  }
  if (new_id_out) *new_id_out = std::move(new_id);
  return out;
}

std::vector<int> cutBranch(const RawGraph& g, int tip, std::vector<bool>& removed,
                           std::vector<int>& degree, bool stop_at_original_meet) {
  std::vector<int> chain{tip};
  int cur = tip;
  while (true) {
    removed[cur] = true;
    int next = -1;
    for (int w : g.adjacency[cur]) {
      if (!removed[w]) next = w;
    }
    degree[cur] = 0;
    if (next < 0) break;
    --degree[next];
    chain.push_back(next);
    if (degree[next] != 1) break;  // the branch point (or an isolated piece's far end)
    if (stop_at_original_meet && g.adjacency[next].size() >= 3) break;
    cur = next;
  }
  return chain;
}

RawGraph pruneContactBranches(RawGraph g, double eps) {
  const int n = static_cast<int>(g.position.size());
  std::vector<bool> removed(n, false);
  std::vector<int> degree(n, 0);
  for (int v = 0; v < n; ++v) degree[v] = static_cast<int>(g.adjacency[v].size());
  for (int tip = 0; tip < n; ++tip) {
    if (removed[tip] || degree[tip] != 1 || g.clearance[tip] >= eps) continue;
    // Stop at the meet point the branch came from, even when a second contact branch from
    // the same point has already been cut: what remains there is the dead end.
    cutBranch(g, tip, removed, degree, true);
  }
  return compact(g, removed, nullptr);
}

double polylineLength(const std::vector<Vec2>& line) {
  double len = 0.0;
  for (std::size_t k = 1; k < line.size(); ++k) len += (line[k] - line[k - 1]).norm();
  return len;
}

}  // namespace mineloop::worldgen::detail
