#pragma once
/// The top-down picture of a generated mine (DIR/map.png).
#include "common/raster.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::app {

/// Pillars, clutter, roof falls, the GVD, junctions with id and degree, bends, dead ends and
/// a scale bar. About 1600 px on the long side.
Image drawMap(const worldgen::Mine& mine, const std::string& title);

}  // namespace mineloop::app
