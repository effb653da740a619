#pragma once
/// The top-down picture of a generated mine (DIR/map.png).
#include "common/raster.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::app {

/// A picture of the plan and the mapping from the mine frame to its pixels.
struct MapCanvas {
  Image image{1, 1, Rgb{0, 0, 0}};
  Vec2 origin = Vec2::Zero();  ///< mine-frame point at the bottom-left corner [m]
  double scale = 1.0;          ///< [px/m]
  Vec2 toPixel(const Vec2& p) const {
    return Vec2((p.x() - origin.x()) * scale, image.height() - (p.y() - origin.y()) * scale);
  }
};

/// Pillars, clutter, roof falls, the GVD, junctions with id and degree, bends, dead ends and
/// a scale bar. About 1600 px on the long side.
MapCanvas drawMap(const worldgen::Mine& mine, const std::string& title);

}  // namespace mineloop::app
