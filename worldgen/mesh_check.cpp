#include "worldgen/mesh_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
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

  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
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
