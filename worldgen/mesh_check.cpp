#include "worldgen/mesh_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>  // is_polygon_soup_a_polygon_mesh
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <string>
#include <vector>

#include "common/error.hpp"

namespace mineloop::worldgen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;
namespace PMP = CGAL::Polygon_mesh_processing;

}  // namespace

MeshReport checkMesh(const TriMesh& mesh, bool test_self_intersections) {
  MeshReport report;
  report.vertices = mesh.vertices.size();
  report.triangles = mesh.triangles.size();

  std::vector<Point3> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    std::array<std::size_t, 3> polygon{};
    for (int k = 0; k < 3; ++k) {
      const int index = mesh.triangles[t][k];
      if (index < 0 || static_cast<std::size_t>(index) >= mesh.vertices.size()) {
        throw InputError("checkMesh: triangle " + std::to_string(t) + " references vertex " +
                         std::to_string(index) + " of " + std::to_string(mesh.vertices.size()));
      }
      polygon[static_cast<std::size_t>(k)] = static_cast<std::size_t>(index);
    }
    polygons.push_back(polygon);
  }
  if (polygons.empty()) return report;

  report.polygon_mesh = PMP::is_polygon_soup_a_polygon_mesh(polygons);
  if (!report.polygon_mesh) return report;

  // The soup was just checked, so build the halfedge mesh directly: the soup converter would
  // run the same (costly) check again as its precondition.
  SurfaceMesh sm;
  sm.reserve(points.size(), 3 * polygons.size() / 2, polygons.size());
  for (const Point3& p : points) sm.add_vertex(p);
  for (const auto& polygon : polygons) {
    const SurfaceMesh::Face_index f =
        sm.add_face(SurfaceMesh::Vertex_index(static_cast<SurfaceMesh::size_type>(polygon[0])),
                    SurfaceMesh::Vertex_index(static_cast<SurfaceMesh::size_type>(polygon[1])),
                    SurfaceMesh::Vertex_index(static_cast<SurfaceMesh::size_type>(polygon[2])));
    if (f == SurfaceMesh::null_face()) {
      report.polygon_mesh = false;
      return report;
    }
  }
  report.area = PMP::area(sm);
  report.closed = CGAL::is_closed(sm);
  if (report.closed) {
    report.outward_oriented = PMP::is_outward_oriented(sm);
    report.volume = PMP::volume(sm);
  }
  if (test_self_intersections) {
    report.self_intersection_tested = true;
    report.self_intersects = PMP::does_self_intersect(sm);
  }
  return report;
}

}  // namespace mineloop::worldgen
