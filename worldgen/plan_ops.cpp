#include "worldgen/plan_ops.hpp"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <iterator>

namespace mineloop::worldgen {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using EPolygon = CGAL::Polygon_2<EK>;
using EPolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;
using EPolygonSet = CGAL::Polygon_set_2<EK>;

EPolygon toExact(const Polygon2& polygon) {
  EPolygon out;
  for (const Vec2& p : polygon) out.push_back(EK::Point_2(p.x(), p.y()));
  if (out.size() >= 3 && out.is_clockwise_oriented()) out.reverse_orientation();
  return out;
}

Polygon2 toDouble(const EPolygon& polygon) {
  Polygon2 out;
  out.reserve(polygon.size());
  for (auto it = polygon.vertices_begin(); it != polygon.vertices_end(); ++it) {
    out.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
  }
  if (signedArea(out) < 0.0) std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<FreeComponent> subtractSolids(const Polygon2& container,
                                          const std::vector<Polygon2>& solids) {
  std::vector<EPolygon> exact_solids;
  exact_solids.reserve(solids.size());
  for (const Polygon2& s : solids) exact_solids.push_back(toExact(s));
  EPolygonSet solid_set;
  solid_set.join(exact_solids.begin(), exact_solids.end());

  EPolygonSet free_set(toExact(container));
  free_set.difference(solid_set);

  std::vector<EPolygonWithHoles> pieces;
  free_set.polygons_with_holes(std::back_inserter(pieces));
  std::vector<FreeComponent> out;
  for (const EPolygonWithHoles& piece : pieces) {
    FreeComponent component;
    component.outer = toDouble(piece.outer_boundary());
    for (auto h = piece.holes_begin(); h != piece.holes_end(); ++h) {
      component.holes.push_back(toDouble(*h));
    }
    out.push_back(std::move(component));
  }
  return out;
}

bool interiorsOverlap(const Polygon2& a, const Polygon2& b) {
  const EPolygon ea = toExact(a), eb = toExact(b);
  std::vector<EPolygonWithHoles> common;
  CGAL::intersection(ea, eb, std::back_inserter(common));
  for (const auto& piece : common) {
    if (CGAL::to_double(piece.outer_boundary().area()) > 1e-9) return true;
  }
  return false;
}

bool isSimple(const Polygon2& polygon) {
  using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
  CGAL::Polygon_2<IK> p;
  for (const Vec2& v : polygon) p.push_back(IK::Point_2(v.x(), v.y()));
  return p.size() >= 3 && p.is_simple();
}

}  // namespace mineloop::worldgen
