// The GVD of a plan's obstacles from CGAL's segment Delaunay graph of every rib segment: the
// Voronoi vertices (recomputed in closed form where CGAL's inexact construction is off), the
// Voronoi edges between sites of different labels (and between parts of one rib far apart
// along it, GvdSettings::same_rib_ratio), sampled along their parabolic arcs, in free space
// only, without the branches into contacts between solids. What the corridor graph is read
// from (topology.cpp).
#include "worldgen/gvd_graph.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Segment_Delaunay_graph_2.h>
#include <CGAL/Segment_Delaunay_graph_filtered_traits_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "common/error.hpp"

namespace mineloop::worldgen::detail {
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

/// A Voronoi site as plain doubles.
PlainSite plainSite(SDG::Vertex_handle v) {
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
}

/// The segment Delaunay graph of every rib segment, and where each of its sites lies on the
/// obstacles' outlines.
class RibSdg {
 public:
  explicit RibSdg(const std::vector<GvdObstacle>& obstacles);

  SDG& sdg() { return sdg_; }

  /// The label of a site: the solid its rib edge came from (an edge's label; a vertex takes
  /// the label of the edge that starts at it).
  int labelOf(SDG::Vertex_handle v) const {
    const SDG::Site_2 site = v->site();
    if (site.is_point()) {
      const VertexRef r = refOf(site.point());
      return edgeLabel(r, r.index);
    }
    const auto [a, first] = edgeOf(site);
    return edgeLabel(a, first);
  }

  /// Two sites of one outline farther apart along it, the shorter way round, than
  /// same_rib_ratio times their distance across the free space (twice the larger clearance
  /// of the edge's two Voronoi vertices: which face the edge is reported from follows the
  /// faces' places in memory, so both ends are used alike).
  bool farAlongRib(SDG::Face_handle f, SDG::Face_handle n, SDG::Vertex_handle v1,
                   SDG::Vertex_handle v2, double same_rib_ratio);

  /// The Voronoi vertex of a finite face [m]: CGAL's construction, recomputed in closed form
  /// when it is not equidistant from the face's three sites or lies outside the mine; NaN
  /// when no equidistant point has an empty circle.
  Vec2 vertexOf(SDG::Face_handle f);

 private:
  VertexRef refOf(const K::Point_2& p) const { return where_.at(PointKey{p.x(), p.y()}); }
  int edgeLabel(const VertexRef& r, int edge) const {
    const GvdObstacle& o = obstacles_[r.obstacle];
    return o.edge_labels.empty() ? o.id : o.edge_labels[edge];
  }
  /// A segment site's first vertex and the index of its edge along the outline.
  std::pair<VertexRef, int> edgeOf(const SDG::Site_2& site) const {
    const VertexRef a = refOf(site.source()), b = refOf(site.target());
    const int n = static_cast<int>(obstacles_[a.obstacle].outline.size());
    return {a, b.index == (a.index + 1) % n ? a.index : b.index};
  }
  /// Where a site lies along its outline: [from, to] in arc length [m], and its obstacle.
  std::pair<double, double> span(SDG::Vertex_handle v, int& obstacle) const {
    const SDG::Site_2 site = v->site();
    if (site.is_point()) {
      const VertexRef r = refOf(site.point());
      obstacle = r.obstacle;
      return {along_[r.obstacle][r.index], along_[r.obstacle][r.index]};
    }
    const auto [a, first] = edgeOf(site);
    obstacle = a.obstacle;
    return {along_[a.obstacle][first], along_[a.obstacle][first + 1]};
  }

  const std::vector<GvdObstacle>& obstacles_;
  std::unordered_map<PointKey, VertexRef, PointKeyHash> where_;
  /// Arc length [m] along each outline at each of its vertices, the last entry its perimeter.
  std::vector<std::vector<double>> along_;
  Vec2 mid_;                  ///< centre of the obstacles' bounding box [m]
  double half_extent_ = 0.0;  ///< half its larger side, plus a metre [m]
  SDG sdg_;
};

RibSdg::RibSdg(const std::vector<GvdObstacle>& obstacles) : obstacles_(obstacles) {
  std::vector<K::Point_2> points;
  std::vector<std::pair<std::size_t, std::size_t>> indices;
  for (std::size_t oi = 0; oi < obstacles.size(); ++oi) {
    const GvdObstacle& o = obstacles[oi];
    if (o.outline.size() < 3) throw InputError("GVD obstacle with fewer than 3 vertices");
    if (!o.edge_labels.empty() && o.edge_labels.size() != o.outline.size()) {
      throw std::invalid_argument("GVD obstacle: one edge label per outline vertex");
    }
    const std::size_t base = points.size(), n = o.outline.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2& p = o.outline[k];
      points.emplace_back(p.x(), p.y());
      const VertexRef ref{static_cast<int>(oi), static_cast<int>(k)};
      if (!where_.emplace(PointKey{p.x(), p.y()}, ref).second) {
        throw InputError("two rib vertices coincide: obstacles must be disjoint");
      }
      indices.emplace_back(base + k, base + (k + 1) % n);
    }
  }
  sdg_.insert_segments(points.begin(), points.end(), indices.begin(), indices.end());
  along_.resize(obstacles.size());
  Vec2 box_lo = obstacles.front().outline.front(), box_hi = box_lo;
  for (std::size_t oi = 0; oi < obstacles.size(); ++oi) {
    const Polygon2& r = obstacles[oi].outline;
    along_[oi].assign(r.size() + 1, 0.0);
    for (std::size_t k = 0; k < r.size(); ++k) {
      along_[oi][k + 1] = along_[oi][k] + (r[(k + 1) % r.size()] - r[k]).norm();
      box_lo = box_lo.cwiseMin(r[k]);
      box_hi = box_hi.cwiseMax(r[k]);
    }
  }
  mid_ = 0.5 * (box_lo + box_hi);
  half_extent_ = 0.5 * (box_hi - box_lo).maxCoeff() + 1.0;
}

bool RibSdg::farAlongRib(SDG::Face_handle f, SDG::Face_handle n, SDG::Vertex_handle v1,
                         SDG::Vertex_handle v2, double same_rib_ratio) {
  int o1 = 0, o2 = 0;
  const auto [a0, a1] = span(v1, o1);
  const auto [b0, b1] = span(v2, o2);
  if (o1 != o2) return false;
  const double perimeter = along_[o1].back();
  const double gap = std::max({0.0, b0 - a1, a0 - b1});
  const double round = std::max(0.0, perimeter - std::max(a1, b1) + std::min(a0, b0));
  double clearance = 0.0;
  for (const SDG::Face_handle face : {f, n}) {
    const K::Point_2 c = sdg_.primal(face);
    const Vec2 x(c.x(), c.y());
    if (!x.allFinite()) return false;
    clearance = std::max(clearance, plainSite(v1).distance(x));
  }
  return std::min(gap, round) > same_rib_ratio * 2.0 * clearance;
}

Vec2 RibSdg::vertexOf(SDG::Face_handle f) {
  const PlainSite sites[3] = {plainSite(f->vertex(0)), plainSite(f->vertex(1)),
                              plainSite(f->vertex(2))};
  const K::Point_2 c = sdg_.primal(f);
  Vec2 x(c.x(), c.y());
  const double scale = 1.0 + 2.0 * half_extent_;  // tolerances relative to the mine's size
  const bool in_box = x.allFinite() && (x - mid_).cwiseAbs().maxCoeff() <= half_extent_;
  if (in_box && !(residual(x, sites) > 1e-6 * scale)) return x;  // NaN: kept, as CGAL built it
  auto empty = [&](const Vec2& p, double radius) {
    const SDG::Vertex_handle v = sdg_.nearest_neighbor(K::Point_2(p.x(), p.y()));
    return plainSite(v).distance(p) >= radius;
  };
  // No equidistant point with an empty circle: a near-degenerate face outside the workings
  // (the SDG covers the whole plane). Marked, then dropped with the solid.
  if (!robustVertex(sites, x, empty)) x = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return x;
}

/// The points of the parabolic arc between a corner site and a rib segment site along the
/// edge a-b, sampled from the lexicographically smaller end so that the points do not depend
/// on the vertex numbering (canonical order, see canonicalizeCorridors).
void addArc(RawGraph& g, int a, int b, const SDG::Site_2& s1, const SDG::Site_2& s2) {
  const SDG::Site_2& pt = s1.is_point() ? s1 : s2;
  const SDG::Site_2& sg = s1.is_point() ? s2 : s1;
  const Vec2 focus(pt.point().x(), pt.point().y());
  const Vec2 q0(sg.source().x(), sg.source().y()), q1(sg.target().x(), sg.target().y());
  const int lo_id = std::min(a, b), hi_id = std::max(a, b);
  const bool forward = quantized(g.position[lo_id]) <= quantized(g.position[hi_id]);
  std::vector<Vec2> pts =
      forward ? sampleParabola(focus, q0, q1, g.position[lo_id], g.position[hi_id], 0.25)
              : sampleParabola(focus, q0, q1, g.position[hi_id], g.position[lo_id], 0.25);
  if (!forward) std::reverse(pts.begin(), pts.end());
  if (!pts.empty()) g.arcs[{lo_id, hi_id}] = std::move(pts);
}

/// The vertices to drop: those with no Voronoi vertex, and those inside a solid. With labels,
/// different obstacles can be one connected body (a fall against a pillar), and their Voronoi
/// edges then also run inside the solid; only free space is kept.
std::vector<bool> solidVertices(const RawGraph& g, const std::vector<GvdObstacle>& obstacles) {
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
  return solid;
}

}  // namespace

RawGraph buildRawGraph(const std::vector<GvdObstacle>& obstacles, double same_rib_ratio) {
  RibSdg rib(obstacles);
  SDG& sdg = rib.sdg();
  RawGraph g;
  std::unordered_map<const void*, int> face_index;
  auto indexOf = [&](SDG::Face_handle f) {
    const auto [it, inserted] = face_index.emplace(&*f, static_cast<int>(g.position.size()));
    if (inserted) {
      const Vec2 x = rib.vertexOf(f);
      g.position.push_back(x);
      g.clearance.push_back(x.allFinite() ? plainSite(f->vertex(0)).distance(x) : 0.0);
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
    if (rib.labelOf(v1) == rib.labelOf(v2) &&
        !(same_rib_ratio > 0.0 && rib.farAlongRib(f, n, v1, v2, same_rib_ratio))) {
      continue;
    }
    const int a = indexOf(f), b = indexOf(n);
    if (a == b) continue;
    g.adjacency[a].push_back(b);
    g.adjacency[b].push_back(a);
    g.edges.emplace_back(a, b);
    const SDG::Site_2 s1 = v1->site(), s2 = v2->site();
    if (s1.is_point() != s2.is_point() && g.position[a].allFinite() && g.position[b].allFinite()) {
      addArc(g, a, b, s1, s2);
    }
  }
  return pruneContactBranches(compact(g, solidVertices(g, obstacles), nullptr));
}

}  // namespace mineloop::worldgen::detail
