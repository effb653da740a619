#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.hpp"
#include "common/geometry.hpp"
#include "worldgen/mesh.hpp"
#include "worldgen/mesh_check.hpp"
#include "worldgen/plan.hpp"
#include "worldgen/terrain.hpp"

namespace mineloop::worldgen {
namespace {

Polygon2 rectangle(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

Terrain flatTerrain(double seam) {
  return Terrain(1, seam, SurfaceNoise{0, 10, 1}, SurfaceNoise{0, 10, 1}, {});
}

Terrain undulatingTerrain() {
  return Terrain(7, 2.0, SurfaceNoise{0.2, 5.0, 3}, SurfaceNoise{0.2, 4.0, 3},
                 {Mound{Vec2(2.0, 2.0), 1.5, 0.3}});
}

/// 10 x 8 m room with a 2 x 2 m hole at [4, 6] x [3, 5].
FreeSpace roomWithHole(bool clutter) {
  FreeSpace fs;
  fs.outer = rectangle(0, 0, 10, 8);
  fs.holes = {rectangle(4, 3, 6, 5)};
  fs.hole_is_clutter = {clutter};
  return fs;
}

Vec3 normal(const TriMesh& mesh, std::size_t t) {
  const auto& tri = mesh.triangles[t];
  const Vec3& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
  const Vec3& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
  const Vec3& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
  return (b - a).cross(c - a);  // length = twice the area
}

Vec3 centroid(const TriMesh& mesh, std::size_t t) {
  const auto& tri = mesh.triangles[t];
  return (mesh.vertices[static_cast<std::size_t>(tri[0])] +
          mesh.vertices[static_cast<std::size_t>(tri[1])] +
          mesh.vertices[static_cast<std::size_t>(tri[2])]) /
         3.0;
}

bool onHoleOutline(const Vec2& p) {
  const bool in_x = p.x() > 4.0 - 1e-9 && p.x() < 6.0 + 1e-9;
  const bool in_y = p.y() > 3.0 - 1e-9 && p.y() < 5.0 + 1e-9;
  return in_x && in_y;
}

TEST(MineMesh, FlatRoomWithHoleMatchesAnalyticVolumeAndArea) {
  const double seam = 2.5;
  const TriMesh mesh = buildMineMesh(roomWithHole(false), flatTerrain(seam));
  const MeshReport r = checkMesh(mesh, true);
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward_oriented);
  EXPECT_TRUE(r.self_intersection_tested);
  EXPECT_FALSE(r.self_intersects);
  EXPECT_NEAR(r.volume, (80.0 - 4.0) * seam, 1e-6);
  EXPECT_NEAR(r.area, 2.0 * (80.0 - 4.0) + (36.0 + 8.0) * seam, 1e-6);
  EXPECT_EQ(r.vertices, mesh.vertices.size());
  EXPECT_EQ(r.triangles, mesh.triangles.size());
  EXPECT_EQ(mesh.labels.size(), mesh.triangles.size());
  // 8 ring vertices plus the grid points x in 1..9, y in 1..7 minus the 3 x 3 inside or on
  // the hole: 8 + 63 - 9 = 62 floor vertices, as many roof vertices.
  EXPECT_EQ(mesh.vertices.size(), 2u * 62u);
}

TEST(MineMesh, SteinerPointsAreOnTheGridAndClearOfTheRings) {
  const FreeSpace fs = roomWithHole(false);
  const double res = 0.45;  // x = 9.9 lies 0.1 m (< 0.25 * res) from the wall at x = 10
  const TriMesh mesh = buildMineMesh(fs, flatTerrain(2.0), MeshSettings{res});
  int steiner = 0;
  for (const Vec3& v : mesh.vertices) {
    const Vec2 p = v.head<2>();
    const double d = std::min(distanceToOutline(p, fs.outer), distanceToOutline(p, fs.holes[0]));
    if (d == 0.0) continue;  // a ring vertex
    ++steiner;
    EXPECT_GE(d, 0.25 * res) << p.transpose();
    EXPECT_NEAR(p.x() / res, std::round(p.x() / res), 1e-9);
    EXPECT_NEAR(p.y() / res, std::round(p.y() / res), 1e-9);
    EXPECT_TRUE(contains(fs.outer, p) && !contains(fs.holes[0], p)) << p.transpose();
  }
  EXPECT_GT(steiner, 2 * 100);  // floor and roof copies of ~(76 / 0.49) grid points
}

TEST(MineMesh, UndulatingTerrainStaysClosedAndMatchesIntegratedVolume) {
  const Terrain terrain = undulatingTerrain();
  const FreeSpace fs = roomWithHole(true);
  const TriMesh mesh = buildMineMesh(fs, terrain, MeshSettings{0.5});
  const MeshReport r = checkMesh(mesh, true);
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward_oriented);
  EXPECT_TRUE(r.self_intersection_tested);
  EXPECT_FALSE(r.self_intersects);

  // Midpoint rule on a 2 cm grid of roofZ - floorZ over the free area.
  const double h = 0.02;
  double integral = 0.0;
  for (int j = 0; j < 400; ++j) {
    for (int i = 0; i < 500; ++i) {
      const Vec2 p((i + 0.5) * h, (j + 0.5) * h);
      if (p.x() > 4.0 && p.x() < 6.0 && p.y() > 3.0 && p.y() < 5.0) continue;
      integral += (terrain.roofZ(p) - terrain.floorZ(p)) * h * h;
    }
  }
  EXPECT_NEAR(r.volume, integral, 0.02 * integral);
  // The terrain really is undulating: the volume is not that of a flat seam.
  EXPECT_GT(std::abs(integral - 76.0 * 2.0), 0.5);

  // Floor vertices sit on the floor, roof vertices on the roof.
  const std::size_t n = mesh.vertices.size() / 2;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = mesh.vertices[k].head<2>();
    EXPECT_EQ(mesh.vertices[k].z(), terrain.floorZ(p));
    EXPECT_EQ(mesh.vertices[k + n].z(), terrain.roofZ(p));
    EXPECT_EQ(mesh.vertices[k + n].head<2>(), p);
  }
}

TEST(MineMesh, LabelsAndNormalsAreWhereExpected) {
  const double seam = 2.0;
  const TriMesh mesh = buildMineMesh(roomWithHole(true), flatTerrain(seam));
  double floor_area = 0, roof_area = 0, rib_area = 0, clutter_area = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 nrm = normal(mesh, t);
    const double area = 0.5 * nrm.norm();
    const Vec3 unit = nrm.normalized();
    const Vec3 c = centroid(mesh, t);
    switch (mesh.labels[t]) {
      case SurfaceLabel::kFloor:
        EXPECT_LT(unit.z(), -0.999);
        EXPECT_NEAR(c.z(), 0.0, 1e-12);
        floor_area += area;
        break;
      case SurfaceLabel::kRoof:
        EXPECT_GT(unit.z(), 0.999);
        EXPECT_NEAR(c.z(), seam, 1e-12);
        roof_area += area;
        break;
      case SurfaceLabel::kRib: {
        EXPECT_NEAR(unit.z(), 0.0, 1e-12);
        EXPECT_FALSE(onHoleOutline(c.head<2>())) << c.transpose();
        // Outer ring walls face out of the room.
        EXPECT_LT(unit.head<2>().dot(Vec2(5.0, 4.0) - c.head<2>()), 0.0);
        rib_area += area;
        break;
      }
      case SurfaceLabel::kClutter: {
        EXPECT_NEAR(unit.z(), 0.0, 1e-12);
        EXPECT_TRUE(onHoleOutline(c.head<2>())) << c.transpose();
        // Hole walls face into the hole.
        EXPECT_GT(unit.head<2>().dot(Vec2(5.0, 4.0) - c.head<2>()), 0.0);
        clutter_area += area;
        break;
      }
    }
  }
  EXPECT_NEAR(floor_area, 76.0, 1e-9);
  EXPECT_NEAR(roof_area, 76.0, 1e-9);
  EXPECT_NEAR(rib_area, 36.0 * seam, 1e-9);
  EXPECT_NEAR(clutter_area, 8.0 * seam, 1e-9);

  // Without the clutter flag the hole's walls are ribs.
  const TriMesh plain = buildMineMesh(roomWithHole(false), flatTerrain(seam));
  for (SurfaceLabel label : plain.labels) EXPECT_NE(label, SurfaceLabel::kClutter);
  FreeSpace no_flags = roomWithHole(false);
  no_flags.hole_is_clutter.clear();
  EXPECT_EQ(buildMineMesh(no_flags, flatTerrain(seam)).labels, plain.labels);
}

TEST(MineMesh, SameInputGivesIdenticalMesh) {
  FreeSpace fs = roomWithHole(true);
  fs.holes.push_back({Vec2(1.0, 1.0), Vec2(1.6, 1.1), Vec2(1.3, 1.7)});
  fs.hole_is_clutter.push_back(false);
  const TriMesh a = buildMineMesh(fs, undulatingTerrain(), MeshSettings{0.3});
  const TriMesh b = buildMineMesh(fs, undulatingTerrain(), MeshSettings{0.3});
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t k = 0; k < a.vertices.size(); ++k) EXPECT_EQ(a.vertices[k], b.vertices[k]);
  for (std::size_t k = 0; k < a.triangles.size(); ++k) EXPECT_EQ(a.triangles[k], b.triangles[k]);
  EXPECT_EQ(a.labels, b.labels);
}

TEST(MineMesh, HoleOrientationDoesNotMatter) {
  FreeSpace cw = roomWithHole(false);
  std::reverse(cw.holes[0].begin(), cw.holes[0].end());
  const MeshReport r = checkMesh(buildMineMesh(cw, flatTerrain(2.0)), false);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward_oriented);
  EXPECT_NEAR(r.volume, 76.0 * 2.0, 1e-6);
}

TEST(MineMesh, HoleTouchingOuterRingAtAVertexStaysManifold) {
  FreeSpace fs;
  fs.outer = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 8), Vec2(0, 8), Vec2(0, 4)};
  fs.holes = {{Vec2(0, 4), Vec2(3, 3), Vec2(3, 5)}};  // area 3, pinches the room at (0, 4)
  const TriMesh mesh = buildMineMesh(fs, flatTerrain(2.0));
  const MeshReport r = checkMesh(mesh, false);
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward_oriented);
  EXPECT_NEAR(r.volume, (80.0 - 3.0) * 2.0, 1e-6);
  int at_pinch = 0;
  for (const Vec3& v : mesh.vertices) at_pinch += v.head<2>() == Vec2(0, 4) ? 1 : 0;
  EXPECT_EQ(at_pinch, 4);  // two sides, floor and roof
}

TEST(MeshCheck, DetectsOpenFlippedNonManifoldAndSelfIntersectingMeshes) {
  const TriMesh good = buildMineMesh(roomWithHole(false), flatTerrain(2.0));

  TriMesh open = good;
  open.triangles.pop_back();
  open.labels.pop_back();
  const MeshReport r_open = checkMesh(open, false);
  EXPECT_TRUE(r_open.polygon_mesh);
  EXPECT_FALSE(r_open.closed);
  EXPECT_FALSE(r_open.self_intersection_tested);

  TriMesh flipped = good;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  const MeshReport r_flipped = checkMesh(flipped, false);
  EXPECT_TRUE(r_flipped.closed);
  EXPECT_FALSE(r_flipped.outward_oriented);
  EXPECT_NEAR(r_flipped.volume, -76.0 * 2.0, 1e-6);

  TriMesh doubled = good;
  doubled.triangles.push_back(doubled.triangles.front());
  doubled.labels.push_back(doubled.labels.front());
  EXPECT_FALSE(checkMesh(doubled, false).polygon_mesh);

  // Push the roof vertex above an interior floor vertex through the floor.
  TriMesh pierced = good;
  const std::size_t n = pierced.vertices.size() / 2;
  std::size_t interior = n;
  for (std::size_t k = 0; k < n && interior == n; ++k) {
    if (pierced.vertices[k].head<2>() == Vec2(2.0, 2.0)) interior = k;
  }
  ASSERT_LT(interior, n);
  pierced.vertices[interior + n].z() = -1.0;
  const MeshReport r_pierced = checkMesh(pierced, true);
  EXPECT_TRUE(r_pierced.self_intersection_tested);
  EXPECT_TRUE(r_pierced.self_intersects);
  EXPECT_FALSE(checkMesh(good, true).self_intersects);

  TriMesh bad_index = good;
  bad_index.triangles[0][1] = static_cast<int>(good.vertices.size());
  EXPECT_THROW(checkMesh(bad_index, false), InputError);
}

void expectInputError(const FreeSpace& fs, const std::string& fragment,
                      const MeshSettings& settings = {}) {
  try {
    buildMineMesh(fs, flatTerrain(2.0), settings);
    ADD_FAILURE() << "no InputError, expected one mentioning '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MineMesh, DegenerateInputThrowsInputError) {
  FreeSpace two = roomWithHole(false);
  two.outer = {Vec2(0, 0), Vec2(10, 0)};
  expectInputError(two, "at least 3");

  FreeSpace two_hole = roomWithHole(false);
  two_hole.holes[0] = {Vec2(4, 3), Vec2(6, 3), Vec2(6, 3)};
  expectInputError(two_hole, "hole 0");

  FreeSpace crossing = roomWithHole(false);
  crossing.holes.push_back(rectangle(5, 4, 7, 6));
  crossing.hole_is_clutter.push_back(false);
  expectInputError(crossing, "crosses or overlaps");

  FreeSpace outside = roomWithHole(false);
  outside.holes.push_back(rectangle(20, 20, 21, 21));
  outside.hole_is_clutter.push_back(false);
  expectInputError(outside, "not inside the free space");

  FreeSpace nested = roomWithHole(false);
  nested.holes.push_back(rectangle(4.5, 3.5, 5.5, 4.5));
  nested.hole_is_clutter.push_back(false);
  expectInputError(nested, "not inside the free space");

  FreeSpace on_edge = roomWithHole(false);
  on_edge.holes.push_back({Vec2(0, 4), Vec2(2, 3), Vec2(2, 5)});  // vertex on the outer edge
  on_edge.hole_is_clutter.push_back(false);
  expectInputError(on_edge, "lies on");

  FreeSpace flat = roomWithHole(false);
  flat.outer = {Vec2(0, 0), Vec2(5, 0), Vec2(10, 0)};
  expectInputError(flat, "zero area");

  FreeSpace flags = roomWithHole(false);
  flags.hole_is_clutter = {false, true};
  expectInputError(flags, "hole_is_clutter");

  expectInputError(roomWithHole(false), "floor_resolution", MeshSettings{0.0});
  EXPECT_THROW(buildMineMesh(FreeSpace{}, flatTerrain(2.0)), InputError);
}

}  // namespace
}  // namespace mineloop::worldgen
