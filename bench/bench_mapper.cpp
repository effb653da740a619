// The mapper's time per arrival on bruceton's 46 arrivals (seed 2006, held out), fed by the
// paper's matcher and by radius_only (a weak one: many hypotheses stay alive), at K = 1 (the
// greedy mapper, the baseline), 100 and 1000, with no ratio pruning so that K is the bound;
// as the mapper was before its sensing model and geometry term (exact sensing: a degree
// mismatch never merges; no loop residual), and with both at the rates `mineloop run
// scenarios/bruceton.yaml` learns on its training mines (hidden and phantom exits, so every
// place within one corridor of the arrival's degree is a candidate; the loop drift).
// The inputs are mapper_input.json files written by `mineloop localize` (bench/data/README.md).
#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "mapper/input_json.hpp"
#include "mapper/mapper.hpp"

namespace {

using mineloop::mapper::MapperInput;

const MapperInput& input(const std::string& matcher) {
  static std::map<std::string, MapperInput> cache;
  auto it = cache.find(matcher);
  if (it == cache.end()) {
    const std::string path =
        MINELOOP_SOURCE_DIR "/bench/data/bruceton_mapper_input_" + matcher + ".json";
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    it = cache
             .emplace(matcher,
                      mineloop::mapper::mapperInputFromJson(nlohmann::json::parse(ss.str()), path))
             .first;
  }
  return it->second;
}

/// The rates the mapper of `mineloop run scenarios/bruceton.yaml` (seed 2006) learns on its
/// four training mines (its mapper_model.json).
constexpr double kHiddenExitRate = 0.00081, kPhantomExitRate = 0.0081, kLoopSigmaRel = 0.0100;

void run(benchmark::State& state, const std::string& matcher, bool sensing = false) {
  const MapperInput& in = input(matcher);
  mineloop::mapper::MapperSettings s = mineloop::mapper::defaultMapperSettings();
  s.sensing.hidden_exit_rate = sensing ? kHiddenExitRate : 0.0;
  s.sensing.phantom_exit_rate = sensing ? kPhantomExitRate : 0.0;
  s.loop_sigma_rel = sensing ? kLoopSigmaRel : 0.0;
  s.max_hypotheses = static_cast<int>(state.range(0));
  s.prune_ratio = 0.0;
  std::size_t live = 0;
  for (auto _ : state) {
    mineloop::mapper::Mapper m(s, in.evidence);
    for (const auto& a : in.arrivals) live += m.add(a).live;
    benchmark::DoNotOptimize(m.hypotheses().front().log_posterior);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.arrivals.size()));
  // Seconds per arrival (printed as a time).
  state.counters["per_arrival"] = benchmark::Counter(
      static_cast<double>(in.arrivals.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["mean_live"] =
      static_cast<double>(live) / static_cast<double>(state.iterations() * in.arrivals.size());
}

void BM_Mapper_PerArrival_Paper(benchmark::State& state) {
  run(state, "paper");
}
void BM_Mapper_PerArrival_RadiusOnly(benchmark::State& state) {
  run(state, "radius_only");
}
void BM_Mapper_PerArrival_Paper_Sensing(benchmark::State& state) {
  run(state, "paper", true);
}
void BM_Mapper_PerArrival_RadiusOnly_Sensing(benchmark::State& state) {
  run(state, "radius_only", true);
}

}  // namespace

BENCHMARK(BM_Mapper_PerArrival_Paper)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mapper_PerArrival_RadiusOnly)
    ->Arg(1)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mapper_PerArrival_Paper_Sensing)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mapper_PerArrival_RadiusOnly_Sensing)
    ->Arg(1)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
