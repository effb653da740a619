#include "worldgen/mine.hpp"

#include <limits>

namespace mineloop::worldgen {

std::vector<GvdObstacle> gvdObstacles(const Plan& plan) {
  std::vector<GvdObstacle> out;
  out.push_back({plan.boundary.id, plan.boundary.outline});
  for (const Obstacle& o : plan.pillars) out.push_back({o.id, o.outline});
  return out;
}

std::vector<DeadEnd> deadEnds(const Plan& plan, const Topology& topology) {
  std::vector<DeadEnd> out;
  const double lateral_limit = plan.settings.entry_width;
  for (const RoofFall& fall : plan.falls) {
    for (std::size_t f = 0; f < fall.faces.size(); ++f) {
      DeadEnd d;
      d.id = static_cast<int>(out.size());
      d.position = fall.faces[f];
      d.direction = fall.face_dirs[f];
      // The stub's open end: the nearest junction ahead, within a corridor width of the axis.
      double best = std::numeric_limits<double>::infinity();
      for (const Junction& j : topology.junctions) {
        const Vec2 rel = j.position - d.position;
        const double along = rel.dot(d.direction);
        const double across = std::abs(rel.x() * d.direction.y() - rel.y() * d.direction.x());
        if (along > 0.0 && across < lateral_limit && along < best) {
          best = along;
          d.junction = j.id;
        }
      }
      if (d.junction >= 0) {
        d.stub_length = best - topology.junctions[d.junction].radius;
      }
      out.push_back(d);
    }
  }
  return out;
}

Mine generateMine(const MineSettings& settings, std::uint64_t seed, const GenerateOptions& options) {
  return generateMine(settings, drawStressLayout(settings, seed), seed, options);
}

Mine generateMine(const MineSettings& settings, const StressLayout& stress, std::uint64_t seed,
                  const GenerateOptions& options) {
  Mine mine;
  mine.stress = stress;
  mine.plan = generatePlan(settings, stress, seed);
  GvdSettings gvd = options.gvd;
  if (gvd.naming_anchors.empty()) {
    for (int i = 0; i <= mine.plan.settings.rows; ++i) {
      for (int j = 0; j <= mine.plan.settings.cols; ++j) {
        gvd.naming_anchors.push_back(mine.plan.crossingCenter(i, j));
      }
    }
  }
  mine.topology = computeTopology(gvdObstacles(mine.plan), gvd);
  mine.topology.dead_ends = deadEnds(mine.plan, mine.topology);
  mine.mesh = buildMineMesh(freeSpace(mine.plan), mine.plan.terrain, options.mesh);
  mine.mesh_report = checkMesh(mine.mesh, options.check_self_intersections);
  return mine;
}

}  // namespace mineloop::worldgen
