// Truth topology and plan generation against what a room-and-pillar grid must give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "common/error.hpp"
#include "common/ply.hpp"
#include "worldgen/mine.hpp"
#include "worldgen/plan_ops.hpp"

namespace mineloop::worldgen {
namespace {

struct Counts {
  int degree3 = 0, degree4 = 0, other = 0;
};

Counts countJunctions(const Topology& t) {
  Counts c;
  for (const Junction& j : t.junctions) {
    if (j.degree == 3) {
      ++c.degree3;
    } else if (j.degree == 4) {
      ++c.degree4;
    } else {
      ++c.other;
    }
  }
  return c;
}

Mine generate(MineSettings s, std::uint64_t seed, const StressLayout& stress = {}) {
  return generateMine(s, stress, seed);
}

MineSettings grid(int rows, int cols, bool uniform) {
  MineSettings s;
  s.rows = rows;
  s.cols = cols;
  s.pillar_width = 14.0;
  s.pillar_length = 18.0;
  s.entry_width = 6.0;
  s.uniform = uniform;
  return s;
}

/// r x c pillars: (r-1)(c-1) degree-4 and 2(r-1)+2(c-1) degree-3 junctions, 4 corner bends,
/// r*c independent cycles.
void expectGridTopology(const Topology& t, int r, int c) {
  const Counts n = countJunctions(t);
  EXPECT_EQ(n.degree4, (r - 1) * (c - 1)) << r << "x" << c;
  EXPECT_EQ(n.degree3, 2 * (r - 1) + 2 * (c - 1)) << r << "x" << c;
  EXPECT_EQ(n.other, 0) << r << "x" << c;
  EXPECT_EQ(t.bends.size(), 4u) << r << "x" << c;
  EXPECT_EQ(t.cycles, r * c) << r << "x" << c;
  EXPECT_TRUE(t.dead_ends.empty());
}

class GridTopology : public ::testing::TestWithParam<std::tuple<int, int, bool>> {};

TEST_P(GridTopology, JunctionCountsBendsAndCycles) {
  const auto [r, c, uniform] = GetParam();
  const Mine mine = generate(grid(r, c, uniform), 11);
  expectGridTopology(mine.topology, r, c);
}

INSTANTIATE_TEST_SUITE_P(Grids, GridTopology,
                         ::testing::Combine(::testing::Values(1, 2, 3), ::testing::Values(1, 2, 5),
                                            ::testing::Bool()));

TEST(Topology, CountsHoldWithStrongVariationRotationAndSkewedCrosscuts) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    MineSettings s = grid(3, 4, false);
    s.variation.size_sigma = 0.06;
    s.variation.position_sigma = 0.5;
    s.variation.rotation_sigma_deg = 3.0;
    s.crosscut_angle_deg = 72.0;
    const Mine mine = generate(s, seed);
    expectGridTopology(mine.topology, 3, 4);
  }
}

TEST(Topology, UniformJunctionsSitAtTheCrossingsWithAnalyticRadii) {
  // An X between four square corners: radius e / sqrt(2). A T on the rib: the circle through
  // two pillar corners tangent to the rib has radius 5e/8.
  const MineSettings s = grid(2, 3, true);
  const Mine mine = generate(s, 5);
  const double e = s.entry_width;
  ASSERT_EQ(mine.topology.junctions.size(), 2u + 6u);
  for (const Junction& j : mine.topology.junctions) {
    if (j.degree == 4) {
      EXPECT_NEAR(j.radius, e / std::sqrt(2.0), 1e-6);
    } else {
      EXPECT_NEAR(j.radius, 5.0 * e / 8.0, 1e-6);
    }
    // Nearest nominal crossing, and the junction is on the corridor centre line there.
    double best = 1e9;
    for (int i = 0; i <= s.rows; ++i) {
      for (int k = 0; k <= s.cols; ++k) {
        best = std::min(best, (mine.plan.crossingCenter(i, k) - j.position).norm());
      }
    }
    EXPECT_LT(best, j.degree == 4 ? 1e-6 : 3.0 * e / 8.0 + 1e-6);
  }
}

TEST(Topology, JunctionVerticesAreEquidistantFromThreeDifferentObstacles) {
  // Brute-force oracle: every GVD vertex of a junction has its three nearest distinct
  // obstacles at the same distance; the junction's radius is the clearance at its centre.
  const Mine mine = generate(grid(3, 3, false), 21);
  const std::vector<GvdObstacle> obstacles = gvdObstacles(mine.plan);
  int split = 0;
  for (const Junction& j : mine.topology.junctions) {
    ASSERT_FALSE(j.vertices.empty());
    split += j.vertices.size() > 1;
    for (const Vec2& v : j.vertices) {
      std::vector<double> d;
      for (const GvdObstacle& o : obstacles) d.push_back(distanceToOutline(v, o.outline));
      std::sort(d.begin(), d.end());
      EXPECT_NEAR(d[1], d[0], 1e-6) << "junction " << j.id;
      EXPECT_NEAR(d[2], d[0], 1e-6) << "junction " << j.id;
    }
    std::vector<double> c;
    for (const GvdObstacle& o : obstacles) c.push_back(distanceToOutline(j.position, o.outline));
    EXPECT_NEAR(*std::min_element(c.begin(), c.end()), j.radius, 1e-9);
    for (double h : j.headings) EXPECT_TRUE(std::isfinite(h));
  }
  EXPECT_GT(split, 0) << "with variation on, some cross-cuts split into two GVD vertices";
}

TEST(Topology, HeadingsPointAlongTheCorridors) {
  const Mine mine = generate(grid(2, 2, true), 3);
  for (const Junction& j : mine.topology.junctions) {
    ASSERT_EQ(static_cast<int>(j.headings.size()), j.degree);
    for (double h : j.headings) {
      // Axis-aligned corridors: every heading is a multiple of 90 degrees.
      const double q = h / (std::numbers::pi / 2.0);
      EXPECT_NEAR(q, std::round(q), 0.02) << "junction " << j.id << " heading " << h;
    }
  }
}

TEST(Topology, InteriorRoofFallTurnsTwoCrossCutsIntoTeesAndLeavesTwoDeadEnds) {
  StressLayout stress;
  stress.falls.push_back({CorridorSegment::Axis::kAlongY, 1, 0});  // between two interior Xs
  MineSettings s = grid(3, 3, false);
  s.stress.roof_fall = 0.0;
  const Mine mine = generate(s, 4, stress);
  const Counts n = countJunctions(mine.topology);
  EXPECT_EQ(n.degree4, 4 - 2);
  EXPECT_EQ(n.degree3, 8 + 2);
  EXPECT_EQ(mine.topology.cycles, 9 - 1);
  ASSERT_EQ(mine.topology.dead_ends.size(), 2u);
  for (const DeadEnd& d : mine.topology.dead_ends) {
    ASSERT_GE(d.junction, 0);
    const Junction& j = mine.topology.junctions[d.junction];
    EXPECT_EQ(j.degree, 3);
    // The stub runs from the junction to the fall face: about half a pillar length.
    const double straight = (j.position - d.position).norm();
    EXPECT_NEAR(d.stub_length, straight, 1.5);
    EXPECT_GT(straight, 0.5 * (s.pillar_length - s.stress.fall_length) - 2.0);
    EXPECT_LT(straight, 0.5 * (s.pillar_length - s.stress.fall_length) + s.entry_width);
    // The dead end sits on the corridor's centre line, half an entry from both ribs.
    EXPECT_NEAR(clearanceAt(gvdObstacles(mine.plan), d.position), 0.5 * s.entry_width, 0.6);
    // A robot in the junction still sees four ways out: the stub leaves its clearance disk.
    EXPECT_GT(d.stub_length, j.radius);
    EXPECT_EQ(openings(mine.topology, j), 4);
  }
  for (const Junction& j : mine.topology.junctions) {  // the others: their corridors
    const bool stub = std::any_of(mine.topology.dead_ends.begin(), mine.topology.dead_ends.end(),
                                  [&](const DeadEnd& d) { return d.junction == j.id; });
    if (!stub) {
      EXPECT_EQ(openings(mine.topology, j), j.degree) << "junction " << j.id;
    }
  }
  EXPECT_EQ(mine.plan.pillars.size(), 8u);  // two pillars and the rubble are one body
}

TEST(Topology, FarAwayRoofFallsDoNotRemoveJunctions) {
  // A fall joins a pillar to the rib; junctions elsewhere around that pillar stay.
  StressLayout stress;
  stress.falls.push_back({CorridorSegment::Axis::kAlongX, -1, 1});  // below pillar (0,1)
  const Mine mine = generate(grid(3, 3, false), 6, stress);
  const Counts n = countJunctions(mine.topology);
  // The bottom-rib Ts on either side of the blocked piece become corridors with a stub.
  EXPECT_EQ(n.degree4, 4);
  EXPECT_EQ(n.degree3, 8 - 2);
  EXPECT_EQ(mine.topology.cycles, 9 - 1);
  EXPECT_EQ(mine.topology.dead_ends.size(), 2u);
}

TEST(Topology, UniformAndVariedSkewedGridsKeepTheirTopology) {
  // Near-degenerate Voronoi vertices (corners in line with a slanted rib) are recomputed in
  // closed form; no edge may be lost.
  for (double angle : {60.0, 70.0, 80.0, 100.0, 110.0, 120.0}) {
    for (bool uniform : {true, false}) {
      MineSettings s = grid(2, 3, uniform);
      s.crosscut_angle_deg = angle;
      const Mine mine = generate(s, 12);
      SCOPED_TRACE(::testing::Message() << "angle " << angle << " uniform " << uniform);
      expectGridTopology(mine.topology, 2, 3);
    }
  }
}

TEST(Topology, RoofFallBesideTheBoundaryJoinsAPillarToTheRib) {
  StressLayout stress;
  stress.falls.push_back({CorridorSegment::Axis::kAlongY, 0, -1});
  const Mine mine = generate(grid(3, 3, true), 4, stress);
  const Counts n = countJunctions(mine.topology);
  // The rib T at crossing (1,0) and the T at (0,1) see only two distinct obstacles now.
  EXPECT_EQ(n.degree4, 4);
  EXPECT_EQ(n.degree3, 8 - 2);
  EXPECT_EQ(mine.topology.cycles, 9 - 1);
  EXPECT_EQ(mine.plan.boundary.cells.size(), 1u);
}

TEST(Topology, MissingPillarMakesARoomAndRemovesACycle) {
  StressLayout stress;
  stress.missing.emplace_back(1, 1);
  const Mine mine = generate(grid(3, 3, false), 9, stress);
  EXPECT_EQ(mine.topology.cycles, 9 - 1);
  EXPECT_EQ(mine.plan.pillars.size(), 8u);
  int degree_sum = 0;
  for (const Junction& j : mine.topology.junctions) degree_sum += j.degree;
  int ends = 0;
  for (const Corridor& c : mine.topology.corridors) ends += (c.from >= 0) + (c.to >= 0);
  EXPECT_EQ(degree_sum, ends);  // every corridor end is counted in exactly one degree
}

TEST(Topology, MergedPillarsAreOneObstacle) {
  StressLayout stress;
  stress.merged.emplace_back(0, 0);
  const Mine mine = generate(grid(2, 3, false), 9, stress);
  EXPECT_EQ(mine.plan.pillars.size(), 5u);
  EXPECT_EQ(mine.plan.pillars.front().kind, ObstacleKind::kMerged);
  EXPECT_EQ(mine.topology.cycles, 5);
  // The cross-cut between the merged pair is gone: its two junctions become rib bends or Ts.
  const Counts n = countJunctions(mine.topology);
  EXPECT_EQ(n.degree4, 2 - 1);
  EXPECT_EQ(n.degree3, 6 - 1 + 1);
}

TEST(Plan, EveryDrawnPillarIsInThePlanEvenWhenItMissesItsCellCentre) {
  StressLayout stress;
  for (int j = 0; j < 3; ++j) stress.slivers.emplace_back(0, j);
  MineSettings s = grid(2, 3, false);
  s.stress.sliver_width = 1.0;
  s.roughness.amplitude = 0.05;
  s.variation.position_sigma = 0.8;
  const Mine mine = generate(s, 4, stress);
  EXPECT_EQ(mine.plan.pillars.size(), 6u);
  EXPECT_TRUE(mine.plan.boundary.cells.empty());
  EXPECT_EQ(mine.topology.cycles, 6);
}

TEST(Topology, SliverPillarIsThinAndStillAnObstacle) {
  StressLayout stress;
  stress.slivers.emplace_back(0, 1);
  MineSettings s = grid(1, 3, false);
  s.stress.sliver_width = 2.0;
  const Mine mine = generate(s, 2, stress);
  ASSERT_EQ(mine.plan.pillars.size(), 3u);
  EXPECT_EQ(mine.plan.pillars[1].kind, ObstacleKind::kSliver);
  EXPECT_LT(signedArea(mine.plan.pillars[1].outline), 2.5 * 18.0);
  EXPECT_EQ(mine.topology.cycles, 3);
}

TEST(Plan, NoPillarOverlapsAnotherOrTheBoundary) {
  MineSettings s = grid(4, 5, false);
  s.variation.position_sigma = 0.6;
  s.variation.rotation_sigma_deg = 3.0;
  const Mine mine = generate(s, 17);
  const auto& pillars = mine.plan.pillars;
  for (std::size_t a = 0; a < pillars.size(); ++a) {
    for (const Vec2& p : pillars[a].outline) EXPECT_TRUE(contains(mine.plan.boundary.outline, p));
    for (std::size_t b = a + 1; b < pillars.size(); ++b) {
      EXPECT_FALSE(interiorsOverlap(pillars[a].outline, pillars[b].outline)) << a << " " << b;
    }
  }
  for (const ClutterItem& c : mine.plan.clutter) {
    if (c.footprint.empty()) continue;
    for (const Obstacle& o : pillars) EXPECT_FALSE(interiorsOverlap(c.footprint, o.outline));
  }
}

TEST(Plan, UniformMeansNoVariationAnywhere) {
  const Mine a = generate(grid(2, 3, true), 1), b = generate(grid(2, 3, true), 99);
  ASSERT_EQ(a.plan.pillars.size(), b.plan.pillars.size());
  for (std::size_t k = 0; k < a.plan.pillars.size(); ++k) {
    EXPECT_EQ(a.plan.pillars[k].outline, b.plan.pillars[k].outline);
    EXPECT_EQ(a.plan.pillars[k].outline.size(), 4u);  // no spalling, no roughness
  }
  EXPECT_TRUE(a.plan.clutter.empty());
  EXPECT_EQ(a.plan.terrain.floorZ(Vec2(10, 10)), 0.0);
}

TEST(Plan, RealismIsPresentWhenOn) {
  const Mine mine = generate(grid(2, 3, false), 1);
  std::map<ClutterKind, int> kinds;
  for (const ClutterItem& c : mine.plan.clutter) kinds[c.kind]++;
  EXPECT_GT(kinds[ClutterKind::kProp], 0);
  EXPECT_GT(kinds[ClutterKind::kRubble], 0);
  EXPECT_GT(mine.plan.pillars.front().outline.size(), 50u);  // roughened rib
  // Floor and roof heights vary along a corridor.
  double zmin = 1e9, zmax = -1e9;
  for (double x = 0; x < 60; x += 0.5) {
    const double h = mine.plan.terrain.roofZ(Vec2(x, 3)) - mine.plan.terrain.floorZ(Vec2(x, 3));
    zmin = std::min(zmin, h);
    zmax = std::max(zmax, h);
  }
  EXPECT_GT(zmax - zmin, 0.1);
}

TEST(Mesh, GeneratedMineIsClosedManifoldOrientedAndNotSelfIntersecting) {
  MineSettings s = grid(2, 2, false);
  s.stress.roof_fall = 0.0;
  StressLayout stress;
  stress.falls.push_back({CorridorSegment::Axis::kAlongX, 0, 0});
  GenerateOptions options;
  options.check_self_intersections = true;
  const Mine mine = generateMine(s, stress, 8, options);
  const MeshReport& r = mine.mesh_report;
  EXPECT_TRUE(r.polygon_mesh);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward_oriented);
  EXPECT_TRUE(r.self_intersection_tested);
  EXPECT_FALSE(r.self_intersects);
  // Volume is the integral of the seam height over the free area (within the mesh's
  // piecewise-linear approximation).
  EXPECT_GT(r.volume, 0.0);
}

TEST(Determinism, SameSeedSameBytesDifferentSeedDifferentMine) {
  const MineSettings s = grid(2, 3, false);
  const Mine a = generateMine(s, 42), b = generateMine(s, 42), c = generateMine(s, 43);
  EXPECT_EQ(encodePly(a.mesh), encodePly(b.mesh));
  EXPECT_NE(encodePly(a.mesh), encodePly(c.mesh));
  ASSERT_EQ(a.topology.junctions.size(), b.topology.junctions.size());
  for (std::size_t k = 0; k < a.topology.junctions.size(); ++k) {
    EXPECT_EQ(a.topology.junctions[k].position, b.topology.junctions[k].position);
  }
}

TEST(Determinism, UniformGridTopologyDoesNotDependOnTheHeapLayout) {
  // Every crossing of a uniform grid is degenerate (four co-circular pillar corners), and the
  // segment Delaunay graph CGAL builds for it depends on where its cells land in memory. The
  // topology must not: same junctions, corridors (ids, ends, points) and headings, whatever
  // was allocated before.
  const MineSettings s = grid(2, 5, true);
  const Topology reference = generateMine(s, 7).topology;
  for (std::size_t pad = 8; pad <= 256; pad += 8) {
    const std::vector<char> padding(pad, 1);
    const Topology t = generateMine(s, 7).topology;
    ASSERT_EQ(t.corridors.size(), reference.corridors.size());
    for (std::size_t c = 0; c < t.corridors.size(); ++c) {
      EXPECT_EQ(t.corridors[c].from, reference.corridors[c].from) << "pad " << pad;
      EXPECT_EQ(t.corridors[c].to, reference.corridors[c].to) << "pad " << pad;
      EXPECT_EQ(t.corridors[c].polyline, reference.corridors[c].polyline) << "pad " << pad;
    }
    ASSERT_EQ(t.junctions.size(), reference.junctions.size());
    for (std::size_t j = 0; j < t.junctions.size(); ++j) {
      EXPECT_EQ(t.junctions[j].position, reference.junctions[j].position) << "pad " << pad;
      EXPECT_EQ(t.junctions[j].corridors, reference.junctions[j].corridors) << "pad " << pad;
      EXPECT_EQ(t.junctions[j].headings, reference.junctions[j].headings) << "pad " << pad;
    }
  }
}

TEST(Determinism, StressLayoutDrawIsSeededAndKeepsTheMineConnected) {
  MineSettings s = grid(4, 4, false);
  s.stress.roof_fall = 0.4;
  s.stress.missing_pillar = 0.1;
  s.stress.merged_pillars = 0.1;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const StressLayout a = drawStressLayout(s, seed), b = drawStressLayout(s, seed);
    EXPECT_EQ(a.falls.size(), b.falls.size());
    EXPECT_EQ(a.missing, b.missing);
    const Mine mine = generateMine(s, a, seed);  // would throw if disconnected
    // Each fall leaves a dead end in front of at least one face (two, unless the stub on
    // one side leads nowhere else), and every dead end stands in front of a fall.
    EXPECT_GE(mine.topology.dead_ends.size(), mine.plan.falls.size());
    EXPECT_LE(mine.topology.dead_ends.size(), 2 * mine.plan.falls.size());
    for (const DeadEnd& d : mine.topology.dead_ends) {
      double nearest = 1e9;
      for (const RoofFall& f : mine.plan.falls) {
        for (const Vec2& face : f.faces) nearest = std::min(nearest, (face - d.position).norm());
      }
      EXPECT_LT(nearest, s.entry_width) << "dead end " << d.id << " seed " << seed;
    }
  }
}

TEST(BadInput, ImpossibleGeometryIsRefusedWithTheKeyNamed) {
  MineSettings narrow = grid(2, 2, false);
  narrow.entry_width = 2.0;
  try {
    generatePlan(narrow, {}, 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mine.entry_width"), std::string::npos) << e.what();
  }
  MineSettings wild = grid(2, 2, false);
  wild.variation.position_sigma = 2.0;
  wild.entry_width = 3.0;
  EXPECT_THROW(generatePlan(wild, {}, 1), InputError);
  // Every corridor out of a corner cut: not connected.
  StressLayout cut;
  cut.falls = {{CorridorSegment::Axis::kAlongY, 0, -1},
               {CorridorSegment::Axis::kAlongX, -1, 0},
               {CorridorSegment::Axis::kAlongY, 0, 0},
               {CorridorSegment::Axis::kAlongX, 0, 0}};
  try {
    generatePlan(grid(2, 2, true), cut, 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not connected"), std::string::npos) << e.what();
  }
  MineSettings sliver = grid(2, 2, false);
  sliver.stress.sliver_pillar = 0.5;
  sliver.stress.sliver_width = 20.0;
  EXPECT_THROW(generatePlan(sliver, {}, 1), InputError);
}

}  // namespace
}  // namespace mineloop::worldgen
