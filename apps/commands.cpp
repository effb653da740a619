#include "apps/commands.hpp"

#include <chrono>

#include "apps/map_figure.hpp"
#include "apps/plan_json.hpp"
#include "common/error.hpp"
#include "common/ply.hpp"

namespace mineloop::app {
namespace {

class Stopwatch {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

Scenario loadScenarioFile(const std::string& path, const std::vector<std::string>& overrides,
                          std::optional<std::uint64_t> seed_override) {
  return parseScenario(readFile(path), path, overrides, seed_override);
}

GenerateResult runGenerate(const Scenario& scenario) {
  GenerateResult r;
  Stopwatch clock;
  const worldgen::StressLayout stress = worldgen::drawStressLayout(scenario.mine, scenario.seed);
  r.mine.stress = stress;
  r.mine.plan = worldgen::generatePlan(scenario.mine, stress, scenario.seed);
  r.timing["plan"] = clock.lap();
  worldgen::GvdSettings gvd;
  for (int i = 0; i <= scenario.mine.rows; ++i) {
    for (int j = 0; j <= scenario.mine.cols; ++j) {
      gvd.naming_anchors.push_back(r.mine.plan.crossingCenter(i, j));
    }
  }
  r.mine.topology = worldgen::computeTopology(worldgen::gvdObstacles(r.mine.plan), gvd);
  r.mine.topology.dead_ends = worldgen::deadEnds(r.mine.plan, r.mine.topology);
  r.timing["topology"] = clock.lap();
  r.mine.mesh = worldgen::buildMineMesh(worldgen::freeSpace(r.mine.plan), r.mine.plan.terrain,
                                        scenario.mesh);
  r.timing["mesh"] = clock.lap();
  r.mine.mesh_report = worldgen::checkMesh(r.mine.mesh, false);
  r.timing["mesh_check"] = clock.lap();
  const worldgen::MeshReport& m = r.mine.mesh_report;
  if (!m.polygon_mesh || !m.closed || !m.outward_oriented) {
    throw std::logic_error("generated mesh is not closed, manifold and outward oriented");
  }

  r.files.add("scenario.resolved.yaml", resolvedYaml(scenario));
  r.files.add("plan.json", planJson(scenario, r.mine).dump(1) + "\n");
  r.files.add("mine.ply", encodePly(r.mine.mesh));
  r.files.add("map.png", encodePng(drawMap(r.mine, scenario.name)));
  nlohmann::json summary;
  summary["format"] = "mineloop.summary/1";
  summary["name"] = scenario.name;
  summary["seed"] = scenario.seed;
  summary["generation"] = generationSummary(r.mine);
  r.files.add("summary.json", summary.dump(2) + "\n");
  r.timing["encode"] = clock.lap();
  return r;
}

}  // namespace mineloop::app
