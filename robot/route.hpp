#pragma once
/// The survey route: a tour over the truth corridor graph that arrives at every junction once
/// from each of its corridors (the paper, Sec. 4.1: each intersection observed once from every
/// corridor). The route is the operator's plan; nothing downstream of the vehicle reads it.
#include <optional>
#include <set>
#include <vector>

#include "common/geometry.hpp"
#include "worldgen/gvd.hpp"

namespace mineloop::robot {

/// One corridor driven from one junction to the next, ending with an arrival.
struct Leg {
  int corridor = -1;
  int from_junction = -1;
  int to_junction = -1;        ///< the junction this leg arrives at
  std::vector<Vec2> path;      ///< centre line from junction to junction [m]
  bool u_turn_before = false;  ///< the leg leaves through the corridor it arrived by
};

struct Route {
  std::vector<Leg> legs;  ///< in driving order; a closed tour
  int u_turns = 0;        ///< legs that start with a U-turn (0 when avoidable)
  double length = 0.0;    ///< [m]
};

/// Every corridor driven once in each direction, as one closed tour without U-turns where
/// the graph allows it. Corridors without junctions at both ends (dead-end stubs, loops with
/// no junction) are not on the route. Throws InputError if the graph is empty or disconnected.
Route planRoute(const worldgen::Topology& topology);

/// The leg that drives corridor C from its `from` junction to its `to` (backwards: the other
/// way): the junction's position, C's centre line without its points within 1 m of either
/// junction, the other junction's position.
Leg legAlong(const worldgen::Topology& topology, const worldgen::Corridor& C, bool backwards);

/// The shortest drive over the corridors between two junctions, leaving out the corridors
/// `closed` (ids), as legs in driving order (none when from == to); std::nullopt when no such
/// drive exists. For going round a corridor the vehicle could not drive.
std::optional<std::vector<Leg>> detour(const worldgen::Topology& topology, int from, int to,
                                       const std::set<int>& closed);

/// A disk the vehicle must not touch (a crib or prop the plan knows of).
struct Keepout {
  Vec2 centre;
  double radius = 0.0;  ///< [m]
};

/// The path resampled every `spacing` metres, with the interior points that come closer than
/// `clearance` to a keep-out disk pushed radially out to that distance: the operator's plan
/// goes round the cribs and props that stand on a corridor's centre line (the generator keeps
/// a passage beside each). The ends stay where they are.
std::vector<Vec2> keepClear(const std::vector<Vec2>& path, const std::vector<Keepout>& keepouts,
                            double clearance, double spacing = 0.25);

}  // namespace mineloop::robot
