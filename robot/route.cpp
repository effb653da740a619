#include "robot/route.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "common/error.hpp"

namespace mineloop::robot {
namespace {

double headingOf(const Vec2& d) {
  return std::atan2(d.y(), d.x());
}

double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * M_PI));
}

/// The cycles of a permutation; cycle[a] = index of the cycle arc a is in.
std::vector<int> cycles(const std::vector<int>& succ, int& count) {
  std::vector<int> cycle(succ.size(), -1);
  count = 0;
  for (std::size_t a = 0; a < succ.size(); ++a) {
    if (succ[a] < 0 || cycle[a] >= 0) continue;
    for (int x = static_cast<int>(a); cycle[x] < 0; x = succ[x]) cycle[x] = count;
    ++count;
  }
  return cycle;
}

}  // namespace

Leg legAlong(const worldgen::Topology& topo, const worldgen::Corridor& C, bool backwards) {
  Leg leg;
  leg.corridor = C.id;
  leg.from_junction = backwards ? C.to : C.from;
  leg.to_junction = backwards ? C.from : C.to;
  std::vector<Vec2> line = C.polyline;
  if (backwards) std::reverse(line.begin(), line.end());
  // The centre line from junction to junction, without its GVD points within 1 m of either.
  const Vec2 start = topo.junctions[leg.from_junction].position;
  const Vec2 end = topo.junctions[leg.to_junction].position;
  leg.path.push_back(start);
  for (const Vec2& p : line) {
    if ((p - start).norm() > 1.0 && (p - end).norm() > 1.0 &&
        (p - leg.path.back()).norm() > 0.05) {
      leg.path.push_back(p);
    }
  }
  leg.path.push_back(end);
  return leg;
}

Route planRoute(const worldgen::Topology& topo) {
  // Arcs: 2c drives corridor c from `from` to `to`, 2c + 1 back. Each junction's incident
  // corridor ends ("slots") are sorted by heading, as Junction::headings lists them.
  const int nc = static_cast<int>(topo.corridors.size());
  const int nj = static_cast<int>(topo.junctions.size());
  auto routable = [&](const worldgen::Corridor& c) {
    return c.from >= 0 && c.to >= 0 && c.from < nj && c.to < nj && c.polyline.size() >= 2;
  };
  // slot_of_end[2c] = slot of corridor c's `from` end at its junction; [2c + 1] the `to` end.
  std::vector<int> slot_of_end(2 * nc, -1);
  std::vector<std::vector<int>> slot_end(nj);  // slot -> corridor end (2c or 2c + 1)
  for (int j = 0; j < nj; ++j) {
    const worldgen::Junction& J = topo.junctions[j];
    slot_end[j].assign(J.corridors.size(), -1);
    for (std::size_t k = 0; k < J.corridors.size(); ++k) {
      const int c = J.corridors[k];
      if (c < 0 || c >= nc || !routable(topo.corridors[c])) continue;
      const worldgen::Corridor& C = topo.corridors[c];
      // Which end of c is this slot? For a loop (from == to) the end whose direction matches.
      int end = C.from == j ? 0 : 1;
      if (C.from == j && C.to == j) {
        const Vec2 d0 =
            C.polyline[std::min<std::size_t>(3, C.polyline.size() - 1)] - C.polyline.front();
        const Vec2 d1 =
            C.polyline[C.polyline.size() - 1 - std::min<std::size_t>(3, C.polyline.size() - 1)] -
            C.polyline.back();
        end = angleDiff(headingOf(d0), J.headings[k]) <= angleDiff(headingOf(d1), J.headings[k])
                  ? 0
                  : 1;
        if (slot_of_end[2 * c + end] >= 0) end = 1 - end;
      }
      slot_of_end[2 * c + end] = static_cast<int>(k);
      slot_end[j][k] = 2 * c + end;
    }
  }
  // Arc a = 2c + dir leaves through end (2c + dir) and enters through end (2c + 1 - dir), so
  // the arc that leaves through corridor end e is arc e.
  auto tail = [&](int a) {
    const auto& C = topo.corridors[a / 2];
    return a % 2 == 0 ? C.from : C.to;
  };
  auto head = [&](int a) {
    const auto& C = topo.corridors[a / 2];
    return a % 2 == 0 ? C.to : C.from;
  };
  auto entrySlot = [&](int a) { return slot_of_end[a ^ 1]; };
  std::vector<int> succ(2 * nc, -1);
  int arcs = 0;
  for (int c = 0; c < nc; ++c) {
    if (!routable(topo.corridors[c]) || slot_of_end[2 * c] < 0 || slot_of_end[2 * c + 1] < 0)
      continue;
    for (int dir = 0; dir < 2; ++dir) {
      const int a = 2 * c + dir, v = head(a);
      // Face tracing: leave through the next slot counter-clockwise from the one we came by,
      // skipping slots of corridors that are not on the route.
      const int deg = static_cast<int>(slot_end[v].size());
      int k = entrySlot(a);
      do {
        k = (k + 1) % deg;
      } while (slot_end[v][k] < 0);
      succ[a] = slot_end[v][k];
      ++arcs;
    }
  }
  if (arcs == 0) throw InputError("the mine has no corridor between two junctions to survey");
  // Merge the face walks into one tour: swapping the successors of two arcs that enter the same
  // junction from different walks joins the walks. Never create a U-turn when avoidable.
  auto uTurn = [&](int a, int next) { return (next ^ 1) == a; };
  for (;;) {
    int count = 0;
    const std::vector<int> cycle = cycles(succ, count);
    if (count <= 1) break;
    bool merged = false;
    // A swap of two successors joins two walks; at a degree-3 junction every swap makes a
    // U-turn, but rotating the successors of three arcs from three walks joins them all.
    for (int pass = 0; pass < 2 && !merged; ++pass) {
      for (int a1 = 0; a1 < 2 * nc && !merged; ++a1) {
        if (succ[a1] < 0) continue;
        for (int a2 = a1 + 1; a2 < 2 * nc && !merged; ++a2) {
          if (succ[a2] < 0 || head(a2) != head(a1) || cycle[a2] == cycle[a1]) continue;
          if (pass == 0 && (uTurn(a1, succ[a2]) || uTurn(a2, succ[a1]))) {
            for (int a3 = a2 + 1; a3 < 2 * nc && !merged; ++a3) {
              if (succ[a3] < 0 || head(a3) != head(a1) || cycle[a3] == cycle[a1] ||
                  cycle[a3] == cycle[a2])
                continue;
              for (const auto& [x, y, z] : {std::tuple{a1, a2, a3}, std::tuple{a1, a3, a2}}) {
                // x takes y's successor, y takes z's, z takes x's.
                if (merged || uTurn(x, succ[y]) || uTurn(y, succ[z]) || uTurn(z, succ[x])) continue;
                const int sx = succ[x];
                succ[x] = succ[y];
                succ[y] = succ[z];
                succ[z] = sx;
                merged = true;
              }
            }
            continue;
          }
          std::swap(succ[a1], succ[a2]);
          merged = true;
        }
      }
    }
    if (!merged) throw InputError("the corridor graph is disconnected: no single survey tour");
  }

  Route route;
  int first = -1;
  for (int a = 0; a < 2 * nc && first < 0; ++a) {
    if (succ[a] >= 0 && tail(a) == 0) first = a;
  }
  if (first < 0)
    first = static_cast<int>(std::find_if(succ.begin(), succ.end(), [](int s) { return s >= 0; }) -
                             succ.begin());
  int a = first, prev = -1;
  do {
    Leg leg = legAlong(topo, topo.corridors[a / 2], a % 2 == 1);
    leg.u_turn_before = prev >= 0 && uTurn(prev, a);
    route.u_turns += leg.u_turn_before ? 1 : 0;
    for (std::size_t k = 1; k < leg.path.size(); ++k)  // segment by segment, as it always was
      route.length += (leg.path[k] - leg.path[k - 1]).norm();
    route.legs.push_back(std::move(leg));
    prev = a;
    a = succ[a];
  } while (a != first);
  return route;
}

std::vector<Vec2> keepClear(const std::vector<Vec2>& path, const std::vector<Keepout>& keepouts,
                            double clearance, double spacing) {
  if (path.size() < 2) return path;
  std::vector<Vec2> out{path.front()};
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec2 a = path[k - 1], b = path[k];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int i = 1; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }
  for (std::size_t k = 1; k + 1 < out.size(); ++k) {
    for (const Keepout& o : keepouts) {
      const Vec2 d = out[k] - o.centre;
      const double need = o.radius + clearance;
      if (d.norm() >= need || d.norm() < 1e-9) continue;
      out[k] = o.centre + d.normalized() * need;
    }
  }
  return out;
}

}  // namespace mineloop::robot
