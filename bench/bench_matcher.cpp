// The matcher's 3D TrICP against pcl::IterativeClosestPoint, side by side on the same clouds
// with the same start and iteration cap, in two settings:
// - Icp_*: the whole scans at the first two stops of the bruceton tour, from the identity: two
//   different places, 46k source points, most of them far from the target (the hard case of
//   a closest-point search, and no stage of the matcher's);
// - IcpRevisit_*: what the matcher's 3D stage runs, a junction met again: the prepared source
//   (1,000 points within 15 m) of the second visit onto the first visit's cropped scan, from the
//   2D alignment of the pair.
// and the 2D stage's alignment from its 8 starts (Align2d_*), the closest points found by the
// walk on the target's Delaunay graph (kdtree.hpp) or by the k-d tree's search alone, on the
// same revisit and on its source against another junction's node.
// Run in Release:
//   build/bin/mineloop_bench --benchmark_filter='Icp|Align2d'
// PCL's templates are compiled into this file (PCL_NO_PRECOMPILE): the faster of the two ways
// to use Debian's PCL (DEPENDENCIES.md, trap 1), so the baseline is the strong one.
#define PCL_NO_PRECOMPILE
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>
#include <tbb/global_control.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/survey_files.hpp"
#include "apps/dataset.hpp"
#include "matcher/compare.hpp"
#include "matcher/tricp.hpp"

namespace {

using namespace mineloop;
constexpr int kIterations = 10;  ///< the cap of both

struct Clouds {
  matcher::PointList<3> source, target;  ///< the 3D scans at the first two stops [m]
};

/// scenarios/bruceton.yaml driving only its first `legs` legs, without the OctoMap.
app::Scenario brucetonLegs(int legs) {
  std::ifstream in(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return app::parseScenario(text.str(), "scenarios/bruceton.yaml",
                            {"robot.max_legs=" + std::to_string(legs),
                             "robot.octomap_resolution=0"});
}

const Clouds& clouds() {
  static const Clouds c = [] {
    const app::Scenario sc = brucetonLegs(2);
    const worldgen::Mine mine = app::generateForScenario(sc);
    const robot::SurveyResult r = robot::runSurvey(mine, app::surveySettings(sc), sc.seed);
    Clouds x;
    for (const auto& p : r.observations.at(0).scan3d.points) x.source.push_back(p.cast<double>());
    for (const auto& p : r.observations.at(1).scan3d.points) x.target.push_back(p.cast<double>());
    return x;
  }();
  return c;
}

void BM_Icp_TrimmedIcp3d(benchmark::State& state) {
  // Arg: threads for the closest-point queries (PCL's ICP runs on one).
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(state.range(0)));
  const Clouds& c = clouds();
  const matcher::KdTree<3> tree(c.target);  // built once per node, as the matcher does
  const std::vector<std::uint32_t> order = matcher::coherentOrder<3>(c.source);  // likewise
  matcher::TrimmedIcpSettings s;
  s.lambda = 1.5;
  s.max_iterations = kIterations;
  s.relative_tolerance = -1.0;  // never stop early: exactly kIterations fits
  s.mse_floor = -1.0;
  s.reestimate_at_end = false;
  int iterations = 0;
  for (auto _ : state) {
    const auto r =
        matcher::trimmedIcp<3>(c.source, tree, matcher::Rigid<3>::Identity(), s, nullptr, &order);
    benchmark::DoNotOptimize(r.mse);
    iterations += r.iterations;
  }
  state.counters["points"] = static_cast<double>(c.source.size());
  // Seconds per ICP iteration: the rate of iterations, inverted.
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

/// pcl::IterativeClosestPoint of `source_points` onto `target_points` from `T_init`, run to the
/// cap: the same work as ours per iteration (closest points, a fit), without the trimming.
void runPclIcp(benchmark::State& state, const matcher::PointList<3>& source_points,
               const matcher::PointList<3>& target_points, const Eigen::Matrix4f& T_init) {
  auto source = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto target = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : source_points) source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  for (const auto& p : target_points) target->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputSource(source);
  icp.setInputTarget(target);
  // The target's k-d tree built once, as ours is. Left to itself, ICP rebuilds it at every
  // align(): computeTransformation hands the target to its correspondence estimation again,
  // which marks the tree stale unless told not to recompute it.
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(target);
  icp.setSearchMethodTarget(tree, true);
  icp.setMaximumIterations(kIterations);
  icp.setTransformationEpsilon(0.0);  // runs to the cap (trap 5), as ours does here
  icp.setEuclideanFitnessEpsilon(-std::numeric_limits<double>::max());
  icp.setMaxCorrespondenceDistance(1e3);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned, T_init);  // warm-up: the tree
  int iterations = 0;
  for (auto _ : state) {
    icp.align(aligned, T_init);
    benchmark::DoNotOptimize(aligned.size());
    iterations += kIterations;
  }
  state.counters["points"] = static_cast<double>(source->size());
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Icp_PclIterativeClosestPoint(benchmark::State& state) {
  runPclIcp(state, clouds().source, clouds().target, Eigen::Matrix4f::Identity());
}

/// The second visit of the first junction the tour meets twice, and its first visit, prepared
/// as the paper matcher prepares them, with the pair's 2D alignment. Which observations meet
/// again is read from the survey's truth: a benchmark's choice of data, not the matcher's.
struct Revisit {
  matcher::PreparedNode source, target;
  matcher::Rigid<3> T_init;
  matcher::PreparedNode other;  ///< an observation of another junction of the same degree
};

const Revisit& revisit() {
  static const Revisit v = [] {
    const app::Scenario sc = brucetonLegs(6);
    const app::Dataset ds =
        app::datasetFromFiles(app::runSurveyCommand(sc, true).files, "dataset/", "bruceton");
    std::size_t first = 0, second = 0;
    for (std::size_t j = 0; j < ds.nodes.size() && second == 0; ++j)
      for (std::size_t i = 0; i < j && second == 0; ++i)
        if (ds.truth.junction.at(i) == ds.truth.junction.at(j)) first = i, second = j;
    if (second == 0) throw std::runtime_error("no junction met twice in the first legs");
    std::size_t other = 0;
    while (other < ds.nodes.size() && (ds.truth.junction.at(other) == ds.truth.junction.at(first) ||
                                       ds.nodes[other].degree != ds.nodes[first].degree))
      ++other;
    if (other == ds.nodes.size()) throw std::runtime_error("no other junction of the degree");
    Revisit x;
    x.source = matcher::prepareNode(ds.nodes[second]);
    x.target = matcher::prepareNode(ds.nodes[first]);
    x.other = matcher::prepareNode(ds.nodes[other]);
    const matcher::MatchSettings settings;
    const matcher::Alignment2d a2 = matcher::align2d(x.source, x.target, settings);
    x.T_init = matcher::Rigid<3>::Identity();  // x, y and yaw of the 2D alignment, as align3d
    x.T_init.linear().topLeftCorner<2, 2>() = a2.icp.T_target_source.linear();
    x.T_init.translation().head<2>() = a2.icp.T_target_source.translation();
    return x;
  }();
  return v;
}

void BM_IcpRevisit_TrimmedIcp3d(benchmark::State& state) {
  const Revisit& v = revisit();
  matcher::TrimmedIcpSettings s;
  s.lambda = 1.5;
  s.max_iterations = kIterations;
  s.relative_tolerance = -1.0;
  s.mse_floor = -1.0;
  s.reestimate_at_end = false;
  int iterations = 0;
  for (auto _ : state) {
    const auto r = matcher::trimmedIcp<3>(v.source.source3d, v.target.target3d.tree, v.T_init, s,
                                          nullptr, &v.source.order3d);
    benchmark::DoNotOptimize(r.mse);
    iterations += r.iterations;
  }
  state.counters["points"] = static_cast<double>(v.source.source3d.size());
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_IcpRevisit_PclIterativeClosestPoint(benchmark::State& state) {
  const Revisit& v = revisit();
  runPclIcp(state, v.source.source3d, v.target.target3d.tree.points(),
            v.T_init.matrix().cast<float>());
}

/// align2d (8 starts, TrICP from each, as the 2D stage runs it) of the revisit's source onto
/// its first visit (Arg 0) or onto another junction (Arg 1), the target's tree with the walk
/// on or off.
void runAlign2d(benchmark::State& state, bool walk) {
  const Revisit& v = revisit();
  const matcher::PreparedNode& given = state.range(0) == 0 ? v.target : v.other;
  matcher::PreparedNode target;
  target.tree2d = matcher::KdTree<2>(given.tree2d.points(), walk);
  const matcher::MatchSettings settings;
  double mse = 0.0;
  for (auto _ : state) {
    const matcher::Alignment2d a = matcher::align2d(v.source, target, settings);
    benchmark::DoNotOptimize(a.icp.mse);
    mse = a.icp.mse;
  }
  state.counters["source_points"] = static_cast<double>(v.source.source2d.size());
  state.counters["target_points"] = static_cast<double>(given.tree2d.points().size());
  state.counters["mse"] = mse;  // [m^2] the same with the walk on and off
}
void BM_Align2d_DelaunayWalk(benchmark::State& state) { runAlign2d(state, true); }
void BM_Align2d_TreeSearch(benchmark::State& state) { runAlign2d(state, false); }

}  // namespace

BENCHMARK(BM_Align2d_DelaunayWalk)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Align2d_TreeSearch)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Icp_TrimmedIcp3d)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Icp_PclIterativeClosestPoint)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IcpRevisit_TrimmedIcp3d)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_IcpRevisit_PclIterativeClosestPoint)->Unit(benchmark::kMicrosecond)->UseRealTime();
