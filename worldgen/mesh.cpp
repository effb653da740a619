#include "worldgen/mesh.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/error.hpp"

namespace mineloop::worldgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

/// Per CDT vertex: index of the ring point it was created for (-1 for Steiner points).
struct VertexInfo {
  std::int32_t id = -1;
};

/// Per CDT face: domain nesting level (odd = free space) and the floor mesh vertex of each
/// corner (a 2D vertex pinched between two rings has one mesh vertex per side).
struct FaceInfo {
  int nesting_level = -1;
  std::array<std::int32_t, 3> corner{{-1, -1, -1}};
  bool inDomain() const { return nesting_level % 2 == 1; }
};

using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Any intersection of constraints (crossing, overlap, or a new point on a constrained edge)
// throws Cdt::Intersection_of_constraints_exception instead of being resolved.
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;
using Point = Cdt::Point;
using VertexHandle = Cdt::Vertex_handle;
using FaceHandle = Cdt::Face_handle;

/// Steiner points are kept at least this fraction of the resolution away from the rings.
constexpr double kSteinerClearance = 0.25;
/// Guard against absurd resolutions: candidate grid points the mesher will look at.
constexpr double kMaxGridPoints = 2.0e8;

std::string ringName(std::size_t ring) {
  return ring == 0 ? std::string("outer ring") : "hole " + std::to_string(ring - 1);
}

std::string fmt(const Vec2& p) {
  std::ostringstream s;
  s << '(' << p.x() << ", " << p.y() << ')';
  return s.str();
}

/// Drops consecutive duplicates (and a closing repeat of the first vertex), checks the rest.
Polygon2 cleanRing(const Polygon2& ring, std::size_t index) {
  Polygon2 out;
  out.reserve(ring.size());
  for (const Vec2& p : ring) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      throw InputError("mesh: " + ringName(index) + " has a non-finite vertex");
    }
    if (out.empty() || p != out.back()) out.push_back(p);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (out.size() < 3) {
    throw InputError("mesh: " + ringName(index) + " has " + std::to_string(out.size()) +
                     " distinct vertices; a ring needs at least 3");
  }
  if (signedArea(out) == 0.0) {
    throw InputError("mesh: " + ringName(index) + " has zero area");
  }
  return out;
}

/// CGAL's "mark domains" pattern: flood fill from the infinite face, the nesting level
/// increasing by one across each constrained edge. Border edges are processed first in, first
/// out, so every region gets the smallest level through which it can be reached.
void markDomains(Cdt& cdt) {
  for (FaceHandle f : cdt.all_face_handles()) f->info().nesting_level = -1;
  std::vector<Cdt::Edge> border;
  std::vector<FaceHandle> stack;
  auto flood = [&](FaceHandle start, int level) {
    if (start->info().nesting_level != -1) return;
    start->info().nesting_level = level;
    stack.push_back(start);
    while (!stack.empty()) {
      const FaceHandle f = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const FaceHandle n = f->neighbor(i);
        if (n->info().nesting_level != -1) continue;
        if (f->is_constrained(i)) {
          border.emplace_back(f, i);
        } else {
          n->info().nesting_level = level;
          stack.push_back(n);
        }
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  for (std::size_t k = 0; k < border.size(); ++k) {
    const Cdt::Edge e = border[k];
    flood(e.first->neighbor(e.second), e.first->info().nesting_level + 1);
  }
}

std::uint64_t edgeKey(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

/// The ring edges bucketed on a square grid, for "is this point near a ring" queries.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Vec2>& points, const std::vector<std::int32_t>& next,
              const Vec2& lo, const Vec2& hi, double cell)
      : points_(points), next_(next), lo_(lo), cell_(cell) {
    nx_ = static_cast<std::int64_t>(std::floor((hi.x() - lo.x()) / cell)) + 1;
    ny_ = static_cast<std::int64_t>(std::floor((hi.y() - lo.y()) / cell)) + 1;
    for (std::size_t s = 0; s < points.size(); ++s) {
      const Vec2 a = points[s], b = points[static_cast<std::size_t>(next[s])];
      const double pieces = std::max(1.0, std::ceil((b - a).norm() / cell));
      const auto n = static_cast<std::int64_t>(pieces);
      for (std::int64_t k = 0; k < n; ++k) {
        // Each piece is at most one cell long, so its bounding box spans at most 2x2 cells.
        const Vec2 p = a + (b - a) * (static_cast<double>(k) / pieces);
        const Vec2 q = k + 1 == n ? b : Vec2(a + (b - a) * (static_cast<double>(k + 1) / pieces));
        const std::int64_t x0 = cellX(std::min(p.x(), q.x())), x1 = cellX(std::max(p.x(), q.x()));
        const std::int64_t y0 = cellY(std::min(p.y(), q.y())), y1 = cellY(std::max(p.y(), q.y()));
        for (std::int64_t y = y0; y <= y1; ++y) {
          for (std::int64_t x = x0; x <= x1; ++x) {
            entries_.emplace_back(y * nx_ + x, static_cast<std::int32_t>(s));
          }
        }
      }
    }
    std::sort(entries_.begin(), entries_.end());
    entries_.erase(std::unique(entries_.begin(), entries_.end()), entries_.end());
  }

  /// True when some ring edge is closer than `radius` (at most one cell) to p.
  bool near(const Vec2& p, double radius) const {
    const double r2 = radius * radius;
    const std::int64_t cx = cellX(p.x()), cy = cellY(p.y());
    for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, ny_ - 1); ++y) {
      for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, nx_ - 1);
           ++x) {
        const std::int64_t key = y * nx_ + x;
        auto it = std::lower_bound(entries_.begin(), entries_.end(),
                                   std::pair<std::int64_t, std::int32_t>(key, -1));
        for (; it != entries_.end() && it->first == key; ++it) {
          const auto s = static_cast<std::size_t>(it->second);
          if (squaredDistanceToSegment(p, points_[s], points_[static_cast<std::size_t>(next_[s])]) <
              r2) {
            return true;
          }
        }
      }
    }
    return false;
  }

 private:
  static double squaredDistanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 d = b - a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + t * d)).squaredNorm();
  }
  std::int64_t cellX(double x) const {
    return std::clamp(static_cast<std::int64_t>(std::floor((x - lo_.x()) / cell_)), std::int64_t{0},
                      nx_ - 1);
  }
  std::int64_t cellY(double y) const {
    return std::clamp(static_cast<std::int64_t>(std::floor((y - lo_.y()) / cell_)), std::int64_t{0},
                      ny_ - 1);
  }

  const std::vector<Vec2>& points_;
  const std::vector<std::int32_t>& next_;
  Vec2 lo_;
  double cell_;
  std::int64_t nx_ = 1, ny_ = 1;
  std::vector<std::pair<std::int64_t, std::int32_t>> entries_;  ///< (cell, segment), sorted
};

}  // namespace

TriMesh buildMineMesh(const FreeSpace& free_space, const Terrain& terrain,
                      const MeshSettings& settings) {
  const double res = settings.floor_resolution;
  if (!std::isfinite(res) || res <= 0.0) {
    throw InputError("mesh: floor_resolution must be positive, got " + std::to_string(res));
  }
  if (!free_space.hole_is_clutter.empty() &&
      free_space.hole_is_clutter.size() != free_space.holes.size()) {
    throw InputError("mesh: hole_is_clutter has " +
                     std::to_string(free_space.hole_is_clutter.size()) + " flags for " +
                     std::to_string(free_space.holes.size()) + " holes");
  }

  // ---- rings as one flat point list; segment s runs from point s to point next[s] ------
  std::vector<Vec2> points;
  std::vector<std::int32_t> next;
  std::vector<std::int32_t> ring_of;
  const std::size_t ring_count = free_space.holes.size() + 1;
  for (std::size_t r = 0; r < ring_count; ++r) {
    const Polygon2 ring = cleanRing(r == 0 ? free_space.outer : free_space.holes[r - 1], r);
    if (points.size() + ring.size() >
        static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 4)) {
      throw InputError("mesh: too many ring vertices");
    }
    const auto first = static_cast<std::int32_t>(points.size());
    for (std::size_t k = 0; k < ring.size(); ++k) {
      points.push_back(ring[k]);
      next.push_back(k + 1 == ring.size() ? first : static_cast<std::int32_t>(points.size()));
      ring_of.push_back(static_cast<std::int32_t>(r));
    }
  }
  const std::size_t n_points = points.size();

  // ---- constrained triangulation of the rings ---------------------------------------
  Cdt cdt;
  std::vector<Point> cgal_points;
  cgal_points.reserve(n_points);
  for (const Vec2& p : points) cgal_points.emplace_back(p.x(), p.y());
  std::vector<VertexHandle> handle(n_points);
  {
    // As CGAL's own insert_constraints(): spatially sorted insertion with a hint.
    std::vector<std::size_t> order(n_points);
    std::iota(order.begin(), order.end(), std::size_t{0});
    using SortTraits =
        CGAL::Spatial_sort_traits_adapter_2<K, CGAL::Pointer_property_map<Point>::const_type>;
    CGAL::spatial_sort(order.begin(), order.end(),
                       SortTraits(CGAL::make_property_map(std::as_const(cgal_points))));
    FaceHandle hint;
    for (const std::size_t k : order) {
      handle[k] = cdt.insert(cgal_points[k], hint);
      hint = handle[k]->face();
      if (handle[k]->info().id < 0) handle[k]->info().id = static_cast<std::int32_t>(k);
    }
  }
  std::unordered_map<std::uint64_t, std::int32_t> ring_of_edge;
  ring_of_edge.reserve(n_points);
  for (std::size_t s = 0; s < n_points; ++s) {
    const VertexHandle a = handle[s], b = handle[static_cast<std::size_t>(next[s])];
    try {
      cdt.insert_constraint(a, b);
    } catch (const Cdt::Intersection_of_constraints_exception&) {
      throw InputError("mesh: edge " + fmt(points[s]) + "-" +
                       fmt(points[static_cast<std::size_t>(next[s])]) + " of " +
                       ringName(static_cast<std::size_t>(ring_of[s])) +
                       " crosses or overlaps another ring edge");
    }
    ring_of_edge.emplace(edgeKey(a->info().id, b->info().id), ring_of[s]);
  }
  markDomains(cdt);

  // Every ring edge must still be one edge of the triangulation (no vertex of another ring
  // on it) and separate free space from rock at the right nesting depth.
  for (std::size_t s = 0; s < n_points; ++s) {
    const auto r = static_cast<std::size_t>(ring_of[s]);
    auto where = [&] {
      return "edge " + fmt(points[s]) + "-" + fmt(points[static_cast<std::size_t>(next[s])]) +
             " of " + ringName(r);
    };
    FaceHandle f;
    int i = 0;
    if (!cdt.is_edge(handle[s], handle[static_cast<std::size_t>(next[s])], f, i)) {
      throw InputError("mesh: a vertex of another ring lies on " + where());
    }
    const int a = f->info().nesting_level, b = f->neighbor(i)->info().nesting_level;
    const int lo = std::min(a, b), hi = std::max(a, b);
    if (hi != lo + 1) {
      throw InputError("mesh: " + where() + " does not separate free space from rock " +
                       "(duplicated or overlapping rings)");
    }
    if (r == 0 && lo != 0) throw InputError("mesh: the outer ring lies inside another ring");
    if (r > 0 && lo != 1) {
      throw InputError("mesh: " + ringName(r) +
                       " is not inside the free space (outside the outer ring or inside "
                       "another hole)");
    }
  }

  // ---- Steiner points on a world-aligned grid, inside the domain, clear of the rings ----
  Vec2 lo = points.front(), hi = points.front();
  for (const Vec2& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double i0 = std::ceil(lo.x() / res), i1 = std::floor(hi.x() / res);
  const double j0 = std::ceil(lo.y() / res), j1 = std::floor(hi.y() / res);
  if ((i1 - i0 + 1.0) * (j1 - j0 + 1.0) > kMaxGridPoints) {
    throw InputError("mesh: floor_resolution " + std::to_string(res) +
                     " m is too fine for a plan of " + std::to_string(hi.x() - lo.x()) + " x " +
                     std::to_string(hi.y() - lo.y()) + " m");
  }
  std::vector<Point> steiner;
  if (i1 >= i0 && j1 >= j0) {
    const SegmentGrid grid(points, next, lo, hi, res);
    const double clearance = kSteinerClearance * res;
    FaceHandle hint;
    for (auto j = static_cast<std::int64_t>(j0); j <= static_cast<std::int64_t>(j1); ++j) {
      for (auto i = static_cast<std::int64_t>(i0); i <= static_cast<std::int64_t>(i1); ++i) {
        const Vec2 p(static_cast<double>(i) * res, static_cast<double>(j) * res);
        const Point q(p.x(), p.y());
        Cdt::Locate_type lt;
        int li = 0;
        const FaceHandle f = cdt.locate(q, lt, li, hint);
        hint = f;
        if (cdt.is_infinite(f) || !f->info().inDomain()) continue;
        if (lt == Cdt::VERTEX || grid.near(p, clearance)) continue;
        steiner.push_back(q);
      }
    }
  }
  cdt.insert(steiner.begin(), steiner.end());
  markDomains(cdt);

  // ---- mesh vertices: one per 2D vertex and fan of in-domain faces around it -----------
  std::vector<Vec2> plan_xy;
  plan_xy.reserve(cdt.number_of_vertices());
  std::vector<FaceHandle> around;
  for (const VertexHandle v : cdt.finite_vertex_handles()) {
    around.clear();
    Cdt::Face_circulator fc = cdt.incident_faces(v), done = fc;
    do {
      around.push_back(fc);
    } while (++fc != done);
    const std::size_t m = around.size();
    std::size_t start = m;
    bool any = false, all = true;
    for (std::size_t k = 0; k < m; ++k) {
      const bool in = around[k]->info().inDomain();
      any = any || in;
      all = all && in;
      if (in && start == m && !around[(k + m - 1) % m]->info().inDomain()) start = k;
    }
    if (!any) continue;
    if (all) start = 0;
    std::int32_t id = -1;
    bool prev_in = false;
    for (std::size_t t = 0; t < m; ++t) {
      const FaceHandle f = around[(start + t) % m];
      const bool in = f->info().inDomain();
      if (in) {
        if (!prev_in) {
          id = static_cast<std::int32_t>(plan_xy.size());
          plan_xy.emplace_back(v->point().x(), v->point().y());
        }
        f->info().corner[static_cast<std::size_t>(f->index(v))] = id;
      }
      prev_in = in;
    }
  }
  if (plan_xy.empty()) throw InputError("mesh: the free space is empty");
  if (plan_xy.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2)) {
    throw InputError("mesh: too many vertices");
  }
  const auto n = static_cast<std::int32_t>(plan_xy.size());

  TriMesh mesh;
  mesh.vertices.resize(2 * plan_xy.size());
  for (std::size_t k = 0; k < plan_xy.size(); ++k) {
    const Vec2& p = plan_xy[k];
    mesh.vertices[k] = Vec3(p.x(), p.y(), terrain.floorZ(p));
    mesh.vertices[k + plan_xy.size()] = Vec3(p.x(), p.y(), terrain.roofZ(p));
  }

  // ---- triangles: floor (normal down), roof (normal up), walls (normal into the rock) ---
  std::vector<FaceHandle> domain;
  std::size_t wall_edges = 0;
  for (const FaceHandle f : cdt.finite_face_handles()) {
    if (!f->info().inDomain()) continue;
    domain.push_back(f);
    for (int i = 0; i < 3; ++i) {
      if (f->is_constrained(i) && !f->neighbor(i)->info().inDomain()) ++wall_edges;
    }
  }
  if (domain.empty()) throw InputError("mesh: the free space is empty");
  mesh.triangles.reserve(2 * domain.size() + 2 * wall_edges);
  mesh.labels.reserve(mesh.triangles.capacity());
  for (const FaceHandle f : domain) {
    const auto& c = f->info().corner;
    mesh.triangles.emplace_back(c[0], c[2], c[1]);
    mesh.labels.push_back(SurfaceLabel::kFloor);
  }
  for (const FaceHandle f : domain) {
    const auto& c = f->info().corner;
    mesh.triangles.emplace_back(c[0] + n, c[1] + n, c[2] + n);
    mesh.labels.push_back(SurfaceLabel::kRoof);
  }
  for (const FaceHandle f : domain) {
    for (int i = 0; i < 3; ++i) {
      if (!f->is_constrained(i) || f->neighbor(i)->info().inDomain()) continue;
      // The face is counter-clockwise, so the free space is left of a -> b.
      const int ia = Cdt::ccw(i), ib = Cdt::cw(i);
      const std::int32_t a = f->info().corner[static_cast<std::size_t>(ia)];
      const std::int32_t b = f->info().corner[static_cast<std::size_t>(ib)];
      SurfaceLabel label = SurfaceLabel::kRib;
      const auto it =
          ring_of_edge.find(edgeKey(f->vertex(ia)->info().id, f->vertex(ib)->info().id));
      if (it != ring_of_edge.end() && it->second > 0 && !free_space.hole_is_clutter.empty() &&
          free_space.hole_is_clutter[static_cast<std::size_t>(it->second - 1)]) {
        label = SurfaceLabel::kClutter;
      }
      mesh.triangles.emplace_back(a, b, b + n);
      mesh.triangles.emplace_back(a, b + n, a + n);
      mesh.labels.push_back(label);
      mesh.labels.push_back(label);
    }
  }
  return mesh;
}

}  // namespace mineloop::worldgen
