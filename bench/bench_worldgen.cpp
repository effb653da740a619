// Generation time of whole mines (plan, truth GVD, mesh, mesh checks), one core.
#include <benchmark/benchmark.h>

#include "worldgen/mine.hpp"

namespace {

using mineloop::worldgen::MineSettings;

void generate(benchmark::State& state, int rows, int cols, bool uniform) {
  MineSettings s;
  s.rows = rows;
  s.cols = cols;
  s.uniform = uniform;
  std::size_t triangles = 0, junctions = 0;
  for (auto _ : state) {
    const auto mine = mineloop::worldgen::generateMine(s, 1);
    triangles = mine.mesh.triangles.size();
    junctions = mine.topology.junctions.size();
    benchmark::DoNotOptimize(triangles);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["junctions"] = static_cast<double>(junctions);
}

void BM_Generate_2x5_AllRealism(benchmark::State& st) { generate(st, 2, 5, false); }
void BM_Generate_2x5_Uniform(benchmark::State& st) { generate(st, 2, 5, true); }
void BM_Generate_20x20_AllRealism(benchmark::State& st) { generate(st, 20, 20, false); }

BENCHMARK(BM_Generate_2x5_AllRealism)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Generate_2x5_Uniform)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Generate_20x20_AllRealism)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
