// Every ordered pair's scores held by column (matcher::PairScores) beside the list of
// PairScore values it replaces: bytes per pair and the time to fill and read a million pairs
// shaped like the paper matcher's at mine scale (9 features; a transform other than the
// identity on one pair in 200, as past retrieval).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "matcher/pair_scores.hpp"

namespace {

using mineloop::matcher::PairScore;
using mineloop::matcher::PairScores;

constexpr std::size_t kPairs = 1000000;

PairScore pairShape(std::size_t k) {
  PairScore p;
  p.i = static_cast<int>(k / 3000);
  p.j = static_cast<int>(k % 3000);
  p.score = -1.0;
  p.stage = static_cast<int>(k % 3);
  p.T_target_source = Eigen::Isometry3d::Identity();
  if (k % 200 == 0) p.T_target_source->translation() << 0.5, -0.25, 0.0;
  p.features = {0.01 * static_cast<double>(k % 97), 0, 0, 0, 0, 0, 0, std::nan(""), std::nan("")};
  return p;
}

/// Bytes per pair: the containers' capacities (heap blocks' own overhead not counted).
double bytesPerPair(const std::vector<PairScore>& v) {
  double bytes = static_cast<double>(v.capacity() * sizeof(PairScore));
  for (const PairScore& p : v) bytes += static_cast<double>(p.features.capacity() * sizeof(double));
  return bytes / static_cast<double>(v.size());
}

void BM_PairScores_List(benchmark::State& state) {
  double bytes = 0.0, sum = 0.0;
  for (auto _ : state) {
    std::vector<PairScore> v;
    v.reserve(kPairs);
    for (std::size_t k = 0; k < kPairs; ++k) v.push_back(pairShape(k));
    for (const PairScore& p : v) sum += p.features[0] + p.stage;
    bytes = bytesPerPair(v);
  }
  benchmark::DoNotOptimize(sum);
  state.counters["bytes_per_pair"] = bytes;
}
BENCHMARK(BM_PairScores_List)->Unit(benchmark::kMillisecond);

void BM_PairScores_Columns(benchmark::State& state) {
  double sum = 0.0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    PairScores s;
    s.reserve(kPairs, 9);
    for (std::size_t k = 0; k < kPairs; ++k) s.push_back(pairShape(k));
    for (std::size_t k = 0; k < s.size(); ++k) sum += s[k].features[0] + s.stage(k);
    bytes = s.encode().size();  // the columns, as they are held
  }
  benchmark::DoNotOptimize(sum);
  state.counters["bytes_per_pair"] = static_cast<double>(bytes) / kPairs;
}
BENCHMARK(BM_PairScores_Columns)->Unit(benchmark::kMillisecond);

}  // namespace
