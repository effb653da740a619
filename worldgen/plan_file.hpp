#pragma once
/// Mine plans from mine-map files (GeoJSON, DXF, Shapefile, GeoPackage: anything GDAL/OGR
/// reads), in one of two forms (scenarios/README.md, "Plans from files"):
/// - pillars: closed outlines on a layer named `pillar...` inside one on `boundary...`;
/// - corridors: centre lines on a layer named `corridor...`, each with its width (a numeric
///   field `width`, else the last number in the layer's name, else the default), whose union
///   is the free space; the rest of the area is solid.
/// A feature's layer is its `Layer` field (DXF's layer, kept by conversions) when it has one,
/// else the OGR layer's name. The file is given as bytes: this library reads no files.
#include <string>
#include <vector>

#include "common/geometry.hpp"
#include "worldgen/plan.hpp"

namespace mineloop::worldgen {

struct PlanFileSettings {
  double metres_per_unit = 1.0;   ///< 0.3048 for a plan in feet
  double default_width = 0.0;     ///< [m] of a centre line with no width of its own; 0: none
};

/// The free space of a plan read from a file, in metres, moved to a local origin.
struct PlanOutline {
  std::string source;               ///< the file's name, as given
  std::string form;                 ///< "pillars" or "corridors"
  Polygon2 boundary;                ///< inside of the outer rib, counter-clockwise
  std::vector<Polygon2> pillars;    ///< counter-clockwise, by centroid (x, then y)
  Vec2 origin = Vec2::Zero();       ///< [m] the file's point that became (0, 0)
  std::size_t features = 0;         ///< features read
};

/// Reads `bytes` (the file `name`; its extension tells GDAL the format). Throws InputError
/// naming `name` and the feature (layer, index) for: nothing on the named layers, both
/// forms at once, open polylines where outlines are needed, self-intersections, a pillar
/// outside the boundary or over another, a zero or negative width, widths that look like
/// another unit, a corridor network in pieces (with the features of each piece).
PlanOutline readPlanOutline(const std::string& bytes, const std::string& name,
                            const PlanFileSettings& settings);

/// A plan from an outline: the boundary and pillars as obstacles (ids 1.. in the outline's
/// order), then finishPlan with `settings` (roughness, clutter, terrain) and `seed`. Its
/// `source` is the outline's: buildMine then looks for corridors whose two sides are one rib.
Plan planFromOutline(const PlanOutline& outline, const MineSettings& settings, std::uint64_t seed);

}  // namespace mineloop::worldgen
