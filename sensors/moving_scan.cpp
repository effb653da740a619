#include "sensors/moving_scan.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/rng.hpp"

namespace mineloop::sensors {

void firingRays(const RangeSensor& sensor, const PoseAt& T_world_vehicle, double t0,
                std::size_t lo, std::size_t hi, RayBatch& rays) {
  const std::vector<Firing>& f = sensor.firings();
  rays.resize(static_cast<Eigen::Index>(hi - lo));
  if (hi <= lo) return;
  // The sensor's pose at the block's first and last firing, linear in between: over a block
  // (a few ms) the error against the pose at each firing is second order in the motion,
  // under 1e-6 m and 1e-6 rad at 1 m/s and 0.5 rad/s (tests/unit/test_spinning_lidar.cpp).
  const double ta = f[lo].time, tb = f[hi - 1].time;
  const Eigen::Isometry3d A = T_world_vehicle(t0 + ta) * sensor.T_vehicle_sensor();
  const Eigen::Isometry3d B = tb > ta ? T_world_vehicle(t0 + tb) * sensor.T_vehicle_sensor() : A;
  const Eigen::Matrix3f Ra = A.linear().cast<float>(), dR = B.linear().cast<float>() - Ra;
  const Eigen::Vector3f oa = A.translation().cast<float>(), dO = B.translation().cast<float>() - oa;
  const float range = static_cast<float>(sensor.noise().max_range);
  double last = std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix3f R = Ra;
  Eigen::Vector3f o = oa;
  for (std::size_t k = lo; k < hi; ++k) {
    if (f[k].time != last) {  // a column fired at once shares one pose
      last = f[k].time;
      const float w = tb > ta ? static_cast<float>((last - ta) / (tb - ta)) : 0.0f;
      R = Ra + w * dR;
      o = oa + w * dO;
    }
    const auto i = static_cast<Eigen::Index>(k - lo);
    const Eigen::Vector3f d = R * f[k].direction;
    rays.org_x[i] = o.x(), rays.org_y[i] = o.y(), rays.org_z[i] = o.z();
    rays.dir_x[i] = d.x(), rays.dir_y[i] = d.y(), rays.dir_z[i] = d.z();
    rays.max_range[i] = range;
  }
}

namespace {

constexpr std::size_t kBlock = 1024;  // firings per block: a multiple of 16 (Embree packets)

/// Noise on the hits of one block, into that block's part of the scan: a normal (drawn in
/// bulk) and a uniform for every firing, hit or not, so the draws do not depend on the hits.
void returnsOf(const RangeSensor& sensor, const HitBatch& hits, std::size_t lo, Rng rng,
               std::vector<float>& normals, MovingScan& out) {
  const RangeNoise& n = sensor.noise();
  const std::vector<Firing>& f = sensor.firings();
  const auto count = static_cast<std::size_t>(hits.range.size());
  normals.resize(count);
  rng.normals(normals.data(), count);
  out.points.reserve(count), out.time.reserve(count), out.range.reserve(count), out.ring.reserve(count);
  out.firing.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto q = static_cast<Eigen::Index>(i);
    const bool dropped = rng.uniform() < n.dropout;
    if (!hits.hit(q) || dropped) continue;
    double r = hits.range[q] + n.range_sigma * normals[i];
    if (n.range_resolution > 0.0) r = std::round(r / n.range_resolution) * n.range_resolution;
    if (r < n.min_range || r > n.max_range) continue;
    const Firing& fk = f[lo + i];
    out.points.push_back(static_cast<float>(r) * fk.direction);
    out.time.push_back(static_cast<float>(fk.time));
    out.range.push_back(static_cast<float>(r));
    out.ring.push_back(fk.ring);
    out.firing.push_back(static_cast<std::uint32_t>(lo + i));
  }
}

}  // namespace

MovingScan scanMoving(const RangeSensor& sensor, const RaycastScene& scene,
                      const PoseAt& T_world_vehicle, double t0, std::uint64_t seed,
                      std::uint64_t stream) {
  const std::size_t n = sensor.firings().size(), blocks = (n + kBlock - 1) / kBlock;
  const Rng base = Rng(seed, "sensors." + sensor.model()).fork(stream);
  std::vector<MovingScan> parts(blocks);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const auto& range) {
    RayBatch rays;
    HitBatch hits;
    std::vector<float> normals;
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const std::size_t lo = b * kBlock, hi = std::min(n, lo + kBlock);
      firingRays(sensor, T_world_vehicle, t0, lo, hi, rays);
      scene.castPackets(rays, hits);
      returnsOf(sensor, hits, lo, base.fork(b), normals, parts[b]);
    }
  });
  // The blocks' returns in block order, each copied to its place in parallel.
  std::vector<std::size_t> at(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) at[b + 1] = at[b] + parts[b].size();
  MovingScan scan;
  scan.t0 = t0;
  scan.rays = n;
  scan.points.resize(at[blocks]), scan.time.resize(at[blocks]), scan.range.resize(at[blocks]);
  scan.ring.resize(at[blocks]), scan.firing.resize(at[blocks]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 4), [&](const auto& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const MovingScan& p = parts[b];
      std::copy(p.points.begin(), p.points.end(), scan.points.begin() + at[b]);
      std::copy(p.time.begin(), p.time.end(), scan.time.begin() + at[b]);
      std::copy(p.range.begin(), p.range.end(), scan.range.begin() + at[b]);
      std::copy(p.ring.begin(), p.ring.end(), scan.ring.begin() + at[b]);
      std::copy(p.firing.begin(), p.firing.end(), scan.firing.begin() + at[b]);
    }
  });
  return scan;
}

std::vector<Eigen::Vector3f> deskew(const MovingScan& scan, const Eigen::Isometry3d& T_vehicle_sensor,
                                    const PoseAt& T_odom_vehicle, double t_ref) {
  const Eigen::Isometry3d T_ref_inv = (T_odom_vehicle(scan.t0 + t_ref) * T_vehicle_sensor).inverse();
  std::vector<Eigen::Vector3f> out(scan.size());
  double last = std::numeric_limits<double>::quiet_NaN();
  Eigen::Isometry3d T_ref_i = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.time[i] != last) {
      last = scan.time[i];
      T_ref_i = T_ref_inv * T_odom_vehicle(scan.t0 + last) * T_vehicle_sensor;
    }
    out[i] = (T_ref_i * scan.points[i].cast<double>()).cast<float>();
  }
  return out;
}

}  // namespace mineloop::sensors
