#pragma once
/// The mine mesh: the closed boundary of the open workings (floor, roof and rib walls) built
/// from the free space of the plan and the floor/roof height fields.
#include "common/geometry.hpp"
#include "worldgen/plan.hpp"
#include "worldgen/terrain.hpp"

namespace mineloop::worldgen {

/// Settings of the mine mesh.
struct MeshSettings {
  /// Spacing of the interior Steiner points carrying the height fields [m].
  double floor_resolution = 1.0;
};

/// Builds the closed, 2-manifold triangle mesh bounding the void of the workings.
///
/// The plan is triangulated with a constrained Delaunay triangulation of the outer ring and
/// every hole, refined by interior Steiner points on a square grid of spacing
/// `floor_resolution` (world-aligned: points at integer multiples of the spacing, kept only
/// when at least 0.25 * `floor_resolution` away from every ring). Each plan triangle becomes
/// a floor triangle at `terrain.floorZ` (label kFloor, normal down) and a roof triangle at
/// `terrain.roofZ` (label kRoof, normal up); each ring edge becomes a vertical wall quad of
/// two triangles (label kRib, or kClutter for a hole flagged in `hole_is_clutter`) whose
/// normal points into the rock. Every triangle is oriented outward from the void.
///
/// Rings may be given in either orientation; consecutive duplicate vertices (including a
/// repeated first vertex at the end) are dropped. Rings may touch each other at shared
/// vertices: such pinch points get one mesh vertex per side so the mesh stays 2-manifold.
/// Output order is deterministic: floor vertices, then the roof vertices in the same order
/// (roof vertex k + n lies above floor vertex k); floor triangles, roof triangles, walls.
///
/// Throws InputError when a ring has fewer than 3 distinct vertices, zero area or non-finite
/// coordinates; when rings cross, overlap or a vertex lies on another ring's edge; when a hole
/// is not inside the free space (outside the outer ring or nested in another hole); when
/// `hole_is_clutter` is neither empty nor one flag per hole; when `floor_resolution` is not
/// positive; or when the domain is empty.
TriMesh buildMineMesh(const FreeSpace& free_space, const Terrain& terrain,
                      const MeshSettings& settings = {});

}  // namespace mineloop::worldgen
