// The matcher's 3D TrICP against pcl::IterativeClosestPoint, side by side on the same pair
// of bruceton clouds with the same iteration cap. Run in Release:
//   build/bin/mineloop_bench --benchmark_filter=Icp
// PCL's templates are compiled into this file (PCL_NO_PRECOMPILE): the faster of the two ways
// to use Debian's PCL (DEPENDENCIES.md, trap 1), so the baseline is the strong one.
#define PCL_NO_PRECOMPILE
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <tbb/global_control.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/survey_files.hpp"
#include "matcher/tricp.hpp"

namespace {

using namespace mineloop;
constexpr int kIterations = 10;  ///< the cap of both

struct Clouds {
  matcher::PointList<3> source, target;  ///< the 3D scans at the first two stops [m]
};

const Clouds& clouds() {
  static const Clouds c = [] {
    std::ifstream in(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml");
    std::stringstream text;
    text << in.rdbuf();
    const app::Scenario sc = app::parseScenario(text.str(), "scenarios/bruceton.yaml",
                                                {"robot.max_legs=2", "robot.octomap_resolution=0"});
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
  matcher::TrimmedIcpSettings s;
  s.lambda = 1.5;
  s.max_iterations = kIterations;
  s.relative_tolerance = -1.0;  // never stop early: exactly kIterations fits
  s.mse_floor = -1.0;
  s.reestimate_at_end = false;
  int iterations = 0;
  for (auto _ : state) {
    const auto r = matcher::trimmedIcp<3>(c.source, tree, matcher::Rigid<3>::Identity(), s);
    benchmark::DoNotOptimize(r.mse);
    iterations += r.iterations;
  }
  state.counters["points"] = static_cast<double>(c.source.size());
  // Seconds per ICP iteration: the rate of iterations, inverted.
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Icp_PclIterativeClosestPoint(benchmark::State& state) {
  const Clouds& c = clouds();
  auto source = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto target = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : c.source) source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  for (const auto& p : c.target) target->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputSource(source);
  icp.setInputTarget(target);  // its k-d tree is built at the first align and then reused
  icp.setMaximumIterations(kIterations);
  icp.setTransformationEpsilon(0.0);  // runs to the cap (trap 5), as ours does here
  icp.setEuclideanFitnessEpsilon(-std::numeric_limits<double>::max());
  icp.setMaxCorrespondenceDistance(1e3);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned);  // warm-up: the tree
  int iterations = 0;
  for (auto _ : state) {
    icp.align(aligned);
    benchmark::DoNotOptimize(aligned.size());
    iterations += kIterations;
  }
  state.counters["points"] = static_cast<double>(source->size());
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_Icp_TrimmedIcp3d)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Icp_PclIterativeClosestPoint)->Unit(benchmark::kMillisecond)->UseRealTime();
