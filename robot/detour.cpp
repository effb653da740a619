// The shortest drive between two junctions over the corridors still open (robot/route.hpp).
#include <functional>
#include <queue>

#include "robot/route.hpp"

namespace mineloop::robot {

std::optional<std::vector<Leg>> detour(const worldgen::Topology& topo, int from, int to,
                                       const std::set<int>& closed) {
  const int nj = static_cast<int>(topo.junctions.size());
  if (from < 0 || to < 0 || from >= nj || to >= nj) return std::nullopt;
  // Dijkstra over the junctions; each junction keeps the corridor (index, backwards) it was
  // reached by. Ties keep the corridor met first, so the drive is the same on every run.
  std::vector<double> dist(nj, 1e300);
  std::vector<std::pair<int, bool>> via(nj, {-1, false});
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[from] = 0.0;
  queue.push({0.0, from});
  while (!queue.empty()) {
    const auto [d, j] = queue.top();
    queue.pop();
    if (d > dist[j] || j == to) continue;
    for (std::size_t c = 0; c < topo.corridors.size(); ++c) {
      const worldgen::Corridor& C = topo.corridors[c];
      if (closed.count(C.id) || C.from < 0 || C.to < 0 || C.from >= nj || C.to >= nj ||
          C.polyline.size() < 2 || (C.from != j && C.to != j))
        continue;
      const bool backwards = C.from != j;
      const int next = backwards ? C.from : C.to;
      if (d + C.length < dist[next]) {
        dist[next] = d + C.length;
        via[next] = {static_cast<int>(c), backwards};
        queue.push({dist[next], next});
      }
    }
  }
  if (dist[to] >= 1e300) return std::nullopt;
  std::vector<Leg> legs;
  for (int j = to; j != from;) {
    const auto [c, backwards] = via[j];
    legs.push_back(legAlong(topo, topo.corridors[c], backwards));
    j = legs.back().from_junction;
  }
  return std::vector<Leg>(legs.rbegin(), legs.rend());
}

}  // namespace mineloop::robot
