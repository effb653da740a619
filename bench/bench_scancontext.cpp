// Scan Context's cost at a mine's scale, against the 10-15 Hz its authors report for 64-beam
// scans (Kim and Kim 2018): one descriptor of a scan-sized cloud, and one query against 1000
// stored places (ring-key k-d tree, then the full column-shift distance on the nearest keys,
// the paper's two-phase search). Run in Release:
//   build/bin/mineloop_bench --benchmark_filter=ScanContext
#include <benchmark/benchmark.h>
#include <nanoflann.hpp>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "matcher/scancontext.hpp"

namespace {

using namespace mineloop;
constexpr double kPi = std::numbers::pi;
constexpr int kDatabase = 1000;  ///< stored places
constexpr int kCandidates = 10;  ///< nearest ring keys given the full distance

/// Whether (x, y) [m] is inside a pillar of a grid of 24 x 18 m pillars between 6 m entries
/// (bruceton's dimensions): cell (30 x 24 m) coordinates [0, 24) x [0, 18) are pillar.
bool inPillar(double x, double y) {
  const double u = x - 30.0 * std::floor(x / 30.0), v = y - 24.0 * std::floor(y / 24.0);
  return u < 24.0 && v < 18.0;
}

/// `n` points of floor (z = -1), roof (z = +1: a 2 m seam, the sensor 1 m up) and pillar ribs
/// within 35 m of `node` [m], in the frame of a node rotated by `yaw` [rad] there, with 1 cm
/// noise. No occlusion: it has a scan's size and spread, which is what the cost depends on.
std::vector<Eigen::Vector3d> roomAndPillarCloud(std::size_t n, const Eigen::Vector2d& node,
                                                double yaw, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Matrix3d R_node_world =
      Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  while (points.size() < n) {
    const double r = 35.0 * std::sqrt(u(rng)), a = 2.0 * kPi * u(rng), kind = u(rng);
    Eigen::Vector3d p(node.x() + r * std::cos(a), node.y() + r * std::sin(a), 0.0);
    if (kind < 0.7) {  // floor or roof, in the entries only
      if (inPillar(p.x(), p.y())) continue;
      p.z() = kind < 0.35 ? -1.0 : 1.0 + 0.1 * std::sin(p.x() / 7.0);
    } else {  // a rib: on the perimeter of the pillar of this cell
      const double cx = 30.0 * std::floor(p.x() / 30.0), cy = 24.0 * std::floor(p.y() / 24.0);
      const double t = 84.0 * u(rng);  // along the 2 (24 + 18) m perimeter
      p.head<2>() = t < 24.0   ? Eigen::Vector2d(cx + t, cy)
                    : t < 42.0 ? Eigen::Vector2d(cx + 24.0, cy + t - 24.0)
                    : t < 66.0 ? Eigen::Vector2d(cx + 66.0 - t, cy + 18.0)
                               : Eigen::Vector2d(cx, cy + 84.0 - t);
      if ((p.head<2>() - node).norm() > 35.0) continue;
      p.z() = -1.0 + 2.0 * u(rng);
    }
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    p.head<2>() -= node;
    points.push_back(R_node_world * p);
  }
  return points;
}

/// The intersection (i, j) of the grid, offset by up to 1 m as node detection would.
Eigen::Vector2d intersection(int i, int j, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> off(-1.0, 1.0);
  return {27.0 + 30.0 * i + off(rng), 21.0 + 24.0 * j + off(rng)};
}

void BM_ScanContext_Descriptor(benchmark::State& state) {
  // Arg: points (60k: a dense tilting-laser sweep; 120k: about one 64-beam revolution).
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(1);
  const auto cloud = roomAndPillarCloud(n, intersection(2, 1, rng), 0.4, 2);
  const matcher::ScanContextSettings s;
  for (auto _ : state) {
    const matcher::ScanContextDescriptor d = matcher::scanContext(cloud, s);
    benchmark::DoNotOptimize(d.bins.data());
  }
  state.counters["points"] = static_cast<double>(n);
  state.counters["Hz"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScanContext_Descriptor)->Arg(60000)->Arg(120000)->Unit(benchmark::kMillisecond);

using KeyMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using KeyTree = nanoflann::KDTreeEigenMatrixAdaptor<KeyMatrix>;

struct Database {
  std::vector<matcher::ScanContextDescriptor> places;
  KeyMatrix keys;  ///< one ring key per row
};

/// kDatabase places: random intersections of a 20 x 20 grid at random yaws, 8k points each.
const Database& database() {
  static const Database db = [] {
    Database d;
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int> cell(0, 19);
    std::uniform_real_distribution<double> yaw(-kPi, kPi);
    const matcher::ScanContextSettings s;
    d.keys.resize(kDatabase, s.rings);
    for (int k = 0; k < kDatabase; ++k) {
      const Eigen::Vector2d node = intersection(cell(rng), cell(rng), rng);
      d.places.push_back(matcher::scanContext(roomAndPillarCloud(8000, node, yaw(rng), 10 + k), s));
      d.keys.row(k) = d.places.back().ring_key.transpose();
    }
    return d;
  }();
  return db;
}

void BM_ScanContext_Retrieval(benchmark::State& state) {
  const Database& db = database();
  const KeyTree tree(static_cast<KeyTree::Dimension>(db.keys.cols()), std::cref(db.keys));
  std::mt19937_64 rng(4);
  const matcher::ScanContextDescriptor query = matcher::scanContext(
      roomAndPillarCloud(60000, intersection(5, 7, rng), 1.0, 5), matcher::ScanContextSettings{});
  for (auto _ : state) {
    std::array<Eigen::Index, kCandidates> index{};
    std::array<double, kCandidates> distance2{};  // squared (trap 8)
    nanoflann::KNNResultSet<double, Eigen::Index> nearest(kCandidates);
    nearest.init(index.data(), distance2.data());
    tree.index->findNeighbors(nearest, query.ring_key.data(), nanoflann::SearchParams());
    matcher::ScanContextDistance best;
    Eigen::Index best_place = -1;
    for (const Eigen::Index k : index) {
      const matcher::ScanContextDistance d = matcher::scanContextDistance(query, db.places[k]);
      if (best_place < 0 || d.distance < best.distance) best = d, best_place = k;
    }
    benchmark::DoNotOptimize(best_place);
    benchmark::DoNotOptimize(best.yaw_rad);
  }
  state.counters["database"] = kDatabase;
  state.counters["candidates"] = kCandidates;
  state.counters["Hz"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScanContext_Retrieval)->Unit(benchmark::kMicrosecond);

}  // namespace
