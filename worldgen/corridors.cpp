#include "worldgen/corridors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <tuple>
#include <utility>

namespace mineloop::worldgen::detail {
namespace {

using DirectedEdges = std::set<std::pair<int, int>>;  // raw edges already walked, (from, to)

/// The first neighbour of `cur` other than `prev`; -1 when there is none.
int nextAlong(const RawGraph& g, int cur, int prev) {
  for (int w : g.adjacency[cur]) {
    if (w != prev) return w;
  }
  return -1;
}

Corridor makeCorridor(int id, const std::vector<Vec2>& line, double min_clearance) {
  Corridor c;
  c.id = id;
  c.polyline = line;
  c.length = polylineLength(line);
  c.min_clearance = min_clearance;
  return c;
}

/// The corridor leaving cluster vertex u towards v0, walked until it reaches a cluster or its
/// chain ends; appended with its one or two exits.
void traceFrom(const RawGraph& g, const std::vector<int>& cluster, int u, int v0,
               DirectedEdges& used, TracedCorridors& out) {
  used.insert({u, v0});
  std::vector<Vec2> line{g.position[u]};
  for (const Vec2& p : g.between(u, v0)) line.push_back(p);
  line.push_back(g.position[v0]);
  double min_clear = std::min(g.clearance[u], g.clearance[v0]);
  int prev = u, cur = v0;
  while (cluster[cur] < 0) {
    const int next = nextAlong(g, cur, prev);
    if (next < 0) break;  // chain ends (no meet point): a dangling GVD edge
    used.insert({cur, next});
    for (const Vec2& p : g.between(cur, next)) line.push_back(p);
    prev = cur;
    cur = next;
    line.push_back(g.position[cur]);
    min_clear = std::min(min_clear, g.clearance[cur]);
  }
  if (cluster[cur] >= 0) used.insert({cur, prev});
  const int id = static_cast<int>(out.corridors.size());
  out.corridors.push_back(makeCorridor(id, line, min_clear));
  out.corridors.back().from = cluster[u];
  out.corridors.back().to = cluster[cur];
  out.exits.push_back({cluster[u], id, line});
  if (cluster[cur] >= 0) {
    out.exits.push_back({cluster[cur], id, std::vector<Vec2>(line.rbegin(), line.rend())});
  }
}

/// The loop through vertex u (in no cluster, of degree 2), kept when it comes back to u
/// without meeting a cluster.
void traceLoop(const RawGraph& g, const std::vector<int>& cluster, int u, DirectedEdges& used,
               TracedCorridors& out) {
  const int v0 = g.adjacency[u][0];
  std::vector<Vec2> line{g.position[u]};
  double min_clear = g.clearance[u];
  int prev = u, cur = v0;
  used.insert({u, v0});
  for (const Vec2& p : g.between(u, v0)) line.push_back(p);
  while (cur != u) {
    line.push_back(g.position[cur]);
    min_clear = std::min(min_clear, g.clearance[cur]);
    const int next = nextAlong(g, cur, prev);
    if (next < 0 || cluster[cur] >= 0) break;
    used.insert({cur, next});
    for (const Vec2& p : g.between(cur, next)) line.push_back(p);
    prev = cur;
    cur = next;
  }
  if (cur != u) return;  // not a clean loop
  line.push_back(g.position[u]);
  out.corridors.push_back(makeCorridor(static_cast<int>(out.corridors.size()), line, min_clear));
}

/// A heading in (-pi, pi]: a corridor running exactly west is +pi whatever the sign of the
/// rounding in its direction.
double canonicalHeading(double h) {
  h = std::remainder(h, 2.0 * std::numbers::pi);
  return h <= -std::numbers::pi + 1e-9 ? h + 2.0 * std::numbers::pi : h;
}


/// The heading of a corridor at junction j [rad], from its GVD points outwards.
double headingAt(const Junction& j, const std::vector<Vec2>& outward) {
  Vec2 near = outward.front(), far = outward.back();
  bool have_near = false;
  for (const Vec2& p : outward) {
    const double d = (p - j.position).norm();
    if (!have_near && d >= j.radius) {
      near = p;
      have_near = true;
    }
    if (d >= 2.5 * j.radius) {
      far = p;
      break;
    }
  }
  if ((far - near).norm() < 1e-6) near = outward.front();
  if ((far - near).norm() < 1e-6) near = j.position;
  return canonicalHeading(std::atan2(far.y() - near.y(), far.x() - near.x()));
}

/// Point at arclength s along a polyline (clamped).
Vec2 pointAt(const std::vector<Vec2>& line, const std::vector<double>& cum, double s) {
  if (s <= 0.0) return line.front();
  if (s >= cum.back()) return line.back();
  const auto it = std::upper_bound(cum.begin(), cum.end(), s);
  const std::size_t k = static_cast<std::size_t>(it - cum.begin());
  const double seg = cum[k] - cum[k - 1];
  const double t = seg > 0.0 ? (s - cum[k - 1]) / seg : 0.0;
  return line[k - 1] + t * (line[k] - line[k - 1]);
}

/// Bends of one corridor: maximal runs where the direction over +-window turns more than
/// the threshold; one bend at the sharpest sample of each run. Ends within `skip_start` /
/// `skip_end` of the polyline's ends (the junctions) are ignored.
std::vector<Bend> findBends(const std::vector<Vec2>& line, double skip_start, double skip_end,
                            const GvdSettings& settings, int corridor) {
  std::vector<Bend> out;
  if (line.size() < 3) return out;
  std::vector<double> cum(line.size(), 0.0);
  for (std::size_t k = 1; k < line.size(); ++k)
    cum[k] = cum[k - 1] + (line[k] - line[k - 1]).norm();
  if (!std::isfinite(cum.back())) return out;
  const double w = settings.bend_window, step = 0.25;
  const double threshold = settings.bend_angle_deg * std::numbers::pi / 180.0;
  const double s0 = std::max(w, skip_start), s1 = cum.back() - std::max(w, skip_end);
  bool in_run = false;
  Bend best;
  for (double s = s0; s <= s1; s += step) {
    const Vec2 p = pointAt(line, cum, s);
    const Vec2 a = p - pointAt(line, cum, s - w), b = pointAt(line, cum, s + w) - p;
    double turn = 0.0;
    if (a.norm() > 1e-9 && b.norm() > 1e-9) {
      turn = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
    }
    if (turn > threshold) {
      if (!in_run || turn > best.turn) best = Bend{p, turn, corridor};
      in_run = true;
    } else if (in_run) {
      out.push_back(best);
      in_run = false;
    }
  }
  if (in_run) out.push_back(best);
  return out;
}

/// The point at fraction `f` of a polyline's length.
Vec2 alongPolyline(const std::vector<Vec2>& line, double f) {
  double want = f * polylineLength(line);
  for (std::size_t k = 1; k < line.size(); ++k) {
    const double len = (line[k] - line[k - 1]).norm();
    if (want <= len && len > 0.0) return line[k - 1] + (want / len) * (line[k] - line[k - 1]);
    want -= len;
  }
  return line.back();
}

/// Turns each corridor to run from the lower junction id to the higher; a loop through one
/// junction by the lexicographic order of its quarter points.
void orientCorridors(std::vector<Corridor>& corridors) {
  for (Corridor& c : corridors) {
    bool flip = c.from > c.to && c.to >= 0;
    if (c.from == c.to && c.polyline.size() >= 2) {
      flip =
          quantized(alongPolyline(c.polyline, 0.75)) < quantized(alongPolyline(c.polyline, 0.25));
    }
    if (flip) {
      std::swap(c.from, c.to);
      std::reverse(c.polyline.begin(), c.polyline.end());
    }
  }
}

/// Sorts the corridors by their ends and their midpoint and renumbers them; returns the new
/// id of each old one.
std::vector<int> sortCorridors(std::vector<Corridor>& corridors) {
  using Key = std::tuple<int, int, std::pair<long long, long long>>;
  std::vector<Key> keys;
  for (const Corridor& c : corridors) {
    keys.emplace_back(c.from, c.to, quantized(alongPolyline(c.polyline, 0.5)));
  }
  std::vector<int> order(corridors.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  std::vector<int> new_id(corridors.size());
  std::vector<Corridor> sorted;
  for (std::size_t k = 0; k < order.size(); ++k) {
    new_id[order[k]] = static_cast<int>(k);
    sorted.push_back(std::move(corridors[order[k]]));
    sorted.back().id = static_cast<int>(k);
  }
  corridors = std::move(sorted);
  return new_id;
}

/// Renames a junction's corridors and sorts them by heading (then by id).
void sortJunctionCorridors(Junction& j, const std::vector<int>& new_id) {
  std::vector<std::size_t> idx(j.headings.size());
  for (std::size_t t = 0; t < idx.size(); ++t) {
    idx[t] = t;
    j.corridors[t] = new_id[j.corridors[t]];
  }
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return j.headings[a] != j.headings[b] ? j.headings[a] < j.headings[b]
                                          : j.corridors[a] < j.corridors[b];
  });
  const std::vector<double> headings = j.headings;
  const std::vector<int> corridors = j.corridors;
  for (std::size_t t = 0; t < idx.size(); ++t) {
    j.headings[t] = headings[idx[t]];
    j.corridors[t] = corridors[idx[t]];
  }
}

/// A loop's bends: walked twice so a bend at the arbitrary start is seen; one lap kept (a
/// bend within two windows of one already found is the same bend).
void addLoopBends(const Corridor& c, const GvdSettings& settings, std::vector<Bend>& bends) {
  std::vector<Vec2> twice = c.polyline;
  twice.insert(twice.end(), c.polyline.begin() + 1, c.polyline.end());
  for (const Bend& b : findBends(twice, 0.0, 0.0, settings, c.id)) {
    bool dup = false;
    for (const Bend& o : bends) dup |= (o.position - b.position).norm() < 2.0 * settings.bend_window;
    if (!dup) bends.push_back(b);
  }
}

}  // namespace

TracedCorridors traceCorridors(const RawGraph& g, const std::vector<int>& cluster) {
  TracedCorridors out;
  DirectedEdges used;
  const int n = static_cast<int>(g.position.size());
  for (int u = 0; u < n; ++u) {
    if (cluster[u] < 0) continue;
    for (int v0 : g.adjacency[u]) {
      if (cluster[v0] == cluster[u] || used.count({u, v0})) continue;
      traceFrom(g, cluster, u, v0, used, out);
    }
  }
  for (int u = 0; u < n; ++u) {
    if (cluster[u] >= 0 || g.adjacency[u].size() != 2) continue;
    const int v0 = g.adjacency[u][0];
    if (used.count({u, v0}) || used.count({v0, u})) continue;
    traceLoop(g, cluster, u, used, out);
  }
  return out;
}

void addExits(const std::vector<Exit>& exits, std::vector<Junction>& junctions) {
  for (const Exit& e : exits) {
    Junction& j = junctions[e.cluster];
    j.headings.push_back(headingAt(j, e.outward));
    j.corridors.push_back(e.corridor);
    ++j.degree;
  }
}

void canonicalizeCorridors(std::vector<Corridor>& corridors, std::vector<Junction>& junctions) {
  orientCorridors(corridors);
  const std::vector<int> new_id = sortCorridors(corridors);
  for (Junction& j : junctions) sortJunctionCorridors(j, new_id);
}

std::vector<Bend> findAllBends(const std::vector<Corridor>& corridors,
                               const std::vector<Junction>& junctions,
                               const GvdSettings& settings) {
  std::vector<Bend> bends;
  for (const Corridor& c : corridors) {
    if (c.from < 0 && c.to < 0) {
      addLoopBends(c, settings, bends);
      continue;
    }
    const double skip_start = c.from >= 0 ? 1.5 * junctions[c.from].radius : 0.0;
    const double skip_end = c.to >= 0 ? 1.5 * junctions[c.to].radius : 0.0;
    for (const Bend& b : findBends(c.polyline, skip_start, skip_end, settings, c.id)) {
      bends.push_back(b);
    }
  }
  return bends;
}

}  // namespace mineloop::worldgen::detail
