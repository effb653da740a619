#pragma once
/// PLY encoding of the mine mesh: binary little-endian PLY 1.0 with a per-face label.
#include <string>
#include <string_view>

#include "common/geometry.hpp"

namespace mineloop {

/// Encodes `mesh` as binary_little_endian PLY 1.0:
///   element vertex N: property float x, y, z [m]
///   element face M:   property list uchar int vertex_indices (always 3), property uchar label
/// The bytes depend only on the mesh (no timestamps, no comments), whatever the host byte
/// order. Vertex coordinates are rounded to float. Throws InputError when the mesh has not one
/// label per triangle.
std::string encodePly(const TriMesh& mesh);

/// Decodes the layout written by encodePly; the vertex properties x, y, z may also be double
/// (`float32`/`float64`/`uchar`-style aliases are accepted, and so are comment lines). Throws
/// InputError naming the problem for a bad header, a truncated or oversized body, a face that
/// is not a triangle, a vertex index out of range, an unknown label, or a non-finite
/// coordinate.
TriMesh decodePly(std::string_view bytes);

}  // namespace mineloop
