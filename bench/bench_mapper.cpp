// The mapper's time per arrival on bruceton's 46 arrivals (seed 2006, held out), fed by the
// paper's matcher and by radius_only (a weak one: many hypotheses stay alive), at K = 1 (the
// greedy mapper, the baseline), 100 and 1000, with no ratio pruning so that K is the bound.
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

void run(benchmark::State& state, const std::string& matcher) {
  const MapperInput& in = input(matcher);
  mineloop::mapper::MapperSettings s = mineloop::mapper::defaultMapperSettings();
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

}  // namespace

BENCHMARK(BM_Mapper_PerArrival_Paper)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mapper_PerArrival_RadiusOnly)
    ->Arg(1)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
