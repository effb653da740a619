// The survey's real-time factor with each sensor: simulated seconds per wall second over the
// first legs of the bruceton tour, Groundhog's two LMS-200s stopping at every junction against
// a VLP-16 and an OS1-64 driving through. Run in Release:
// build/bin/mineloop_bench --benchmark_filter=Survey_ (figures: robot/README.md).
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/scenario.hpp"
#include "apps/survey_files.hpp"
#include "robot/survey.hpp"

namespace {

using namespace mineloop;

void BM_Survey_RealTimeFactor(benchmark::State& state, const std::string& sensors) {
  std::vector<std::string> sets = {"robot.max_legs=4", "robot.octomap_resolution=0"};
  if (!sensors.empty()) {
    sets.push_back("robot.drive_through=true");
    sets.push_back("sensors=[{model: " + sensors + ", mount: {z: 1.2}}]");
  }
  const app::Scenario sc =
      app::loadScenarioFile(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml", sets, std::nullopt);
  const worldgen::Mine mine = app::generateForScenario(sc);
  const robot::SurveySettings s = app::surveySettings(sc);
  double simulated = 0.0, wall = 0.0, rays = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::SurveyResult r = robot::runSurvey(mine, s, sc.seed);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += r.sim_time;
    rays += static_cast<double>(r.rays);
    benchmark::DoNotOptimize(r.observations.size());
  }
  state.counters["real_time_factor"] = simulated / wall;
  state.counters["sim_s"] = simulated / static_cast<double>(state.iterations());
  state.counters["rays_per_s"] = rays / wall;
}

BENCHMARK_CAPTURE(BM_Survey_RealTimeFactor, lms200_stop_and_go, std::string())
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_Survey_RealTimeFactor, vlp16_drive_through, std::string("vlp16"))
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_Survey_RealTimeFactor, os1_64_drive_through, std::string("os1_64"))
    ->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
