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
#include <tuple>
#include <unordered_map>

#include "common/error.hpp"

namespace mineloop::worldgen {
namespace {

/// Canonical order of the topology's parts. The segment Delaunay graph of a degenerate
/// layout (four co-circular pillar corners at every crossing of a uniform grid) is not
/// unique, and which triangulation CGAL builds depends on the heap layout; so the order in
/// which chains are walked, and with it the corridor ids, must not. Keys are coordinates
/// rounded to a micrometre, so last-bit differences do not reorder exact ties.
long long quantized(double v) {
  return std::llround(v * 1e6);
}

std::pair<long long, long long> quantized(const Vec2& p) {
  return {quantized(p.x()), quantized(p.y())};
}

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
  const int n = static_cast<int>(std::min(1e5, std::floor(std::abs(tb - ta) / step)));
  for (int k = 1; k < n; ++k) {
    const double t = ta + (tb - ta) * k / n;
    const double h = ((t - tp) * (t - tp) + d * d) / (2.0 * d);  // |X - focus| = h
    out.push_back(s0 + dir * t + normal * h);
  }
  return out;
}

/// Removes the GVD branches that run into a contact between two labelled solids (a roof fall
/// against a pillar): chains from a tip of (near) zero clearance up to the first vertex of
/// degree >= 3. What is left of a blocked corridor then ends at a dead end, as in Choset's
/// GVD. Vertices are renumbered in their original order.
/// The graph without the removed vertices; ids keep their order. `new_id` maps old to new.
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

/// A branch of the GVD that ends without reaching a meet point: from its tip up to the first
/// vertex of degree >= 3. Marks the branch's vertices removed and returns them tip first.
std::vector<int> cutBranch(const RawGraph& g, int tip, std::vector<bool>& removed,
                           std::vector<int>& degree, bool stop_at_original_meet = false) {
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

/// Removes the GVD branches that run into a contact between two labelled solids (a roof fall
/// against a pillar): chains from a tip of (near) zero clearance up to the first vertex of
/// degree >= 3. What is left of a blocked corridor then ends at a dead end, as in Choset's
/// GVD.
RawGraph pruneContactBranches(RawGraph g, double eps = 0.05) {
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

/// A Voronoi site as plain doubles: a point, or a segment a-b.
struct PlainSite {
  bool is_point = true;
  Vec2 a, b;
  double distance(const Vec2& x) const {
    return is_point ? (x - a).norm() : distanceToSegment(x, a, b);
  }
};

/// Largest disagreement between the distances from x to the three sites [m].
double residual(const Vec2& x, const PlainSite* sites) {
  const double d0 = sites[0].distance(x), d1 = sites[1].distance(x), d2 = sites[2].distance(x);
  return std::max({std::abs(d0 - d1), std::abs(d0 - d2), std::abs(d1 - d2)});
}

/// Roots of A s^2 + B s + C = 0, computed stably (no cancellation when A is tiny).
std::vector<double> quadraticRoots(double A, double B, double C) {
  std::vector<double> roots;
  if (std::abs(A) < 1e-14 * (std::abs(B) + std::abs(C))) {
    if (std::abs(B) > 0.0) roots.push_back(-C / B);
    return roots;
  }
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return roots;
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  if (q != 0.0) roots.push_back(C / q);
  roots.push_back(q / A);
  return roots;
}

/// Points on the line Q + s w at equal distance from point P and from line (o, n unit normal).
void equidistantOnLine(const Vec2& Q, const Vec2& w, const Vec2& P, const Vec2& o, const Vec2& n,
                       std::vector<Vec2>& out) {
  // |Q + s w - P|^2 = (n.(Q + s w - o))^2
  const Vec2 m = Q - P;
  const double a = n.dot(Q - o), b = n.dot(w);
  for (double s :
       quadraticRoots(w.squaredNorm() - b * b, 2.0 * (m.dot(w) - a * b), m.squaredNorm() - a * a)) {
    out.push_back(Q + s * w);
  }
}

/// Angle bisectors of two lines (as point + direction); one midline when they are parallel.
std::vector<std::pair<Vec2, Vec2>> bisectors(const PlainSite& s, const PlainSite& t) {
  const Vec2 u = (s.b - s.a).normalized(), v = (t.b - t.a).normalized();
  const double cross = u.x() * v.y() - u.y() * v.x();
  if (std::abs(cross) < 1e-12) {
    const Vec2 n(-u.y(), u.x());
    const double off = n.dot(t.a - s.a);
    return {{s.a + 0.5 * off * n, u}};
  }
  // Intersection of the two supporting lines.
  const double t_s = ((t.a - s.a).x() * v.y() - (t.a - s.a).y() * v.x()) / cross;
  const Vec2 x = s.a + t_s * u;
  return {{x, (u + v).normalized()}, {x, (u - v).normalized()}};
}

/// The Voronoi vertex of three sites, recomputed with closed forms when the floating-point
/// construction is off (near-degenerate faces: parallel ribs, corners in line with a rib).
/// Returns false when no candidate is equidistant.
template <typename EmptyCircle>
bool robustVertex(const PlainSite* sites, Vec2& vertex, EmptyCircle&& empty_circle) {
  std::vector<Vec2> candidates;
  std::vector<const PlainSite*> points, segments;
  for (int k = 0; k < 3; ++k) (sites[k].is_point ? points : segments).push_back(&sites[k]);
  if (points.size() == 3) {
    const Vec2 a = points[0]->a, b = points[1]->a, c = points[2]->a;
    const double d =
        2.0 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
    if (std::abs(d) > 1e-15) {
      const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
      candidates.emplace_back(
          (a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
          (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
    }
  } else if (points.size() == 2) {
    // On the perpendicular bisector of the two points, at equal distance from the line.
    const Vec2 p = points[0]->a, q = points[1]->a, m = 0.5 * (p + q);
    const Vec2 w = Vec2(-(q - p).y(), (q - p).x()).normalized();
    const Vec2 u = (segments[0]->b - segments[0]->a).normalized();
    equidistantOnLine(m, w, p, segments[0]->a, Vec2(-u.y(), u.x()), candidates);
  } else if (points.size() == 1) {
    for (const auto& [x, w] : bisectors(*segments[0], *segments[1])) {
      const Vec2 u = (segments[0]->b - segments[0]->a).normalized();
      equidistantOnLine(x, w, points[0]->a, segments[0]->a, Vec2(-u.y(), u.x()), candidates);
    }
  } else {
    for (const auto& [x1, w1] : bisectors(*segments[0], *segments[1])) {
      for (const auto& [x2, w2] : bisectors(*segments[0], *segments[2])) {
        const double cross = w1.x() * w2.y() - w1.y() * w2.x();
        if (std::abs(cross) < 1e-12) continue;
        const double t = ((x2 - x1).x() * w2.y() - (x2 - x1).y() * w2.x()) / cross;
        candidates.push_back(x1 + t * w1);
      }
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& c : candidates) {
    if (!c.allFinite()) continue;
    if (!c.allFinite()) continue;
    const double r = residual(c, sites);
    const double scale = 1.0 + std::min(sites[0].distance(c), 1e6);
    // Both tangent circles are equidistant; the Voronoi vertex is the one whose circle is
    // empty (no site nearer than the three).
    if (r < 1e-6 * scale && r < best && empty_circle(c, sites[0].distance(c) - 1e-6 * scale)) {
      best = r;
      vertex = c;
    }
  }
  return std::isfinite(best);
}

/// Where each rib vertex is: obstacle and index, for the labels of the sites.
struct VertexRef {
  int obstacle;
  int index;
};

RawGraph buildRawGraph(const std::vector<GvdObstacle>& obstacles, double same_rib_ratio) {
  std::vector<K::Point_2> points;
  std::vector<std::pair<std::size_t, std::size_t>> indices;
  std::unordered_map<PointKey, VertexRef, PointKeyHash> where;
  for (std::size_t oi = 0; oi < obstacles.size(); ++oi) {
    const GvdObstacle& o = obstacles[oi];
    if (o.outline.size() < 3) throw InputError("GVD obstacle with fewer than 3 vertices");
    if (!o.edge_labels.empty() && o.edge_labels.size() != o.outline.size()) {
      throw std::invalid_argument("GVD obstacle: one edge label per outline vertex");
    }
    const std::size_t base = points.size();
    for (std::size_t k = 0; k < o.outline.size(); ++k) {
      const Vec2& p = o.outline[k];
      points.emplace_back(p.x(), p.y());
      if (!where
               .emplace(PointKey{p.x(), p.y()},
                        VertexRef{static_cast<int>(oi), static_cast<int>(k)})
               .second) {
        throw InputError("two rib vertices coincide: obstacles must be disjoint");
      }
    }
    const std::size_t n = o.outline.size();
    for (std::size_t k = 0; k < n; ++k) indices.emplace_back(base + k, base + (k + 1) % n);
  }

  SDG sdg;
  sdg.insert_segments(points.begin(), points.end(), indices.begin(), indices.end());
  // Arc length [m] along each outline at each of its vertices, the last entry its perimeter.
  std::vector<std::vector<double>> along(obstacles.size());
  for (std::size_t oi = 0; oi < obstacles.size(); ++oi) {
    const Polygon2& r = obstacles[oi].outline;
    along[oi].assign(r.size() + 1, 0.0);
    for (std::size_t k = 0; k < r.size(); ++k)
      along[oi][k + 1] = along[oi][k] + (r[(k + 1) % r.size()] - r[k]).norm();
  }

  // The label of a site: the solid its rib edge came from (an edge's label; a vertex takes
  // the label of the edge that starts at it).
  auto edgeLabel = [&](const VertexRef& r, int edge) {
    const GvdObstacle& o = obstacles[r.obstacle];
    return o.edge_labels.empty() ? o.id : o.edge_labels[edge];
  };
  auto labelOf = [&](SDG::Vertex_handle v) {
    const SDG::Site_2 site = v->site();
    if (site.is_point()) {
      const VertexRef r = where.at(PointKey{site.point().x(), site.point().y()});
      return edgeLabel(r, r.index);
    }
    const VertexRef a = where.at(PointKey{site.source().x(), site.source().y()});
    const VertexRef b = where.at(PointKey{site.target().x(), site.target().y()});
    const int n = static_cast<int>(obstacles[a.obstacle].outline.size());
    return edgeLabel(a, b.index == (a.index + 1) % n ? a.index : b.index);
  };
  auto plainSite = [](SDG::Vertex_handle v) {
    const SDG::Site_2 site = v->site();
    PlainSite p;
    p.is_point = site.is_point();
    if (p.is_point) {
      p.a = Vec2(site.point().x(), site.point().y());
    } else {
      p.a = Vec2(site.source().x(), site.source().y());
      p.b = Vec2(site.target().x(), site.target().y());
    }
    return p;
  };

  // Where a site lies along its outline: [from, to] in arc length [m], and its obstacle.
  auto span = [&](SDG::Vertex_handle v, int& obstacle) {
    const SDG::Site_2 site = v->site();
    if (site.is_point()) {
      const VertexRef r = where.at(PointKey{site.point().x(), site.point().y()});
      obstacle = r.obstacle;
      return std::pair{along[r.obstacle][r.index], along[r.obstacle][r.index]};
    }
    const VertexRef a = where.at(PointKey{site.source().x(), site.source().y()});
    const VertexRef b = where.at(PointKey{site.target().x(), site.target().y()});
    obstacle = a.obstacle;
    const int n = static_cast<int>(obstacles[a.obstacle].outline.size());
    const int first = b.index == (a.index + 1) % n ? a.index : b.index;
    return std::pair{along[a.obstacle][first], along[a.obstacle][first + 1]};
  };
  // Two sites of one outline farther apart along it, the shorter way round, than
  // same_rib_ratio times their distance across the free space (twice the larger clearance
  // of the edge's two Voronoi vertices: which face the edge is reported from follows the
  // faces' places in memory, so both ends are used alike).
  auto farAlongRib = [&](SDG::Face_handle f, SDG::Face_handle n, SDG::Vertex_handle v1,
                         SDG::Vertex_handle v2) {
    int o1 = 0, o2 = 0;
    const auto [a0, a1] = span(v1, o1);
    const auto [b0, b1] = span(v2, o2);
    if (o1 != o2) return false;
    const double perimeter = along[o1].back();
    const double gap = std::max({0.0, b0 - a1, a0 - b1});
    const double round = std::max(0.0, perimeter - std::max(a1, b1) + std::min(a0, b0));
    double clearance = 0.0;
    for (const SDG::Face_handle face : {f, n}) {
      const K::Point_2 c = sdg.primal(face);
      const Vec2 x(c.x(), c.y());
      if (!x.allFinite()) return false;
      clearance = std::max(clearance, plainSite(v1).distance(x));
    }
    return std::min(gap, round) > same_rib_ratio * 2.0 * clearance;
  };

  Vec2 box_lo = obstacles.front().outline.front(), box_hi = box_lo;
  for (const GvdObstacle& o : obstacles) {
    for (const Vec2& p : o.outline) {
      box_lo = box_lo.cwiseMin(p);
      box_hi = box_hi.cwiseMax(p);
    }
  }
  const Vec2 mid = 0.5 * (box_lo + box_hi);
  const double half_extent = 0.5 * (box_hi - box_lo).maxCoeff() + 1.0;

  RawGraph g;
  std::unordered_map<const void*, int> face_index;
  auto indexOf = [&](SDG::Face_handle f) {
    const auto [it, inserted] = face_index.emplace(&*f, static_cast<int>(g.position.size()));
    if (inserted) {
      const PlainSite sites[3] = {plainSite(f->vertex(0)), plainSite(f->vertex(1)),
                                  plainSite(f->vertex(2))};
      const K::Point_2 c = sdg.primal(f);
      Vec2 x(c.x(), c.y());
      const double scale = 1.0 + 2.0 * half_extent;  // tolerances relative to the mine's size
      const bool in_box = x.allFinite() && (x - mid).cwiseAbs().maxCoeff() <= half_extent;
      if (!in_box || residual(x, sites) > 1e-6 * scale) {
        auto empty = [&](const Vec2& p, double radius) {
          const SDG::Vertex_handle v = sdg.nearest_neighbor(K::Point_2(p.x(), p.y()));
          return plainSite(v).distance(p) >= radius;
        };
        if (!robustVertex(sites, x, empty)) {
          // No equidistant point with an empty circle: a near-degenerate face outside the
          // workings (the SDG covers the whole plane). Marked, then dropped with the solid.
          x = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
        }
      }
      g.position.push_back(x);
      g.clearance.push_back(x.allFinite() ? sites[0].distance(x) : 0.0);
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
    // Two faces of one body have no GVD edge between them, unless they are far apart along it.
    if (labelOf(v1) == labelOf(v2) && !(same_rib_ratio > 0.0 && farAlongRib(f, n, v1, v2)))
      continue;
    const int a = indexOf(f), b = indexOf(n);
    if (a == b) continue;
    g.adjacency[a].push_back(b);
    g.adjacency[b].push_back(a);
    g.edges.emplace_back(a, b);
    const SDG::Site_2 s1 = v1->site(), s2 = v2->site();
    if (s1.is_point() != s2.is_point() && g.position[a].allFinite() && g.position[b].allFinite()) {
      const SDG::Site_2& pt = s1.is_point() ? s1 : s2;
      const SDG::Site_2& sg = s1.is_point() ? s2 : s1;
      const Vec2 focus(pt.point().x(), pt.point().y());
      const Vec2 q0(sg.source().x(), sg.source().y()), q1(sg.target().x(), sg.target().y());
      const int lo_id = std::min(a, b), hi_id = std::max(a, b);
      // Sampled from the lexicographically smaller end, so the points do not depend on
      // the vertex numbering (canonical order, see canonicalizeCorridors).
      const bool forward = quantized(g.position[lo_id]) <= quantized(g.position[hi_id]);
      std::vector<Vec2> pts =
          forward ? sampleParabola(focus, q0, q1, g.position[lo_id], g.position[hi_id], 0.25)
                  : sampleParabola(focus, q0, q1, g.position[hi_id], g.position[lo_id], 0.25);
      if (!forward) std::reverse(pts.begin(), pts.end());
      if (!pts.empty()) g.arcs[{lo_id, hi_id}] = std::move(pts);
    }
  }
  // With labels, different obstacles can be one connected body (a fall against a pillar),
  // and their Voronoi edges then also run inside the solid. Keep only free space.
  std::vector<std::pair<Vec2, Vec2>> boxes;
  for (const GvdObstacle& o : obstacles) {
    Vec2 lo = o.outline.front(), hi = lo;
    for (const Vec2& p : o.outline) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    boxes.emplace_back(lo, hi);
  }
  auto inFree = [&](const Vec2& x) {
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const bool in_box = x.x() >= boxes[k].first.x() && x.y() >= boxes[k].first.y() &&
                          x.x() <= boxes[k].second.x() && x.y() <= boxes[k].second.y();
      if (obstacles[k].encloses) {
        if (!in_box || !contains(obstacles[k].outline, x)) return false;
      } else if (in_box && contains(obstacles[k].outline, x)) {
        return false;
      }
    }
    return true;
  };
  std::vector<bool> solid(g.position.size(), false);
  for (std::size_t v = 0; v < g.position.size(); ++v) {
    solid[v] = !g.position[v].allFinite() || (g.clearance[v] > 1e-6 && !inFree(g.position[v]));
  }
  return pruneContactBranches(compact(g, solid, nullptr));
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
  double total = 0.0;
  for (std::size_t k = 1; k < line.size(); ++k) total += (line[k] - line[k - 1]).norm();
  double want = f * total;
  for (std::size_t k = 1; k < line.size(); ++k) {
    const double len = (line[k] - line[k - 1]).norm();
    if (want <= len && len > 0.0) return line[k - 1] + (want / len) * (line[k] - line[k - 1]);
    want -= len;
  }
  return line.back();
}

/// A heading in (-pi, pi]: a corridor running exactly west is +pi whatever the sign of the
/// rounding in its direction.
double canonicalHeading(double h) {
  h = std::remainder(h, 2.0 * std::numbers::pi);
  return h <= -std::numbers::pi + 1e-9 ? h + 2.0 * std::numbers::pi : h;
}

/// Orients each corridor from the lower junction id to the higher (a loop through one
/// junction by the lexicographic order of its quarter points), sorts corridors by their
/// ends and their midpoint, renumbers them and remaps the junctions' corridor lists.
void canonicalizeCorridors(std::vector<Corridor>& corridors, std::vector<Junction>& junctions) {
  using Key = std::tuple<int, int, std::pair<long long, long long>>;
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
  for (Junction& j : junctions) {
    std::vector<std::size_t> idx(j.headings.size());
    for (std::size_t t = 0; t < idx.size(); ++t) {
      idx[t] = t;
      j.corridors[t] = new_id[j.corridors[t]];
    }
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return j.headings[a] != j.headings[b] ? j.headings[a] < j.headings[b]
                                            : j.corridors[a] < j.corridors[b];
    });
    const Junction copy = j;
    for (std::size_t t = 0; t < idx.size(); ++t) {
      j.headings[t] = copy.headings[idx[t]];
      j.corridors[t] = copy.corridors[idx[t]];
    }
  }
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
  const RawGraph full = buildRawGraph(obstacles, settings.same_rib_ratio);
  Topology topo;
  topo.gvd_vertices = static_cast<int>(full.position.size());
  for (auto [a, b] : full.edges) {
    Vec2 prev = full.position[a];
    for (const Vec2& p : full.between(a, b)) {
      topo.gvd.push_back({prev, p});
      prev = p;
    }
    topo.gvd.push_back({prev, full.position[b]});
  }

  // Dead-end stubs: branches from a tip to their branch point. They are dead ends, not
  // corridors: a stub does not count in a junction's degree (a roof fall turns an X into a T).
  struct Stub {
    DeadEnd dead_end;
    int branch = -1;  // vertex in the reduced graph
  };
  std::vector<Stub> stubs;
  RawGraph g;
  {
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
    std::vector<int> new_id;
    g = compact(full, removed, &new_id);
    for (const auto& [chain, branch] : cut) {
      // A piece of GVD joined to nothing (two tips): with same-rib edges, the few kept past
      // where a dead end's GVD stops. It is no corridor and no dead end.
      if (settings.same_rib_ratio > 0.0 && (branch < 0 || removed[branch])) continue;
      Stub st;
      std::vector<Vec2> line;
      for (std::size_t k = 0; k < chain.size(); ++k) {
        if (k > 0) {
          for (const Vec2& p : full.between(chain[k - 1], chain[k])) line.push_back(p);
        }
        line.push_back(full.position[chain[k]]);
      }
      st.dead_end.position = full.position[chain.front()];
      const Vec2 out_dir = line.size() >= 2 ? line[1] - line[0] : Vec2(1, 0);
      st.dead_end.direction = out_dir.norm() > 0 ? out_dir.normalized() : Vec2(1, 0);
      st.dead_end.stub_length = polylineLength(line);
      st.branch = branch >= 0 ? new_id[branch] : -1;
      stubs.push_back(st);
    }
  }
  const int n = static_cast<int>(g.position.size());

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
        if ((g.position[m] - g.position[o]).norm() < g.clearance[m] + g.clearance[o])
          uf.unite(m, o);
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
    // Summed in coordinate order, so the mean does not depend on the vertex numbering.
    for (int m : cluster_meets[c]) junctions[c].vertices.push_back(g.position[m]);
    std::sort(junctions[c].vertices.begin(), junctions[c].vertices.end(),
              [](const Vec2& a, const Vec2& b) { return quantized(a) < quantized(b); });
    Vec2 sum = Vec2::Zero();
    for (const Vec2& v : junctions[c].vertices) sum += v;
    junctions[c].position = sum / static_cast<double>(cluster_meets[c].size());
    junctions[c].radius = clearanceAt(obstacles, junctions[c].position);
    junctions[c].meet_points = static_cast<int>(cluster_meets[c].size());
  }

  // A cluster with fewer than three corridors leaving it (e.g. a T whose third corridor is a
  // dead-end stub) is no junction: dissolve it so corridors run through it.
  {
    std::vector<int> exits_of(cluster_meets.size(), 0);
    for (int u = 0; u < n; ++u) {
      if (cluster[u] < 0) continue;
      for (int v : g.adjacency[u]) exits_of[cluster[u]] += cluster[v] != cluster[u];
    }
    std::vector<int> remap(cluster_meets.size(), -1);
    std::vector<std::vector<int>> kept_meets;
    std::vector<Junction> kept;
    for (std::size_t c = 0; c < cluster_meets.size(); ++c) {
      if (exits_of[c] < 3) continue;
      remap[c] = static_cast<int>(kept.size());
      kept.push_back(junctions[c]);
      kept_meets.push_back(cluster_meets[c]);
    }
    for (int v = 0; v < n; ++v) cluster[v] = cluster[v] >= 0 ? remap[cluster[v]] : -1;
    junctions = std::move(kept);
    cluster_meets = std::move(kept_meets);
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
    j.headings.push_back(canonicalHeading(std::atan2(far.y() - near.y(), far.x() - near.x())));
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
    return quantized(pa) < quantized(pb);
  });
  std::vector<int> new_id(junctions.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_id[order[k]] = static_cast<int>(k);
  for (std::size_t k = 0; k < order.size(); ++k) {
    Junction j = junctions[order[k]];
    j.id = static_cast<int>(k);
    topo.junctions.push_back(std::move(j));  // corridors sorted by heading below
  }
  for (const Stub& st : stubs) {
    DeadEnd d = st.dead_end;
    d.id = static_cast<int>(topo.dead_ends.size());
    const int c = st.branch >= 0 ? cluster[st.branch] : -1;
    d.junction = c >= 0 ? new_id[c] : -1;
    topo.dead_ends.push_back(d);
  }
  std::sort(topo.dead_ends.begin(), topo.dead_ends.end(), [](const DeadEnd& a, const DeadEnd& b) {
    return std::pair(a.junction, quantized(a.position)) <
           std::pair(b.junction, quantized(b.position));
  });
  for (std::size_t k = 0; k < topo.dead_ends.size(); ++k)
    topo.dead_ends[k].id = static_cast<int>(k);
  for (std::size_t c = 0; c < corridors.size(); ++c) {
    corridors[c].from = corridor_clusters[c].first >= 0 ? new_id[corridor_clusters[c].first] : -1;
    corridors[c].to = corridor_clusters[c].second >= 0 ? new_id[corridor_clusters[c].second] : -1;
  }

  canonicalizeCorridors(corridors, topo.junctions);

  // Bends along corridors, away from the junctions at their ends.
  for (const Corridor& c : corridors) {
    if (c.from < 0 && c.to < 0) {
      // A loop: walk it twice so a bend at the arbitrary start is seen, keep one lap.
      std::vector<Vec2> twice = c.polyline;
      twice.insert(twice.end(), c.polyline.begin() + 1, c.polyline.end());
      for (const Bend& b : findBends(twice, 0.0, 0.0, settings, c.id)) {
        bool dup = false;
        for (const Bend& o : topo.bends)
          dup |= (o.position - b.position).norm() < 2.0 * settings.bend_window;
        if (!dup) topo.bends.push_back(b);
      }
      continue;
    }
    const double skip_start = c.from >= 0 ? 1.5 * topo.junctions[c.from].radius : 0.0;
    const double skip_end = c.to >= 0 ? 1.5 * topo.junctions[c.to].radius : 0.0;
    for (const Bend& b : findBends(c.polyline, skip_start, skip_end, settings, c.id)) {
      topo.bends.push_back(b);
    }
  }
  topo.corridors = std::move(corridors);
  return topo;
}

}  // namespace mineloop::worldgen
