// The LMS-200 model against analytic geometry, and its noise against its settings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <cstring>
#include <random>

#include "common/error.hpp"
#include "sensors/lms200.hpp"
#include "sensors/raycast_scene.hpp"
#include "sensor_geometry.hpp"
#include "sensors/simd_kernels.hpp"

namespace mineloop::sensors {
namespace {

using test_geometry::box;
using test_geometry::boxRange;
using test_geometry::cylinder;

TriMesh merge(TriMesh a, const TriMesh& b) {
  const int base = static_cast<int>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (const auto& t : b.triangles) a.triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
  a.labels.insert(a.labels.end(), b.labels.begin(), b.labels.end());
  return a;
}

LaserSettings noiseFree() {
  LaserSettings s;
  s.noise = LaserNoise{0, 0, 0, 0, 1, 0.25, 0, 0, 0, 0, 3};
  s.range_resolution = 0.0;
  return s;
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(RaycastScene, PlaneRangesAreExact) {
  const TriMesh floor = box(Eigen::Vector3d(-50, -50, -1), Eigen::Vector3d(50, 50, 0));
  const RaycastScene scene(floor);
  for (double elev : {-10.0, -30.0, -60.0, -89.0}) {
    const double e = elev * std::numbers::pi / 180.0;
    const Ray ray{Eigen::Vector3f(1, 2, 1.5f), Eigen::Vector3f(std::cos(e), 0, std::sin(e)), 80};
    const RayHit hit = scene.cast(ray);
    ASSERT_TRUE(hit.hit());
    EXPECT_NEAR(hit.range, 1.5 / std::sin(-e), 1e-3) << elev;
    EXPECT_NEAR(hit.normal.z(), 1.0, 1e-5);  // facing the sensor
  }
  const RayHit miss = scene.cast({Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 1), 0.5f});
  EXPECT_FALSE(miss.hit());
  EXPECT_EQ(miss.range, RayHit::kNoHit);
}

// An overlay (what changed in the mine) casts as the mesh merged with it would: the same
// ranges and, numbered after the mesh's, the same primitives; removing it restores the mesh.
TEST(RaycastScene, OverlayCastsAsTheMergedMesh) {
  const TriMesh room = box(Eigen::Vector3d(-10, -6, -1), Eigen::Vector3d(10, 6, 3));
  const TriMesh parts = merge(box(Eigen::Vector3d(2, -1, -1), Eigen::Vector3d(2.02, 6, 3)),
                              cylinder(-4, 1, 0.8, -1, 1.5, 64));
  RaycastScene scene(room);
  const RaycastScene merged(merge(room, parts)), alone(room);
  std::mt19937 gen(7);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Ray> rays;
  RayBatch batch;
  batch.resize(1000);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3f d = Eigen::Vector3f(u(gen), u(gen), 0.3f * u(gen)).normalized();
    rays.push_back({Eigen::Vector3f(0.5f * u(gen), 0.5f * u(gen), 1.0f), d, 30.0f});
    batch.org_x[k] = rays.back().origin.x(), batch.org_y[k] = rays.back().origin.y();
    batch.org_z[k] = rays.back().origin.z(), batch.max_range[k] = 30.0f;
    batch.dir_x[k] = d.x(), batch.dir_y[k] = d.y(), batch.dir_z[k] = d.z();
  }
  const auto same = [&](const RaycastScene& want, const char* what) {
    std::vector<RayHit> a, b;
    HitBatch c, d;
    scene.castPackets(rays, a);
    want.castPackets(rays, b);
    scene.castPackets(batch, c);
    want.castPackets(batch, d);
    int overlay_hits = 0;
    for (std::size_t k = 0; k < rays.size(); ++k) {
      EXPECT_EQ(a[k].range, b[k].range) << what << k;
      EXPECT_EQ(a[k].primitive, b[k].primitive) << what << k;
      EXPECT_EQ(scene.cast(rays[k]).primitive, b[k].primitive) << what << k;
      EXPECT_EQ(c.primitive[k], b[k].primitive) << what << k;
      EXPECT_EQ(c.range[k], d.range[k]) << what << k;
      overlay_hits += b[k].primitive >= room.triangles.size() && b[k].hit();
    }
    return overlay_hits;
  };
  scene.setOverlay(parts);
  EXPECT_EQ(scene.overlayTriangles(), parts.triangles.size());
  EXPECT_GT(same(merged, "overlaid "), 100);  // the curtain and the drum take many rays
  scene.setOverlay(TriMesh{});
  EXPECT_EQ(same(alone, "removed "), 0);
  scene.setOverlay(parts);  // again, after a removal
  EXPECT_GT(same(merged, "again "), 100);
}

TEST(Lms200, BoxRoomRangesMatchTheAnalyticDistances) {
  const Eigen::Vector3d lo(-6, -4, 0), hi(7, 5, 3);
  const RaycastScene scene(box(lo, hi));
  LaserSettings s = noiseFree();
  s.T_vehicle_mount = pose(0.5, 0.0, 1.0, 0.2);
  const Lms200 laser(s);
  const Eigen::Isometry3d T_world_vehicle = pose(0.3, -0.2, 0.0, 0.4);
  const LaserScan scan = laser.scan3d(scene, T_world_vehicle, 1, 0);
  ASSERT_EQ(scan.returns.size(), 121u * 361u);
  const Eigen::Isometry3d T_world_mount = T_world_vehicle * s.T_vehicle_mount;
  double worst = 0.0;
  for (const LaserReturn& r : scan.returns) {
    ASSERT_TRUE(r.valid());
    const Eigen::Vector3d dir_mount = r.point_mount.cast<double>().normalized();
    const Eigen::Vector3d dir_world = T_world_mount.linear() * dir_mount;
    const double exact = boxRange(T_world_mount.translation(), dir_world, lo, hi);
    worst = std::max(worst, std::abs(r.range - exact));
    // The vehicle-frame point is the mount-frame point moved by the mount pose.
    EXPECT_LT(
        (r.point_vehicle.cast<double>() - s.T_vehicle_mount * r.point_mount.cast<double>()).norm(),
        1e-4);
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(Lms200, CylinderRangesMatchTheAnalyticDistances) {
  const double cx = 5.0, cy = 0.7, radius = 1.2;
  const RaycastScene scene(cylinder(cx, cy, radius, -2, 4, 4096));
  const Lms200 laser(noiseFree());
  const LaserScan scan = laser.scan2d(scene, pose(0, 0, 1, 0), 1, 0);
  int hits = 0;
  for (const LaserReturn& r : scan.returns) {
    const double a = r.beam_deg * std::numbers::pi / 180.0;
    const Eigen::Vector2d d(std::cos(a), std::sin(a)), c(cx, cy);
    // |t d - c| = R: t = d.c - sqrt((d.c)^2 - |c|^2 + R^2)
    const double dc = d.dot(c), disc = dc * dc - c.squaredNorm() + radius * radius;
    if (disc <= 0.0) {
      EXPECT_FALSE(r.valid()) << r.beam_deg;
      continue;
    }
    if (disc < 1e-3) continue;  // tangent beams: tessellation decides
    ASSERT_TRUE(r.valid()) << r.beam_deg;
    EXPECT_NEAR(r.range, dc - std::sqrt(disc), 1e-3) << r.beam_deg;
    ++hits;
  }
  EXPECT_GT(hits, 20);
}

TEST(Lms200, FanHasTheRightBeamsAtTheRightAngles) {
  const RaycastScene scene(box(Eigen::Vector3d(-5, -5, -1), Eigen::Vector3d(5, 5, 3)));
  for (auto [step, beams] : {std::pair{1.0, 181}, {0.5, 361}, {0.25, 721}}) {
    LaserSettings s = noiseFree();
    s.angular_step_deg = step;
    const LaserScan scan = Lms200(s).scan2d(scene, pose(0, 0, 0, 0), 1, 0);
    ASSERT_EQ(scan.beams, beams);
    ASSERT_EQ(scan.lines, 1);
    EXPECT_FLOAT_EQ(scan.returns.front().beam_deg, -90.0f);
    EXPECT_FLOAT_EQ(scan.returns.back().beam_deg, 90.0f);
    for (int i = 0; i < beams; ++i) {
      const LaserReturn& r = scan.returns[i];
      EXPECT_NEAR(r.beam_deg, -90.0 + i * step, 1e-4);
      const double measured =
          std::atan2(r.point_mount.y(), r.point_mount.x()) * 180.0 / std::numbers::pi;
      EXPECT_NEAR(measured, r.beam_deg, 1e-3);
      EXPECT_NEAR(r.point_mount.z(), 0.0, 1e-5);  // tilt 0: the scan plane
    }
  }
}

TEST(Lms200, SweepCoversExactlyTheTiltRange) {
  const RaycastScene scene(box(Eigen::Vector3d(-5, -5, -5), Eigen::Vector3d(5, 5, 5)));
  LaserSettings s = noiseFree();
  s.tilt_step_deg = 1.0;
  const LaserScan scan = Lms200(s).scan3d(scene, pose(0, 0, 0, 0), 1, 0);
  ASSERT_EQ(scan.lines, 61);
  double lo = 1e9, hi = -1e9;
  for (const LaserReturn& r : scan.returns) {
    lo = std::min(lo, static_cast<double>(r.tilt_deg));
    hi = std::max(hi, static_cast<double>(r.tilt_deg));
    // Elevation of the centre beam of each line equals its tilt.
  }
  EXPECT_DOUBLE_EQ(lo, -30.0);
  EXPECT_DOUBLE_EQ(hi, 30.0);
  for (int line = 0; line < scan.lines; ++line) {
    const LaserReturn& centre = scan.returns[line * scan.beams + scan.beams / 2];
    const Eigen::Vector3f p = centre.point_mount;
    EXPECT_NEAR(std::atan2(p.z(), p.x()) * 180.0 / std::numbers::pi, centre.tilt_deg, 1e-3);
  }
}

TEST(Lms200, RangeNoiseAndDropoutMatchTheirSettings) {
  const Eigen::Vector3d lo(-8, -8, -3), hi(8, 8, 3);
  const RaycastScene scene(box(lo, hi));
  LaserSettings s = noiseFree();
  s.noise.range_sigma = 0.02;
  s.noise.dropout = 0.1;
  const Lms200 laser(s);
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0, total = 0, dropped = 0;
  for (std::uint64_t stream = 0; stream < 4; ++stream) {
    const LaserScan scan = laser.scan3d(scene, pose(0, 0, 0, 0), 7, stream);
    for (const LaserReturn& r : scan.returns) {
      ++total;
      if (r.flags & LaserReturn::kDropout) {
        ++dropped;
        continue;
      }
      ASSERT_TRUE(r.valid());
      const Eigen::Vector3d dir = r.point_mount.cast<double>().normalized();
      const double err = r.range - boxRange(Eigen::Vector3d::Zero(), dir, lo, hi);
      sum += err;
      sum2 += err * err;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.02 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.02, 5 * 0.02 / std::sqrt(2.0 * n));
  const double rate = static_cast<double>(dropped) / total;
  EXPECT_NEAR(rate, 0.1, 5 * std::sqrt(0.1 * 0.9 / total));
}

TEST(Lms200, DustReturnsAreShortAndAsFrequentAsConfigured) {
  const RaycastScene scene(box(Eigen::Vector3d(-8, -8, -3), Eigen::Vector3d(8, 8, 3)));
  LaserSettings s = noiseFree();
  s.noise.dropout = 0.1;
  s.noise.dust = 0.05;
  s.noise.dust_max_range = 2.0;
  const LaserScan scan = Lms200(s).scan3d(scene, pose(0, 0, 0, 0), 11, 0);
  std::size_t total = 0, dust = 0, dropped = 0;
  for (const LaserReturn& r : scan.returns) {
    ++total;
    dropped += (r.flags & LaserReturn::kDropout) != 0;
    if (!(r.flags & LaserReturn::kDust)) continue;
    ++dust;
    EXPECT_FALSE(r.flags & LaserReturn::kDropout);
    EXPECT_GE(r.range, s.min_range);
    EXPECT_LE(r.range, 2.0f);
  }
  // A dropped beam returns nothing, dust included: P(dust) = 0.05 (1 - 0.1).
  const double p = 0.05 * 0.9;
  EXPECT_NEAR(static_cast<double>(dust) / total, p, 5 * std::sqrt(p * (1 - p) / total));
  EXPECT_NEAR(static_cast<double>(dropped) / total, 0.1, 5 * std::sqrt(0.1 * 0.9 / total));
}

TEST(Lms200, DropoutGrowsWithIncidenceAngle) {
  // A long corridor seen along its axis: the walls are hit at grazing angles.
  const RaycastScene scene(box(Eigen::Vector3d(-40, -1.5, -1), Eigen::Vector3d(40, 1.5, 2)));
  LaserSettings s = noiseFree();
  s.noise.dropout_incidence = 0.8;
  const LaserScan scan = Lms200(s).scan3d(scene, pose(0, 0, 0, 0), 3, 0);
  // Side walls (normal +-y) are hit with cos(incidence) = |d.y|: expected dropout
  // probability 0.8 (1 - |d.y|)^2, summed over the beams that hit them.
  std::size_t n = 0, dropped = 0;
  double expected = 0.0, variance = 0.0;
  for (const LaserReturn& r : scan.returns) {
    const double a = r.beam_deg * std::numbers::pi / 180.0;
    if (std::abs(r.tilt_deg) > 5 || std::abs(r.beam_deg) < 10) continue;  // side walls only
    const double dy = std::abs(std::sin(a));
    const double p = 0.8 * (1.0 - dy) * (1.0 - dy);
    expected += p;
    variance += p * (1.0 - p);
    ++n;
    dropped += (r.flags & LaserReturn::kDropout) != 0;
  }
  ASSERT_GT(n, 1000u);
  EXPECT_NEAR(static_cast<double>(dropped), expected, 5.0 * std::sqrt(variance));
  EXPECT_GT(expected / n, 0.05);  // the effect is really there
}

TEST(Lms200, MixedPixelsAppearOnlyAtDepthDiscontinuities) {
  // A 1 m post 4 m ahead of a wall 10 m away: mixed pixels at the post's two edges only.
  const TriMesh scene_mesh = merge(box(Eigen::Vector3d(-20, -20, -5), Eigen::Vector3d(10, 20, 5)),
                                   box(Eigen::Vector3d(4, -0.5, -5), Eigen::Vector3d(5, 0.5, 5)));
  const RaycastScene scene(scene_mesh);
  LaserSettings s = noiseFree();
  s.angular_step_deg = 0.25;
  s.noise.beam_divergence_deg = 1.0;
  s.noise.divergence_rays = 3;
  const LaserScan scan = Lms200(s).scan2d(scene, pose(0, 0, 0, 0), 1, 0);
  const double edge =
      std::atan2(0.5, 4.0) * 180.0 / std::numbers::pi;  // the post's edges at +-7.1 deg
  int mixed = 0;
  for (const LaserReturn& r : scan.returns) {
    if (!(r.flags & LaserReturn::kMixed)) continue;
    ++mixed;
    EXPECT_LT(std::abs(std::abs(r.beam_deg) - edge), 0.75) << r.beam_deg;
    EXPECT_GT(r.range, 4.0 - 1e-3);
    EXPECT_LT(r.range, 10.0 + 1e-3);
  }
  EXPECT_GE(mixed, 2);
  // A plain wall: no depth edge, no mixed pixel.
  const LaserScan wall =
      Lms200(s).scan2d(RaycastScene(box(Eigen::Vector3d(-20, -20, -5), Eigen::Vector3d(10, 20, 5))),
                       pose(0, 0, 0, 0), 1, 0);
  for (const LaserReturn& r : wall.returns) EXPECT_FALSE(r.flags & LaserReturn::kMixed);
}

TEST(Lms200, SameSeedSameScanWhateverTheThreads) {
  const RaycastScene scene(merge(box(Eigen::Vector3d(-9, -7, -1), Eigen::Vector3d(9, 7, 3)),
                                 cylinder(3, 1, 0.8, -1, 3, 64)));
  const Lms200 laser{LaserSettings{}};  // every noise on, defaults
  std::vector<double> tilts;
  for (int k = 0; k < 61; ++k) tilts.push_back(-30.0 + k);
  const auto T = pose(0.2, 0.1, 0.5, 0.3);
  const LaserScan a = laser.scanLines(scene, T, tilts, 5, 2, true);
  const LaserScan b = laser.scanLines(scene, T, tilts, 5, 2, false);
  const LaserScan c = laser.scanLines(scene, T, tilts, 6, 2, true);
  ASSERT_EQ(a.returns.size(), b.returns.size());
  int differ = 0;
  for (std::size_t k = 0; k < a.returns.size(); ++k) {
    EXPECT_EQ(a.returns[k].range, b.returns[k].range);
    EXPECT_EQ(a.returns[k].flags, b.returns[k].flags);
    differ += a.returns[k].range != c.returns[k].range;
  }
  EXPECT_GT(differ, 1000);
}

TEST(Lms200, SweepFromAMovingPlatformUsesEachLinesPose) {
  // Driving at 1 m/s towards a wall 10 m ahead: line k sees the wall (k + 1/4) T closer.
  const Eigen::Vector3d lo(-30, -30, -30), hi(10, 30, 30);
  const RaycastScene scene(box(lo, hi));
  LaserSettings s = noiseFree();
  const Lms200 laser(s);
  const double v = 1.0, period = s.scanPeriod();
  std::vector<double> tilts;
  for (int k = 0; k < 21; ++k) tilts.push_back(-10.0 + k);
  const LaserScan scan = laser.scanLinesMoving(
      scene, [&](double t) { return pose(v * t, 0, 0, 0); }, tilts, 1, 0);
  for (int line = 0; line < scan.lines; ++line) {
    const LaserReturn& centre = scan.returns[line * scan.beams + scan.beams / 2];
    const double x_vehicle = v * (line + 0.25) * period;
    const double t = centre.tilt_deg * std::numbers::pi / 180.0;
    EXPECT_NEAR(centre.range, (10.0 - x_vehicle) / std::cos(t), 1e-3) << line;
  }
  // A stationary sweep is the moving one with a constant pose.
  const LaserScan still = laser.scanLines(scene, pose(0, 0, 0, 0), tilts, 1, 0);
  const LaserScan same = laser.scanLinesMoving(
      scene, [&](double) { return pose(0, 0, 0, 0); }, tilts, 1, 0);
  for (std::size_t k = 0; k < still.returns.size(); ++k) {
    EXPECT_EQ(still.returns[k].range, same.returns[k].range);
  }
}

TEST(Lms200, BadSettingsAreRefused) {
  LaserSettings s;
  s.angular_step_deg = 0.3;
  EXPECT_THROW(Lms200{s}, InputError);
  s = LaserSettings{};
  s.noise.range_sigma = -0.01;
  EXPECT_THROW(Lms200{s}, InputError);
  s = LaserSettings{};
  s.tilt_step_deg = 0.0;
  EXPECT_THROW(Lms200{s}, InputError);
  s = LaserSettings{};
  s.fov_deg = 0.0;
  EXPECT_THROW(Lms200{s}, InputError);
}

// ---- the batch paths against their one-at-a-time references --------------------------------

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(RaycastScene, BatchCastGivesTheRayCastsRangesPrimitivesAndNormals) {
  const RaycastScene scene(merge(box(Eigen::Vector3d(-9, -7, -2), Eigen::Vector3d(9, 7, 3)),
                                 cylinder(2.0, 1.0, 1.5, -2.0, 3.0, 64)));
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (const int n : {1, 15, 16, 17, 1000}) {  // whole and partial packets
    std::vector<Ray> rays;
    RayBatch batch;
    batch.resize(n);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f d = Eigen::Vector3f(u(rng), u(rng), 0.3f * u(rng)).normalized();
      const Ray r{Eigen::Vector3f(-4.0f + u(rng), u(rng), 0.5f), d, k % 7 == 6 ? 2.0f : 30.0f};
      rays.push_back(r);
      batch.org_x[k] = r.origin.x(), batch.org_y[k] = r.origin.y(), batch.org_z[k] = r.origin.z();
      batch.dir_x[k] = d.x(), batch.dir_y[k] = d.y(), batch.dir_z[k] = d.z();
      batch.max_range[k] = r.max_range;
    }
    std::vector<RayHit> want;
    scene.castPackets(rays, want);
    HitBatch got;
    scene.castPackets(batch, got);
    int hits = 0;
    for (int k = 0; k < n; ++k) {
      ASSERT_EQ(got.hit(k), want[k].hit()) << "ray " << k;
      ASSERT_TRUE(sameBits(got.range[k], want[k].range)) << "ray " << k;
      if (!want[k].hit()) continue;
      ++hits;
      EXPECT_EQ(got.primitive[k], want[k].primitive);
      const Eigen::Vector3f normal = got.normal(k, batch.direction(k));
      for (int i = 0; i < 3; ++i) ASSERT_TRUE(sameBits(normal[i], want[k].normal[i]));
      EXPECT_LT(normal.dot(batch.direction(k)), 0.0f);  // facing the sensor
    }
    EXPECT_GT(hits, 0);
  }
}

TEST(SimdKernels, InterleaveAndFacingNormalsAreBitForBitTheirScalarReferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (const Eigen::Index n : {0, 1, 3, 4, 5, 8, 17}) {
    std::vector<float> a(n), b(n), c(n), out(3 * n);
    for (Eigen::Index i = 0; i < n; ++i) a[i] = u(rng), b[i] = u(rng), c[i] = u(rng);
    detail::interleave3(a.data(), b.data(), c.data(), out.data(), n);
    for (Eigen::Index i = 0; i < n; ++i) {
      ASSERT_TRUE(sameBits(out[3 * i], a[i]) && sameBits(out[3 * i + 1], b[i]) &&
                  sameBits(out[3 * i + 2], c[i]));
    }
    std::vector<float> x(n), y(n), z(n), dx(n), dy(n), dz(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      x[i] = u(rng), y[i] = u(rng), z[i] = u(rng), dx[i] = u(rng), dy[i] = u(rng), dz[i] = u(rng);
      if (i % 5 == 2) x[i] = y[i] = z[i] = 0.0f;  // a zero normal
    }
    std::vector<Eigen::Vector3f> want;
    for (Eigen::Index i = 0; i < n; ++i)
      want.push_back(facingUnitNormal({x[i], y[i], z[i]}, {dx[i], dy[i], dz[i]}));
    detail::facingUnitNormals(x.data(), y.data(), z.data(), dx.data(), dy.data(), dz.data(), n);
    for (Eigen::Index i = 0; i < n; ++i) {
      ASSERT_TRUE(sameBits(x[i], want[i].x()) && sameBits(y[i], want[i].y()) &&
                  sameBits(z[i], want[i].z()))
          << "n " << n << " i " << i;
    }
  }
}

}  // namespace
}  // namespace mineloop::sensors
