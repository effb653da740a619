// Time per query of every registered matcher, side by side in one run, on the same data set:
// the default scenario's survey (26 observations, 650 ordered pairs), each matcher trained on
// it (in sample) and then scoring every ordered pair. A query is one observation against all
// the others. Run in Release:
//   build/bin/mineloop_bench --benchmark_filter=Matcher_
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "apps/matching.hpp"
#include "apps/scenario.hpp"
#include "apps/survey_files.hpp"

namespace {

using namespace mineloop;

const app::Dataset& dataset() {
  static const app::Dataset d = [] {
    std::ifstream in(MINELOOP_SOURCE_DIR "/scenarios/default.yaml");
    std::stringstream text;
    text << in.rdbuf();
    const app::Scenario sc = app::parseScenario(text.str(), "scenarios/default.yaml",
                                                {"robot.octomap_resolution=0"});
    const app::SurveyRun run = app::runSurveyCommand(sc, true);
    return app::datasetFromFiles(run.files, "dataset/", "default");
  }();
  return d;
}

void BM_Matcher_PerQuery(benchmark::State& state, const std::string& kind) {
  const app::Dataset& ds = dataset();
  const matcher::MatcherInfo& info = matcher::matcherInfo(kind);
  const app::TrainedMatcher trained =
      app::trainMatcher(kind, matcher::ParamValues(info.params), {&ds});
  std::size_t pairs = 0;
  for (auto _ : state) {
    const matcher::ScoreRun run = trained.matcher->scoreAll(ds.nodes);
    pairs += run.pairs.size();
    benchmark::DoNotOptimize(run.pairs.size());
  }
  const double n = static_cast<double>(ds.nodes.size());
  state.counters["observations"] = n;
  // Seconds per query and per pair: the rates, inverted.
  state.counters["s_per_query"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * n,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_pair"] = benchmark::Counter(
      static_cast<double>(pairs), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Matcher_PerQuery, paper, std::string("paper"))
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Matcher_PerQuery, scancontext, std::string("scancontext"))
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Matcher_PerQuery, gicp, std::string("gicp"))
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Matcher_PerQuery, fpfh_ransac, std::string("fpfh_ransac"))
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Matcher_PerQuery, radius_only, std::string("radius_only"))
    ->Unit(benchmark::kMillisecond)->UseRealTime();
