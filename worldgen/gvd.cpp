#include "worldgen/gvd.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>

#include "common/error.hpp"

namespace mineloop::worldgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Simple_cartesian<CGAL::Exact_rational>;
// Rib segments only meet at shared endpoints, so the cheaper traits without intersections do.
using Gt = CGAL::Segment_Delaunay_graph_filtered_traits_without_intersections_2<
    K, CGAL::Field_with_sqrt_tag, EK, CGAL::Integral_domain_without_division_tag>;
using SDG = CGAL::Segment_Delaunay_graph_2<Gt>;

struct PointKey {
  double x, y;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    return std::hash<double>()(k.x) * 0x9E3779B97F4A7C15ull ^ std::hash<double>()(k.y);
  }
};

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
  std::vector<Vec2> position;
  std::vector<double> clearance;
  std::vector<std::vector<int>> adjacency;
  std::vector<std::pair<int, int>> edges;
  /// Interior points of curved edges (parabolic arcs between a corner and a rib segment),
  /// keyed by (a, b) with a < b and ordered from a to b.
  std::map<std::pair<int, int>, std::vector<Vec2>> arcs;

  /// The points strictly between a and b along their edge, in the order a -> b.
  std::vector<Vec2> between(int a, int b) const {
    const auto it = arcs.find({std::min(a, b), std::max(a, b)});
    if (it == arcs.end()) return {};
    std::vector<Vec2> pts = it->second;
    if (a > b) std::reverse(pts.begin(), pts.end());
    return pts;
  }
};

/// Samples the parabola equidistant from `focus` and the line through segment s0-s1, between
/// the Voronoi vertices a and b, about every `step` metres along the line (excluding a, b).
std::vector<Vec2> sampleParabola(const Vec2& focus, const Vec2& s0, const Vec2& s1, const Vec2& a,
                                 const Vec2& b, double step) {
  const Vec2 dir = (s1 - s0).normalized();
  Vec2 normal(-dir.y(), dir.x());
  double d = (focus - s0).dot(normal);
  if (d < 0.0) {
    normal = -normal;
    d = -d;
  }
  std::vector<Vec2> out;
  if (d < 1e-9) return out;
  const double tp = (focus - s0).dot(dir);
  const double ta = (a - s0).dot(dir), tb = (b - s0).dot(dir);
  const int n = static_cast<int>(std::floor(std::abs(tb - ta) / step));
  for (int k = 1; k < n; ++k) {
    const double t = ta + (tb - ta) * k / n;
    const double h = ((t - tp) * (t - tp) + d * d) / (2.0 * d);  // |X - focus| = h
    out.push_back(s0 + dir * t + normal * h);
  }
  return out;
}

RawGraph buildRawGraph(const std::vector<GvdObstacle>& obstacles) {
  std::vector<K::Point_2> points;
  std::vector<std::pair<std::size_t, std::size_t>> indices;
  std::unordered_map<PointKey, int, PointKeyHash> owner;
  for (const GvdObstacle& o : obstacles) {
    if (o.outline.size() < 3) throw InputError("GVD obstacle with fewer than 3 vertices");
    const std::size_t base = points.size();
    for (const Vec2& p : o.outline) {
      points.emplace_back(p.x(), p.y());
      if (!owner.emplace(PointKey{p.x(), p.y()}, o.id).second) {
        throw InputError("two rib vertices coincide: obstacles must be disjoint");
      }
    }
    const std::size_t n = o.outline.size();
    for (std::size_t k = 0; k < n; ++k) indices.emplace_back(base + k, base + (k + 1) % n);
  }

  SDG sdg;
  sdg.insert_segments(points.begin(), points.end(), indices.begin(), indices.end());

  auto obstacleOf = [&](SDG::Vertex_handle v) {
    const SDG::Site_2 site = v->site();
    const K::Point_2 p = site.is_point() ? site.point() : site.source();
    return owner.at(PointKey{p.x(), p.y()});
  };

  // Voronoi vertices are constructed in floating point; near-degenerate faces on the convex
  // hull can place them absurdly far away. The GVD lies inside the boundary rib, so a face
  // whose vertex is outside the obstacles' bounding box is no part of it.
  Vec2 lo = obstacles.front().outline.front(), hi = lo;
  for (const GvdObstacle& o : obstacles) {
    for (const Vec2& p : o.outline) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  auto outside = [&](SDG::Face_handle f) {
    const K::Point_2 c = sdg.primal(f);
    return !(c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y());
  };

  RawGraph g;
  std::unordered_map<const void*, int> face_index;
  auto indexOf = [&](SDG::Face_handle f) {
    const auto [it, inserted] = face_index.emplace(&*f, static_cast<int>(g.position.size()));
    if (inserted) {
      const K::Point_2 c = sdg.primal(f);
      g.position.emplace_back(c.x(), c.y());
      const SDG::Site_2 site = f->vertex(0)->site();
      const double d2 = site.is_point() ? CGAL::squared_distance(c, site.point())
                                        : CGAL::squared_distance(c, site.segment());
      g.clearance.push_back(std::sqrt(d2));

      g.adjacency.emplace_back();
    }
    return it->second;
  };
  for (auto e = sdg.finite_edges_begin(); e != sdg.finite_edges_end(); ++e) {
    const SDG::Face_handle f = e->first;
    const int i = e->second;
    const SDG::Face_handle n = f->neighbor(i);
    if (sdg.is_infinite(f) || sdg.is_infinite(n)) continue;
    const SDG::Vertex_handle v1 = f->vertex(SDG::ccw(i)), v2 = f->vertex(SDG::cw(i));
    if (obstacleOf(v1) == obstacleOf(v2)) continue;  // two faces of one body: no GVD edge
    if (outside(f) || outside(n)) continue;
    const int a = indexOf(f), b = indexOf(n);
    g.adjacency[a].push_back(b);
    g.adjacency[b].push_back(a);
    g.edges.emplace_back(a, b);
    const SDG::Site_2 s1 = v1->site(), s2 = v2->site();
    if (s1.is_point() != s2.is_point()) {
      const SDG::Site_2& pt = s1.is_point() ? s1 : s2;
      const SDG::Site_2& sg = s1.is_point() ? s2 : s1;
      const Vec2 focus(pt.point().x(), pt.point().y());
      const Vec2 q0(sg.source().x(), sg.source().y()), q1(sg.target().x(), sg.target().y());
      const int lo_id = std::min(a, b), hi_id = std::max(a, b);
      std::vector<Vec2> pts =
          sampleParabola(focus, q0, q1, g.position[lo_id], g.position[hi_id], 0.25);
      if (!pts.empty()) g.arcs[{lo_id, hi_id}] = std::move(pts);
    }
  }
  return g;
}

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
  static long long pack(long x, long y) { return (static_cast<long long>(x) << 32) ^ (y & 0xFFFFFFFF); }
  long long key(const Vec2& p) const {
    const auto [x, y] = cellOf(p);
    return pack(x, y);
  }
  double cell_;
  std::map<long long, std::vector<int>> buckets_;
};

double polylineLength(const std::vector<Vec2>& line) {
  double len = 0.0;
  for (std::size_t k = 1; k < line.size(); ++k) len += (line[k] - line[k - 1]).norm();
  return len;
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
  for (std::size_t k = 1; k < line.size(); ++k) cum[k] = cum[k - 1] + (line[k] - line[k - 1]).norm();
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

}  // namespace

double clearanceAt(const std::vector<GvdObstacle>& obstacles, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const GvdObstacle& o : obstacles) {
    // Cheap cull: the distance to the bounding box bounds the distance to the outline.
    Vec2 lo = o.outline.front(), hi = lo;
    for (const Vec2& v : o.outline) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const bool inside_box = p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y();
    if (!inside_box) {
      const Vec2 d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec2::Zero());
      if (d.norm() >= best) continue;
    }
    best = std::min(best, distanceToOutline(p, o.outline));
  }
  return best;
}

Topology computeTopology(const std::vector<GvdObstacle>& obstacles, const GvdSettings& settings) {
  const RawGraph g = buildRawGraph(obstacles);
  const int n = static_cast<int>(g.position.size());
  Topology topo;
  topo.gvd_vertices = n;
  for (auto [a, b] : g.edges) {
    Vec2 prev = g.position[a];
    for (const Vec2& p : g.between(a, b)) {
      topo.gvd.push_back({prev, p});
      prev = p;
    }
    topo.gvd.push_back({prev, g.position[b]});
  }

  // Independent cycles of the GVD graph: E - V + components.
  {
    UnionFind uf(static_cast<std::size_t>(n));
    for (auto [a, b] : g.edges) uf.unite(a, b);
    int components = 0;
    for (int v = 0; v < n; ++v) components += uf.find(v) == static_cast<std::size_t>(v);
    topo.cycles = static_cast<int>(g.edges.size()) - n + components;
  }

  // Meet points (degree >= 3), merged when their clearance disks overlap.
  std::vector<int> meets;
  double max_radius = 0.0;
  for (int v = 0; v < n; ++v) {
    if (g.adjacency[v].size() >= 3) {
      meets.push_back(v);
      max_radius = std::max(max_radius, g.clearance[v]);
    }
  }
  topo.meet_points = static_cast<int>(meets.size());
  std::vector<int> cluster(n, -1);
  std::vector<std::vector<int>> cluster_meets;
  if (!meets.empty()) {
    const double cell = std::max(2.0 * max_radius, 1e-3);
    const PointGrid grid(g.position, meets, cell);
    UnionFind uf(static_cast<std::size_t>(n));
    for (int m : meets) {
      grid.near(g.position[m], [&](int o) {
        if ((g.position[m] - g.position[o]).norm() < g.clearance[m] + g.clearance[o]) uf.unite(m, o);
      });
    }
    std::map<std::size_t, int> root_to_cluster;
    for (int m : meets) {
      const auto [it, inserted] =
          root_to_cluster.emplace(uf.find(m), static_cast<int>(cluster_meets.size()));
      if (inserted) cluster_meets.emplace_back();
      cluster[m] = it->second;
      cluster_meets[it->second].push_back(m);
    }
    // GVD points inside a meet point's clearance disk belong to its junction.
    for (int v = 0; v < n; ++v) {
      if (cluster[v] >= 0) continue;
      grid.near(g.position[v], [&](int m) {
        if (cluster[v] < 0 && (g.position[v] - g.position[m]).norm() < g.clearance[m]) {
          cluster[v] = cluster[m];
        }
      });
    }
  }

  // Junctions from clusters.
  std::vector<Junction> junctions(cluster_meets.size());
  for (std::size_t c = 0; c < cluster_meets.size(); ++c) {
    Vec2 sum = Vec2::Zero();
    for (int m : cluster_meets[c]) {
      sum += g.position[m];
      junctions[c].vertices.push_back(g.position[m]);
    }
    junctions[c].position = sum / static_cast<double>(cluster_meets[c].size());
    junctions[c].radius = clearanceAt(obstacles, junctions[c].position);
    junctions[c].meet_points = static_cast<int>(cluster_meets[c].size());
  }

  // Corridors: walk each chain leaving a cluster until it reaches a cluster or ends.
  std::set<std::pair<int, int>> used;  // directed raw edges already walked
  struct Exit {
    int cluster;
    int corridor;
    std::vector<Vec2> outward;  // chain from the junction outwards
  };
  std::vector<Exit> exits;
  std::vector<Corridor> corridors;
  std::vector<std::pair<int, int>> corridor_clusters;
  for (int u = 0; u < n; ++u) {
    if (cluster[u] < 0) continue;
    for (int v0 : g.adjacency[u]) {
      if (cluster[v0] == cluster[u] || used.count({u, v0})) continue;
      used.insert({u, v0});
      std::vector<Vec2> line{g.position[u]};
      for (const Vec2& p : g.between(u, v0)) line.push_back(p);
      line.push_back(g.position[v0]);
      double min_clear = std::min(g.clearance[u], g.clearance[v0]);
      int prev = u, cur = v0;
      while (cluster[cur] < 0) {
        int next = -1;
        for (int w : g.adjacency[cur]) {
          if (w != prev) {
            next = w;
            break;
          }
        }
        if (next < 0) break;  // chain ends (no meet point): a dangling GVD edge
        used.insert({cur, next});
        for (const Vec2& p : g.between(cur, next)) line.push_back(p);
        prev = cur;
        cur = next;
        line.push_back(g.position[cur]);
        min_clear = std::min(min_clear, g.clearance[cur]);
      }
      if (cluster[cur] >= 0) used.insert({cur, prev});
      Corridor c;
      c.id = static_cast<int>(corridors.size());
      c.polyline = line;
      c.length = polylineLength(line);
      c.min_clearance = min_clear;
      corridors.push_back(std::move(c));
      corridor_clusters.emplace_back(cluster[u], cluster[cur]);
      exits.push_back({cluster[u], static_cast<int>(corridors.size()) - 1, line});
      if (cluster[cur] >= 0) {
        std::vector<Vec2> back(line.rbegin(), line.rend());
        exits.push_back({cluster[cur], static_cast<int>(corridors.size()) - 1, back});
      }
    }
  }
  // Loops with no junction on them (e.g. around the single pillar of a 1 x 1 mine).
  for (int u = 0; u < n; ++u) {
    if (cluster[u] >= 0 || g.adjacency[u].size() != 2) continue;
    const int v0 = g.adjacency[u][0];
    if (used.count({u, v0}) || used.count({v0, u})) continue;
    std::vector<Vec2> line{g.position[u]};
    double min_clear = g.clearance[u];
    int prev = u, cur = v0;
    used.insert({u, v0});
    for (const Vec2& p : g.between(u, v0)) line.push_back(p);
    while (cur != u) {
      line.push_back(g.position[cur]);
      min_clear = std::min(min_clear, g.clearance[cur]);
      int next = -1;
      for (int w : g.adjacency[cur]) {
        if (w != prev) {
          next = w;
          break;
        }
      }
      if (next < 0 || cluster[cur] >= 0) break;
      used.insert({cur, next});
      for (const Vec2& p : g.between(cur, next)) line.push_back(p);
      prev = cur;
      cur = next;
    }
    if (cur != u) continue;  // not a clean loop
    line.push_back(g.position[u]);
    Corridor c;
    c.id = static_cast<int>(corridors.size());
    c.polyline = line;
    c.length = polylineLength(line);
    c.min_clearance = min_clear;
    corridors.push_back(std::move(c));
    corridor_clusters.emplace_back(-1, -1);
  }

  // Degree and headings. A heading is the direction of the corridor's own GVD chain just
  // outside the junction (from 1 to 2.5 radii out), not the direction from the junction
  // centre, which for a T lies off the through-corridor's centre line.
  for (const Exit& e : exits) {
    Junction& j = junctions[e.cluster];
    Vec2 near = e.outward.front(), far = e.outward.back();
    bool have_near = false;
    for (const Vec2& p : e.outward) {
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
    if ((far - near).norm() < 1e-6) near = e.outward.front();
    if ((far - near).norm() < 1e-6) near = j.position;
    j.headings.push_back(std::atan2(far.y() - near.y(), far.x() - near.x()));
    j.corridors.push_back(e.corridor);
    ++j.degree;
  }

  // Stable junction ids.
  std::vector<int> order(junctions.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  auto anchorOf = [&](const Vec2& p) {
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < settings.naming_anchors.size(); ++a) {
      const double d = (settings.naming_anchors[a] - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(a);
      }
    }
    return best;
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const Vec2 &pa = junctions[a].position, &pb = junctions[b].position;
    const int aa = anchorOf(pa), ab = anchorOf(pb);
    if (aa != ab) return aa < ab;
    if (pa.x() != pb.x()) return pa.x() < pb.x();
    return pa.y() < pb.y();
  });
  std::vector<int> new_id(junctions.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_id[order[k]] = static_cast<int>(k);
  for (std::size_t k = 0; k < order.size(); ++k) {
    Junction j = junctions[order[k]];
    j.id = static_cast<int>(k);
    // Incident corridors sorted by heading.
    std::vector<std::size_t> idx(j.headings.size());
    for (std::size_t t = 0; t < idx.size(); ++t) idx[t] = t;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return j.headings[a] != j.headings[b] ? j.headings[a] < j.headings[b]
                                            : j.corridors[a] < j.corridors[b];
    });
    Junction sorted = j;
    for (std::size_t t = 0; t < idx.size(); ++t) {
      sorted.headings[t] = j.headings[idx[t]];
      sorted.corridors[t] = j.corridors[idx[t]];
    }
    topo.junctions.push_back(std::move(sorted));
  }
  for (std::size_t c = 0; c < corridors.size(); ++c) {
    corridors[c].from = corridor_clusters[c].first >= 0 ? new_id[corridor_clusters[c].first] : -1;
    corridors[c].to = corridor_clusters[c].second >= 0 ? new_id[corridor_clusters[c].second] : -1;
  }

  // Bends along corridors, away from the junctions at their ends.
  for (const Corridor& c : corridors) {
    if (c.from < 0 && c.to < 0) {
      // A loop: walk it twice so a bend at the arbitrary start is seen, keep one lap.
      std::vector<Vec2> twice = c.polyline;
      twice.insert(twice.end(), c.polyline.begin() + 1, c.polyline.end());
      for (const Bend& b : findBends(twice, 0.0, 0.0, settings, c.id)) {
        bool dup = false;
        for (const Bend& o : topo.bends) dup |= (o.position - b.position).norm() < 2.0 * settings.bend_window;
        if (!dup) topo.bends.push_back(b);
      }
      continue;
    }
    const double skip_start =
        c.from >= 0 ? 1.5 * topo.junctions[c.from].radius : 0.0;
    const double skip_end = c.to >= 0 ? 1.5 * topo.junctions[c.to].radius : 0.0;
    for (const Bend& b : findBends(c.polyline, skip_start, skip_end, settings, c.id)) {
      topo.bends.push_back(b);
    }
  }
  topo.corridors = std::move(corridors);
  return topo;
}

}  // namespace mineloop::worldgen
