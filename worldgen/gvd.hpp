#pragma once
/// Truth topology of a plan: the generalized Voronoi diagram (GVD) of its obstacles, in the
/// robotics sense (Choset): points equidistant from two or more *different* obstacles
/// (DESIGN.md, "Notes on the GVD"; the paper, Sec. 2.4). Built from CGAL's segment Delaunay
/// graph of every rib segment, keeping only the Voronoi edges whose two sites belong to
/// different obstacles. GVD vertices whose clearance disks overlap form one junction.
#include <vector>

#include "common/geometry.hpp"

namespace mineloop::worldgen {

/// An obstacle for the GVD: a closed rib outline and the body it belongs to.
struct GvdObstacle {
  int id = 0;
  Polygon2 outline;
  /// Optional: the solid each edge (outline[k] -> outline[k+1]) came from. Edges with
  /// different labels are different obstacles for the GVD even within one connected body
  /// (a roof fall against the pillars it blocks); empty means every edge is `id`.
  std::vector<int> edge_labels;
  bool encloses = false;  ///< free space is inside this outline (the boundary rib)
};

struct GvdSettings {
  double bend_angle_deg = 30.0;  ///< a corridor turning more than this is a bend [deg]
  double bend_window = 3.0;      ///< arclength over which the turn is measured [m]
  /// Junction ids follow the nearest of these points (e.g. the nominal grid crossings in
  /// row-major order), then x, then y; empty means by x, then y.
  std::vector<Vec2> naming_anchors;
  /// Also keep the Voronoi edges between two parts of one rib that lie farther apart along
  /// the rib than this many times their distance across the free space (0: never). A
  /// corridor whose two sides are one continuous rib (a dead-end stub off the outer rib, a
  /// room inside it) then has its GVD; a corner, where the ratio is about 1, has none.
  /// Plans read from files use it; the generated grid does not need it (its dead ends are
  /// roof falls, solids of their own).
  double same_rib_ratio = 0.0;
};

/// A corridor intersection: a cluster of GVD meet points.
struct Junction {
  int id = 0;
  Vec2 position;                  ///< mean of the cluster's meet points [m]
  double radius = 0.0;            ///< Voronoi radius: clearance at `position` [m]
  int degree = 0;                 ///< corridors leaving the cluster
  int meet_points = 0;            ///< GVD vertices merged into this junction
  std::vector<Vec2> vertices;     ///< those GVD vertices (each equidistant from 3 obstacles) [m]
  std::vector<double> headings;   ///< direction of each incident corridor [rad], ascending
  std::vector<int> corridors;     ///< corridor ids, in the order of `headings`
};

/// A GVD chain between two junctions (or around a loop with none).
struct Corridor {
  int id = 0;
  int from = -1, to = -1;       ///< junction ids; -1 for a loop without junctions
  std::vector<Vec2> polyline;   ///< GVD points from `from` to `to` [m]
  double length = 0.0;          ///< [m]
  double min_clearance = 0.0;   ///< narrowest point [m]
};

/// A corner bend: a corridor turning sharply with no junction (boundary + one pillar).
struct Bend {
  Vec2 position;       ///< [m]
  double turn = 0.0;   ///< turning angle [rad]
  int corridor = -1;
};

/// A dead end: where a GVD chain ends without a junction, in front of a blockage (roof fall).
struct DeadEnd {
  int id = 0;
  Vec2 position;             ///< the chain's last GVD vertex [m]
  Vec2 direction;            ///< unit vector out of the stub, back along the chain
  int junction = -1;         ///< junction at the open end of the stub
  double stub_length = 0.0;  ///< along the GVD from the junction [m]
};

/// The GVD as drawn: every kept Voronoi edge as a segment.
struct GvdSegment {
  Vec2 a, b;
};

struct Topology {
  std::vector<Junction> junctions;
  std::vector<Corridor> corridors;
  std::vector<Bend> bends;
  std::vector<DeadEnd> dead_ends;
  std::vector<GvdSegment> gvd;
  int cycles = 0;            ///< independent cycles of the GVD graph (first Betti number)
  int gvd_vertices = 0;      ///< Voronoi vertices on the GVD
  int meet_points = 0;       ///< GVD vertices of degree >= 3
};

/// Builds the GVD and the corridor graph. Obstacles must be disjoint simple polygons.
Topology computeTopology(const std::vector<GvdObstacle>& obstacles,
                         const GvdSettings& settings = {});

/// The openings of a junction as a robot standing in it sees them: its corridors, and each
/// dead-end stub whose GVD runs out of the junction's clearance disk (stub_length > radius).
/// A dead-end entry is a way out the robot can drive into, and DARPA's SubT graphs count it
/// as a branch of its junction; only a recess shorter than the junction's radius is none. The
/// corridor graph keeps `Junction::degree` (corridors only): a stub leads to no junction.
int openings(const Topology& topology, const Junction& junction);

/// Clearance (distance to the nearest rib) at each query point [m], by brute force over the
/// obstacle outlines with a bounding-box cull. Used for radii and tests.
double clearanceAt(const std::vector<GvdObstacle>& obstacles, const Vec2& p);

}  // namespace mineloop::worldgen
