#pragma once
/// Validation of a mine mesh with CGAL's Polygon_mesh_processing: manifoldness, closedness,
/// orientation, self-intersections, volume and area.
#include <cstddef>

#include "common/geometry.hpp"

namespace mineloop::worldgen {

/// What checkMesh found. Fields that need an earlier test to pass stay at their defaults when
/// it does not (orientation and volume need a closed mesh, everything needs a polygon mesh).
struct MeshReport {
  std::size_t vertices = 0;   ///< vertices in the input
  std::size_t triangles = 0;  ///< triangles in the input
  /// The triangle soup is a valid 2-manifold polygon mesh
  /// (CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh).
  bool polygon_mesh = false;
  bool closed = false;                    ///< no border edges (CGAL::is_closed)
  bool outward_oriented = false;          ///< normals point out of the enclosed volume
  bool self_intersection_tested = false;  ///< does_self_intersect was run
  bool self_intersects = false;           ///< some triangles intersect (when tested)
  double volume = 0.0;                    ///< enclosed volume, closed meshes only [m^3]
  double area = 0.0;                      ///< total surface area [m^2]
};

/// Checks `mesh`. The self-intersection test is slow on big meshes and runs only when
/// `test_self_intersections` is set. Orientation is tested on one connected component (CGAL
/// assumes all components are oriented alike). Throws InputError when a triangle references a
/// vertex that does not exist.
MeshReport checkMesh(const TriMesh& mesh, bool test_self_intersections);

}  // namespace mineloop::worldgen
