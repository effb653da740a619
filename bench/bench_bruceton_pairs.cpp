// The paper matcher on every ordered pair of the bruceton survey (46 observations, 2070
// pairs), every stage of CompareNodes (Fig. 3): preparing the nodes, degree and radius, 2D
// TrICP from the 8 start rotations, 3D TrICP and the classifier, with two models:
// - InSample: trained on the same survey with the scenario's matcher settings (240 pairs reach
//   the 2D stage, 178 the 3D one);
// - HeldOut: the model `mineloop run scenarios/bruceton.yaml` trains on its own training mines
//   (bench/data/bruceton_model_paper_held_out.json), whose looser thresholds send 688 pairs to
//   2D and 562 to 3D: what `run` and `match` do on this survey.
// Arg: threads. Run in Release:
//   build/bin/mineloop_bench --benchmark_filter=BrucetonPairs
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <fstream>
#include <sstream>

#include "apps/matching.hpp"
#include "apps/scenario.hpp"
#include "apps/survey_files.hpp"
#include "matcher/registry.hpp"

namespace {

using namespace mineloop;

struct Fixture {
  app::Dataset dataset;
  app::TrainedMatcher trained;
  std::unique_ptr<matcher::Matcher> held_out;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    std::ifstream in(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml");
    std::stringstream text;
    text << in.rdbuf();
    const app::Scenario sc =
        app::parseScenario(text.str(), "scenarios/bruceton.yaml", {"robot.octomap_resolution=0"});
    const app::SurveyRun run = app::runSurveyCommand(sc, true);
    Fixture x;
    x.dataset = app::datasetFromFiles(run.files, "dataset/", "bruceton");
    x.trained = app::trainMatcher("paper", sc.matcher.params.at("paper"), {&x.dataset});
    const char* model = MINELOOP_SOURCE_DIR "/bench/data/bruceton_model_paper_held_out.json";
    std::ifstream model_in(model);
    x.held_out = matcher::matcherFromModel(nlohmann::json::parse(model_in), model);
    return x;
  }();
  return f;
}

void scoreEveryPair(benchmark::State& state, const matcher::Matcher& m) {
  const Fixture& f = fixture();
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  std::size_t pairs = 0;
  for (auto _ : state) {
    const matcher::ScoreRun run = m.scoreAll(f.dataset.nodes);
    pairs = run.pairs.size();
    // Wall time of each step of the last run [s]: where the time goes.
    for (const auto& [step, seconds] : run.timing) state.counters[step] = seconds;
    benchmark::DoNotOptimize(run.pairs.size());
  }
  state.counters["observations"] = static_cast<double>(f.dataset.nodes.size());
  state.counters["pairs"] = static_cast<double>(pairs);
}

void BM_BrucetonPairs_Paper_InSample(benchmark::State& state) {
  scoreEveryPair(state, *fixture().trained.matcher);
}
void BM_BrucetonPairs_Paper_HeldOut(benchmark::State& state) {
  scoreEveryPair(state, *fixture().held_out);
}

}  // namespace

BENCHMARK(BM_BrucetonPairs_Paper_InSample)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_BrucetonPairs_Paper_HeldOut)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
