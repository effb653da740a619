// The LMS-200 model against a bare Embree loop on the same rays, on the bruceton mesh, and
// Embree alone on those rays in the model's batches; the spinning lidars likewise. Run in Release:
// build/bin/mineloop_bench --benchmark_filter=Sensor (figures: sensors/README.md).
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/scenario.hpp"
#include "sensors/lms200.hpp"
#include "sensors/moving_scan.hpp"
#include "sensors/spinning_lidar.hpp"
#include "sensors/raycast_scene.hpp"
#include "worldgen/mine.hpp"

namespace {

using namespace mineloop;

struct Fixture {
  worldgen::Mine mine;
  std::unique_ptr<sensors::RaycastScene> scene;
  Eigen::Isometry3d T_world_vehicle = Eigen::Isometry3d::Identity();
  sensors::LaserSettings
      laser;  // the front laser of the scenario: every noise on, 0.5 deg, 3 sub-rays
  std::vector<sensors::Ray> rays;  // exactly the rays the model casts for one 3D sweep
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    // scenarios/bruceton.yaml itself: 2 x 5 pillars of 18 x 24 m, 6 m entries, seed 2006.
    std::ifstream in(MINELOOP_SOURCE_DIR "/scenarios/bruceton.yaml");
    std::stringstream text;
    text << in.rdbuf();
    const app::Scenario scenario = app::parseScenario(text.str(), "scenarios/bruceton.yaml");
    x.mine = app::generateForScenario(scenario);
    x.laser = scenario.sensor.at(scenario.sensor.mounted.front().mount);
    x.scene = std::make_unique<sensors::RaycastScene>(x.mine.mesh);
    const Vec2 at = x.mine.topology.junctions.at(5).position;  // an X
    x.T_world_vehicle.translation() =
        Eigen::Vector3d(at.x(), at.y(), x.mine.plan.terrain.floorZ(at));
    // The same rays, built as the model builds them (centre ray and two sub-rays).
    const sensors::LaserSettings& L = x.laser;
    const Eigen::Isometry3d T = x.T_world_vehicle * L.T_vehicle_mount;
    const double deg = std::numbers::pi / 180.0;
    const double off = std::tan(0.7 * 0.5 * L.noise.beam_divergence_deg * deg);
    for (int line = 0; line < L.tiltSteps(); ++line) {
      const double t = (L.tilt_min_deg + line * L.tilt_step_deg) * deg;
      for (int i = 0; i < L.beams(); ++i) {
        const double b = (-0.5 * L.fov_deg + i * L.angular_step_deg) * deg;
        const Eigen::Vector3d d(std::cos(b) * std::cos(t), std::sin(b), std::cos(b) * std::sin(t));
        const Eigen::Vector3d side(-std::sin(b) * std::cos(t), std::cos(b),
                                   -std::sin(b) * std::sin(t));
        for (double k : {0.0, 1.0, -1.0}) {
          x.rays.push_back({T.translation().cast<float>(),
                            (T.linear() * (d + k * off * side).normalized()).cast<float>(),
                            static_cast<float>(1.05 * L.max_range)});
        }
      }
    }
    return x;
  }();
  return f;
}

void BM_Sensor_BareEmbreeLoop(benchmark::State& state) {
  const Fixture& f = fixture();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(0));
  std::vector<sensors::RayHit> hits;
  for (auto _ : state) {
    if (state.range(0) == 1) {
      f.scene->castPackets(f.rays, hits);
    } else {
      f.scene->castParallel(f.rays, hits);
    }
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(f.rays.size()) * state.iterations(), benchmark::Counter::kIsRate);
}

// The same rays again, in the structure-of-arrays batches the model casts (chunks of 256 beams,
// 768 rays): the cost of Embree alone, without the Ray-to-packet gather of castPackets.
void BM_Sensor_BareEmbreeBatches(benchmark::State& state) {
  const Fixture& f = fixture();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(0));
  constexpr std::size_t kBatch = 768;
  std::vector<sensors::RayBatch> batches;
  for (std::size_t lo = 0; lo < f.rays.size(); lo += kBatch) {
    const std::size_t n = std::min(kBatch, f.rays.size() - lo);
    sensors::RayBatch& b = batches.emplace_back();
    b.resize(static_cast<Eigen::Index>(n));
    for (std::size_t k = 0; k < n; ++k) {
      const sensors::Ray& r = f.rays[lo + k];
      const auto q = static_cast<Eigen::Index>(k);
      b.org_x[q] = r.origin.x(), b.org_y[q] = r.origin.y(), b.org_z[q] = r.origin.z();
      b.dir_x[q] = r.direction.x(), b.dir_y[q] = r.direction.y(), b.dir_z[q] = r.direction.z();
      b.max_range[q] = r.max_range;
    }
  }
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, batches.size()), [&](const auto& r) {
      sensors::HitBatch hits;
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        f.scene->castPackets(batches[c], hits);
        benchmark::DoNotOptimize(hits.range.data());
      }
    });
  }
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(f.rays.size()) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_Sensor_FullModel3dSweep(benchmark::State& state) {
  const Fixture& f = fixture();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(0));
  const sensors::Lms200 laser(f.laser);
  std::uint64_t stream = 0;
  std::size_t returns = 0;
  for (auto _ : state) {
    const sensors::LaserScan scan = laser.scan3d(*f.scene, f.T_world_vehicle, 1, stream++);
    returns = scan.returns.size();
    benchmark::DoNotOptimize(scan.returns.data());
  }
  state.counters["beams"] = static_cast<double>(returns);
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(f.rays.size()) * state.iterations(), benchmark::Counter::kIsRate);
}

// Spinning lidars (sensors/spinning_lidar.hpp) at the same X junction, 1 m above the vehicle,
// driving at 2 m/s: the whole model (a pose per firing time, the rays, the cast, noise) against
// Embree alone on exactly those rays in the model's blocks of 1024.
sensors::SpinningLidar lidarOf(int model) {
  sensors::SpinningLidarSettings s = model == 0 ? sensors::vlp16() : sensors::os1_64();
  s.T_vehicle_sensor.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  return sensors::SpinningLidar(s);
}

sensors::PoseAt driving(const Fixture& f) {
  return [T0 = f.T_world_vehicle](double t) {
    Eigen::Isometry3d T = T0;
    T.translation().x() += 2.0 * t;
    return T;
  };
}

void BM_Sensor_SpinningLidarModel(benchmark::State& state) {
  const Fixture& f = fixture();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(1));
  const sensors::SpinningLidar lidar = lidarOf(static_cast<int>(state.range(0)));
  const sensors::PoseAt pose = driving(f);
  std::uint64_t stream = 0;
  for (auto _ : state) {
    const sensors::MovingScan scan = sensors::scanMoving(lidar, *f.scene, pose, 0.0, 1, stream++);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.SetLabel(lidar.model());
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(lidar.firings().size()) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_Sensor_SpinningLidarBareEmbree(benchmark::State& state) {
  const Fixture& f = fixture();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(1));
  const sensors::SpinningLidar lidar = lidarOf(static_cast<int>(state.range(0)));
  const sensors::PoseAt pose = driving(f);
  const std::size_t firings = lidar.firings().size();
  std::vector<sensors::RayBatch> blocks;
  for (std::size_t lo = 0; lo < firings; lo += 1024)
    sensors::firingRays(lidar, pose, 0.0, lo, std::min<std::size_t>(firings, lo + 1024),
                        blocks.emplace_back());
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 1), [&](const auto& r) {
      sensors::HitBatch hits;
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        f.scene->castPackets(blocks[c], hits);
        benchmark::DoNotOptimize(hits.range.data());
      }
    });
  }
  state.SetLabel(lidar.model());
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(firings) * state.iterations(), benchmark::Counter::kIsRate);
}

// {model (0 VLP-16, 1 OS1-64), threads}, model and bare loop side by side.
#define MINELOOP_LIDAR_ARGS ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Sensor_SpinningLidarBareEmbree)->MINELOOP_LIDAR_ARGS;
BENCHMARK(BM_Sensor_SpinningLidarModel)->MINELOOP_LIDAR_ARGS;
#undef MINELOOP_LIDAR_ARGS

BENCHMARK(BM_Sensor_BareEmbreeLoop)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Sensor_BareEmbreeBatches)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Sensor_FullModel3dSweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
