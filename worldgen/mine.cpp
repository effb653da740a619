#include "worldgen/mine.hpp"

#include <chrono>


namespace mineloop::worldgen {
namespace {

using Clock = std::chrono::steady_clock;
/// GvdSettings::same_rib_ratio for plans read from files: a corner's two ribs are about once
/// their distance apart along the rib, a dead-end corridor's two sides at least pi / 2 times
/// at its end and more with every metre back from it; 3 keeps a dead end's GVD up to about
/// 0.7 widths from its end.
constexpr double kRibRatio = 3.0;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

std::vector<GvdObstacle> gvdObstacles(const Plan& plan) {
  std::vector<GvdObstacle> out;
  out.push_back({plan.boundary.id, plan.boundary.outline, plan.boundary.edge_labels, true});
  for (const Obstacle& o : plan.pillars) out.push_back({o.id, o.outline, o.edge_labels, false});
  return out;
}

Mine generateMine(const MineSettings& settings, std::uint64_t seed, const GenerateOptions& options) {
  return generateMine(settings, drawStressLayout(settings, seed), seed, options);
}

Mine generateMine(const MineSettings& settings, const StressLayout& stress, std::uint64_t seed,
                  const GenerateOptions& options) {
  auto t0 = Clock::now();
  Plan plan = generatePlan(settings, stress, seed);
  const double plan_seconds = since(t0);
  Mine mine = buildMine(std::move(plan), options);
  mine.stress = stress;
  mine.timing.plan = plan_seconds;
  return mine;
}

Mine buildMine(Plan plan, const GenerateOptions& options) {
  Mine mine;
  mine.plan = std::move(plan);
  GvdSettings gvd = options.gvd;
  if (gvd.naming_anchors.empty() && mine.plan.source.empty()) {
    for (int i = 0; i <= mine.plan.settings.rows; ++i) {
      for (int j = 0; j <= mine.plan.settings.cols; ++j) {
        gvd.naming_anchors.push_back(mine.plan.crossingCenter(i, j));
      }
    }
  }
  // A plan from a file may have corridors whose two sides are one rib.
  if (!mine.plan.source.empty() && gvd.same_rib_ratio == 0.0) gvd.same_rib_ratio = kRibRatio;
  auto t0 = Clock::now();
  mine.topology = computeTopology(gvdObstacles(mine.plan), gvd);
  mine.timing.topology = since(t0);
  t0 = Clock::now();
  mine.mesh = buildMineMesh(freeSpace(mine.plan), mine.plan.terrain, options.mesh);
  mine.timing.mesh = since(t0);
  t0 = Clock::now();
  mine.mesh_report = checkMesh(mine.mesh, options.check_self_intersections);
  mine.timing.mesh_check = since(t0);
  return mine;
}

}  // namespace mineloop::worldgen
