// Retrieval before registration (matcher/retrieval.hpp): one radius signature of a
// bruceton-sized 2D local map, and the k nearest of every observation (k-d tree per degree)
// for data sets of 1,000 to 16,000 observations: the cost that replaces N^2 alignments.
// Run in Release: build/bin/mineloop_bench --benchmark_filter=Retrieval_
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "matcher/retrieval.hpp"

namespace {

using namespace mineloop;

/// A junction's 2D map as the survey gives it: the faces of four pillars (corners about
/// (+-3, +-3) m), a point every 1 cm as overlapping scans give them (36k points).
matcher::NodeRecord junctionMap(std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> gap(2.6, 3.4);
  matcher::NodeRecord r;
  r.degree = 4;
  const double a = gap(rng), b = gap(rng);
  r.radius = std::hypot(a, b);
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0})
      for (double t = 0.0; t < 12.0; t += 0.0033) {
        r.map2d.emplace_back(sx * (a + t) + noise(rng), sy * b + noise(rng));
        r.map2d.emplace_back(sx * a + noise(rng), sy * (b + t) + noise(rng));
      }
  return r;
}

void BM_Retrieval_Signature(benchmark::State& state) {
  std::mt19937_64 rng(1);
  const matcher::NodeRecord node = junctionMap(rng);
  const matcher::RetrievalSettings s{8};
  for (auto _ : state) benchmark::DoNotOptimize(matcher::radiusSignature(node, s).data());
  state.counters["points"] = static_cast<double>(node.map2d.size());
}
BENCHMARK(BM_Retrieval_Signature)->Unit(benchmark::kMillisecond);

/// Arg: observations. Signatures of the ladder's length (61), random but clustered as a mine's
/// are (a few hundred junctions, each seen about four times), two degrees.
void BM_Retrieval_KNearest(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::VectorXd> places, signatures;
  std::vector<int> degrees;
  for (int p = 0; p < n / 4; ++p) places.push_back(Eigen::VectorXd::NullaryExpr(61, [&] { return g(rng); }));
  for (int k = 0; k < n; ++k) {
    const int p = k % static_cast<int>(places.size());
    signatures.push_back(places[p] + 0.1 * Eigen::VectorXd::NullaryExpr(61, [&] { return g(rng); }));
    degrees.push_back(p % 10 == 0 ? 3 : 4);
  }
  for (auto _ : state) {
    const matcher::RetrievalSet r = matcher::retrieve(signatures, degrees, 8);
    benchmark::DoNotOptimize(r.size());
  }
  state.counters["observations"] = n;
  state.counters["s_per_observation"] = benchmark::Counter(
      static_cast<double>(n) * state.iterations(),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Retrieval_KNearest)->Arg(1000)->Arg(4000)->Arg(16000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
