#pragma once
/// The room-and-pillar plan: a boundary rib around the workings, a grid of pillars with
/// per-pillar variation, stress features, clutter, and the floor/roof height fields.
/// Geometry is in the mine frame: x along the entries, y across them, z up, metres.
#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry.hpp"
#include "worldgen/terrain.hpp"

namespace mineloop::worldgen {

/// Everything the generator needs; defaults are a small but realistic mine.
/// (The CLI declares each field once, with description and bounds, in apps/scenario.cpp.)
struct MineSettings {
  int rows = 2;                   ///< pillar rows (along y)
  int cols = 5;                   ///< pillar columns (along x)
  double pillar_width = 18.0;     ///< pillar size along x [m]
  double pillar_length = 24.0;    ///< pillar size along y [m]
  double entry_width = 6.0;       ///< corridor width, entries and cross-cuts [m]
  double seam_height = 2.0;       ///< mean floor-to-roof height [m]
  double crosscut_angle_deg = 90; ///< angle between entries and cross-cuts [deg]
  bool uniform = false;           ///< no random variation at all (every intersection alike)
  /// A plan read from a mine-map file instead of the grid (worldgen/plan_file.hpp): the grid
  /// keys, variation and stress are then not used.
  struct PlanFile {
    std::string file;             ///< path, relative to the scenario file; empty: the grid
    std::string units = "m";      ///< "m" or "ft"
    double corridor_width = 0.0;  ///< [m] of centre lines that give none; 0: each must
  } plan;

  struct Variation {
    double size_sigma = 0.04;         ///< relative std. dev. of pillar width and length
    double position_sigma = 0.3;      ///< std. dev. of pillar centre offset [m]
    double rotation_sigma_deg = 1.5;  ///< std. dev. of pillar rotation [deg]
  } variation;

  struct Roughness {
    double amplitude = 0.12;      ///< rib roughness, largest octave [m]
    double wavelength = 3.0;      ///< largest roughness feature [m]
    int octaves = 3;              ///< roughness scales
    double segment_length = 0.4;  ///< rib outline resolution [m]
    double corner_spall = 1.2;    ///< largest chamfer cut off a pillar corner [m]
  } roughness;

  SurfaceNoise floor{0.12, 14.0, 3};  ///< floor undulation
  SurfaceNoise roof{0.18, 9.0, 3};    ///< roof undulation (seam height varies)

  struct Clutter {
    double props_per_100m = 4.0;   ///< timber props along the ribs, per 100 m of rib
    double cribs_per_100m = 0.6;   ///< timber cribs against the ribs, per 100 m of rib
    double rubble_per_100m = 1.5;  ///< rubble piles on the floor, per 100 m of corridor
    double rib_offset = 0.3;       ///< gap between rib and prop/crib [m]
  } clutter;

  struct Stress {
    double missing_pillar = 0.0;  ///< probability a pillar is absent (a large room)
    double merged_pillars = 0.0;  ///< probability a pillar is merged with its +x neighbour
    double sliver_pillar = 0.0;   ///< probability a pillar is a thin sliver
    double sliver_width = 2.0;    ///< width of a sliver pillar [m]
    double roof_fall = 0.0;       ///< probability a corridor segment is blocked by a fall
    double fall_length = 4.0;     ///< extent of the fall along the corridor [m]
  } stress;

  double min_passage = 2.4;  ///< narrowest passage the vehicle needs (width + margin) [m]
};

/// Explicit stress features, for tests and for reproducing a layout. The generator draws
/// these from the scenario's probabilities; a test can set them directly.
struct CorridorSegment {
  /// The corridor piece beside pillar cell (row, col): kAlongY runs along y on the +x side of
  /// the cell (col = -1 is the piece on the boundary side of column 0), kAlongX along x on
  /// the +y side (row = -1 likewise).
  enum class Axis { kAlongX, kAlongY } axis = Axis::kAlongY;
  int row = 0;
  int col = 0;
};

struct StressLayout {
  std::vector<std::pair<int, int>> missing;  ///< (row, col)
  std::vector<std::pair<int, int>> merged;   ///< (row, col) merged with (row, col + 1)
  std::vector<std::pair<int, int>> slivers;  ///< (row, col)
  std::vector<CorridorSegment> falls;
};

enum class ObstacleKind : std::uint8_t { kBoundary, kPillar, kSliver, kMerged };
const char* toString(ObstacleKind kind);

/// One connected body of coal: the boundary rib, or a pillar (possibly several cells joined
/// by a merge or a roof fall). Obstacles are the sites of the generalized Voronoi diagram.
struct Obstacle {
  int id = 0;
  ObstacleKind kind = ObstacleKind::kPillar;
  /// Rib outline, counter-clockwise. For the boundary this is the inside of the outer rib
  /// (free space is inside it); for a pillar it is the pillar (coal is inside it).
  Polygon2 outline;
  std::vector<std::pair<int, int>> cells;  ///< grid cells (row, col) it was made from
  /// The solid each outline edge k -> k+1 came from: 0 the boundary, then one label per
  /// pillar (merged pillars share one), then one per roof fall. The GVD treats differently
  /// labelled edges as different obstacles, so a fall ends a corridor in a dead end
  /// without joining the pillars it touches into one body.
  std::vector<int> edge_labels;
};

enum class ClutterKind : std::uint8_t { kProp, kCrib, kRubble, kFallDebris };
const char* toString(ClutterKind kind);

/// Clutter: props and cribs are solid floor-to-roof bodies (holes in the free space, but not
/// topology); rubble and fall debris are mounds in the floor (see Terrain).
struct ClutterItem {
  ClutterKind kind = ClutterKind::kProp;
  Vec2 center;          ///< [m]
  Polygon2 footprint;   ///< counter-clockwise; empty for mounds
  double radius = 0.0;  ///< [m] footprint or mound radius
  double height = 0.0;  ///< [m] mound height (0 for props and cribs)
};

/// A roof fall: rubble filling a corridor segment from rib to rib.
struct RoofFall {
  CorridorSegment segment;
  Polygon2 footprint;          ///< the blocked part of the corridor
  std::vector<Vec2> faces;     ///< centre of each face of the fall towards open corridor
  std::vector<Vec2> face_dirs; ///< unit direction from each face into the open corridor
};

struct Plan {
  MineSettings settings;                 ///< as used (after `uniform` was applied)
  /// The plan file it was read from, and the file's point that is (0, 0) here [m]; empty
  /// for the generated grid (whose junctions are then named after its crossings).
  std::string source;
  Vec2 source_origin = Vec2::Zero();
  Obstacle boundary;                     ///< the outer rib
  std::vector<Obstacle> pillars;         ///< ids 1..n, boundary is id 0
  std::vector<ClutterItem> clutter;
  std::vector<RoofFall> falls;
  Terrain terrain;
  /// Nominal grid: pillar cell (row, col) nominal centre, for naming and stress placement.
  Vec2 cellCenter(int row, int col) const;
  /// Nominal grid crossing (row, col) in 0..rows, 0..cols: corridor intersection centres.
  Vec2 crossingCenter(int row, int col) const;
  Eigen::Matrix2d shear = Eigen::Matrix2d::Identity();  ///< grid frame -> mine frame
};

/// The free space as the mesh sees it: the outer rib and every solid hole (pillars, props,
/// cribs). Outer ring and holes are all counter-clockwise.
struct FreeSpace {
  Polygon2 outer;
  std::vector<Polygon2> holes;
  std::vector<bool> hole_is_clutter;
};
FreeSpace freeSpace(const Plan& plan);

/// Draws the stress layout from the settings' probabilities (stream "worldgen.stress").
StressLayout drawStressLayout(const MineSettings& settings, std::uint64_t seed);

/// Builds the plan. Throws InputError on impossible geometry (passages narrower than
/// `min_passage`, pillars overlapping each other or the boundary, a disconnected mine).
Plan generatePlan(const MineSettings& settings, const StressLayout& stress, std::uint64_t seed);

/// The steps every plan ends with, however its obstacles were made (generatePlan's grid, or
/// a plan file): `plan.boundary` and `plan.pillars` hold the free space's rings with their
/// edge labels. Checks the passages, roughens the ribs, places the clutter and builds the
/// terrain from `settings` and `seed`; throws InputError on impossible geometry.
void finishPlan(Plan& plan, const MineSettings& settings, std::uint64_t seed);

/// Settings with `uniform` applied: every random variation, roughness and clutter set to 0.
MineSettings applyUniform(MineSettings settings);

}  // namespace mineloop::worldgen
