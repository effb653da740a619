#pragma once
/// Polygon set operations on the coarse plan (CGAL General_polygon_set_2, exact kernel).
/// Private to worldgen; the header shows no CGAL type.
#include <vector>

#include "common/geometry.hpp"

namespace mineloop::worldgen {

/// One connected piece of free space: its outer ring and its holes (all counter-clockwise).
struct FreeComponent {
  Polygon2 outer;
  std::vector<Polygon2> holes;
};

/// Free space = container minus the union of the solids. Solids may overlap each other and
/// the container's outside; overlapping solids become one hole. Exact arithmetic.
std::vector<FreeComponent> subtractSolids(const Polygon2& container,
                                          const std::vector<Polygon2>& solids);

/// True when the interiors of the two simple polygons intersect (touching is not overlap).
bool interiorsOverlap(const Polygon2& a, const Polygon2& b);

/// True when the polygon is simple (no self-intersection).
bool isSimple(const Polygon2& polygon);

}  // namespace mineloop::worldgen
