// The two PCL baselines (gicp, fpfh_ransac) on synthetic 3D scans of realistic size (a
// bruceton scan has ~20-45k points before thinning): the preparation per node, the time per
// compared pair and per query (one observation against the 45 others of a bruceton survey).
// Run in Release:
//   build/bin/mineloop_bench --benchmark_filter=PclBaseline
// Arg: TBB threads. fpfh_ransac's RANSAC is serial whatever the thread count (std::rand()).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "matcher/registry.hpp"

namespace {

using namespace mineloop;
constexpr std::size_t kPoints = 30000;  ///< per scan, before thinning
constexpr int kQueryTargets = 45;       ///< a bruceton survey has 46 observations

/// Points on the surfaces of a T junction (2 m seam, 6 m entries, a crate and a crib) within
/// 15 m of the node, uniformly by kind of surface, in the frame T_S_junction maps into.
std::vector<Eigen::Vector3d> junctionScan(double branch_x, const Eigen::Isometry3d& T_S_junction,
                                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double floor = -0.5, roof = 1.5, range = 15.0, south = -2.9, north = 3.1;
  const Eigen::Vector2d crate(5.5, -1.5), crib(-7.5, 1.5);
  auto freeAt = [&](double x, double y) {
    return std::hypot(x, y) <= range && y > south && (y < north || std::abs(x - branch_x) < 3.0);
  };
  std::vector<Eigen::Vector3d> out;
  while (out.size() < kPoints) {
    const double kind = u(rng), x = range * (2 * u(rng) - 1), y = range * (2 * u(rng) - 1);
    Eigen::Vector3d p;
    if (kind < 0.65) {  // floor or roof
      if (!freeAt(x, y)) continue;
      p = {x, y, kind < 0.33 ? floor : roof};
    } else if (kind < 0.95) {  // ribs: the south wall, the two north pillars' faces
      const int wall = static_cast<int>(u(rng) * 3);
      const double z = floor + u(rng) * (roof - floor);
      if (wall == 0)
        p = {x, south, z};
      else if (wall == 1)
        p = {branch_x + (x > 0 ? 3.0 : -3.0), north + std::abs(y), z};
      else
        p = {x, north, z};
      if (!(p.head<2>().norm() <= range) || (wall == 2 && std::abs(x - branch_x) < 3.0)) continue;
    } else {  // clutter: a 1 m crate and a full-height crib
      const Eigen::Vector2d c = kind < 0.975 ? crate : crib;
      const double top = kind < 0.975 ? floor + 1.0 : roof, a = 2 * std::numbers::pi * u(rng);
      p = {c.x() + 0.5 * std::cos(a), c.y() + 0.5 * std::sin(a), floor + u(rng) * (top - floor)};
    }
    out.push_back(T_S_junction * (p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  }
  return out;
}

Eigen::Isometry3d motion(double yaw, double tx, double ty) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = Eigen::Vector3d(tx, ty, 0.0);
  return T;
}

/// Six observations of degree 3: four of one junction from different poses, two of another.
const std::vector<matcher::NodeRecord>& nodes() {
  static const std::vector<matcher::NodeRecord> n = [] {
    std::vector<matcher::NodeRecord> v;
    for (int k = 0; k < 6; ++k) {
      matcher::NodeRecord r;
      r.id = k;
      r.degree = 3;
      r.radius = 3.0;
      r.points3d = junctionScan(k < 4 ? 0.0 : 1.5, motion(1.1 * k, 0.2 * k, -0.1 * k), 100 + k);
      r.normals3d.assign(r.points3d.size(), Eigen::Vector3d::UnitZ());  // recomputed by both
      v.push_back(std::move(r));
    }
    return v;
  }();
  return n;
}

/// The points of a scan after the matcher's crop and thinning (one per occupied voxel).
double thinnedPoints(const matcher::NodeRecord& r, const matcher::ParamValues& p) {
  const double voxel = p.get("voxel"), range = p.get("max_range");
  std::set<std::array<long long, 3>> cells;
  for (const Eigen::Vector3d& q : r.points3d) {
    if (q.head<2>().norm() > range) continue;
    const Eigen::Vector3d c = (q / voxel).array().floor();
    cells.insert({static_cast<long long>(c.x()), static_cast<long long>(c.y()),
                  static_cast<long long>(c.z())});
  }
  return static_cast<double>(cells.size());
}

void BM_PclBaseline(benchmark::State& state, const char* name) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  const matcher::MatcherInfo& info = matcher::matcherInfo(name);
  const matcher::ParamValues params(info.params);
  const std::unique_ptr<matcher::Matcher> m = info.make(params);
  const std::vector<matcher::NodeRecord>& v = nodes();
  double prepare = 0.0, pairs = 0.0;
  int runs = 0;
  for (auto _ : state) {
    const matcher::ScoreRun r = m->scoreAll(v);
    benchmark::DoNotOptimize(r.pairs.size());
    for (const auto& [step, seconds] : r.timing) (step == "prepare" ? prepare : pairs) += seconds;
    ++runs;
  }
  const double n = static_cast<double>(v.size()), compared = n * (n - 1.0);
  state.counters["thinned_points"] = thinnedPoints(v.front(), params);
  state.counters["prepare_ms_per_node"] = 1e3 * prepare / runs / n;
  state.counters["ms_per_pair"] = 1e3 * pairs / runs / compared;
  state.counters["ms_per_query"] = 1e3 * pairs / runs / compared * kQueryTargets;
}

}  // namespace

BENCHMARK_CAPTURE(BM_PclBaseline, gicp, "gicp")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_PclBaseline, fpfh_ransac, "fpfh_ransac")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
