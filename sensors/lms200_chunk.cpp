#include "sensors/lms200_chunk.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sensors/simd_kernels.hpp"

namespace mineloop::sensors::detail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

SweepTables::SweepTables(const LaserSettings& settings, std::vector<ScanLine> scan_lines, Rng rng)
    : s(settings),
      lines(std::move(scan_lines)),
      beams(settings.beams()),
      cos_beam(beams),
      sin_beam(beams),
      beam_deg(beams),
      beam_time(beams),
      sub(settings.noise.divergence_rays),
      sub_p(sub, 0.0f),
      sub_a(sub, 0.0f),
      jitter_sigma(static_cast<float>(settings.noise.angular_jitter_deg * kDeg)),
      tmax(static_cast<float>(1.05 * settings.max_range)),
      inv_max_range(1.0 / settings.max_range),
      inv_resolution(settings.range_resolution > 0.0 ? 1.0 / settings.range_resolution : 0.0),
      R_vehicle_mount(settings.T_vehicle_mount.linear().cast<float>()),
      t_vehicle_mount(settings.T_vehicle_mount.translation().cast<float>()),
      scan_rng(rng) {
  const double period = s.scanPeriod();
  for (int i = 0; i < beams; ++i) {
    const double deg = -0.5 * s.fov_deg + i * s.angular_step_deg;
    cos_beam[i] = static_cast<float>(std::cos(deg * kDeg));
    sin_beam[i] = static_cast<float>(std::sin(deg * kDeg));
    beam_deg[i] = static_cast<float>(deg);
    beam_time[i] = static_cast<float>(0.5 * period * i / std::max(1, beams - 1));
  }
  // Sub-rays across the beam cone: along the scan plane for 3 rays (what makes mixed pixels
  // at pillar edges), on a ring for more. Offsets are (along v-ish, along w) per sub-ray.
  const double half_cone = 0.5 * s.noise.beam_divergence_deg * kDeg;
  const float sub_offset = half_cone > 0.0 ? static_cast<float>(std::tan(0.7 * half_cone)) : 0.0f;
  for (int k = 1; k < sub; ++k) {
    const double phase =
        sub == 3 ? (k == 1 ? 0.0 : std::numbers::pi) : 2.0 * std::numbers::pi * (k - 1) / (sub - 1);
    sub_p[k] = sub_offset * static_cast<float>(std::cos(phase));
    sub_a[k] = sub == 3 ? 0.0f : sub_offset * static_cast<float>(std::sin(phase));
  }
}

ChunkSimulator::ChunkSimulator(const SweepTables& tables, const RaycastScene& scene)
    : t_(tables),
      scene_(scene),
      dk_(static_cast<std::size_t>(3 * tables.sub)),
      first_(kChunk),
      flags_(kChunk),
      valid_(kChunk) {
  const auto n = static_cast<Eigen::Index>(kChunk);
  for (Eigen::ArrayXf* a : {&jitter_, &nearest_, &farthest_, &rf_}) a->resize(n);
  for (Eigen::ArrayXd* a : {&range_, &cos_inc_, &p_drop_}) a->resize(n);
  for (int a = 0; a < 3; ++a) {
    for (Eigen::ArrayXf* c : {&in_plane_[a], &d_[a], &n_ref_[a], &first_dir_[a], &pm_[a], &pv_[a]})
      c->resize(n);
  }
  for (Eigen::ArrayXf& c : dk_) c.resize(n);
}

void ChunkSimulator::run(std::size_t lo, std::size_t hi, LaserReturn* returns) {
  Rng rng = t_.scan_rng.fork(lo / kChunk);
  const std::size_t n = hi - lo;
  // Two standard normals per beam, drawn in bulk: angular jitter, then range noise.
  z_.resize(2 * n);
  rng.normals(z_.data(), z_.size());
  buildRays(lo, n);
  scene_.castPackets(rays_, hits_);
  gatherHits(static_cast<Eigen::Index>(n));
  reduce(lo, static_cast<Eigen::Index>(n), rng, returns);
}

void ChunkSimulator::buildRays(std::size_t lo, std::size_t n) {
  const auto count = static_cast<Eigen::Index>(n * t_.sub);
  rays_.resize(count);
  rays_.max_range.setConstant(t_.tmax);
  // The chunk in pieces that each lie on one line (one origin, one scan plane).
  Eigen::Index j = 0;
  int line = static_cast<int>(lo / t_.beams), beam = static_cast<int>(lo % t_.beams);
  while (j < static_cast<Eigen::Index>(n)) {
    const Eigen::Index len =
        std::min<Eigen::Index>(static_cast<Eigen::Index>(n) - j, t_.beams - beam);
    buildLinePiece(t_.lines[line], beam, j, len);
    j += len;
    beam = 0;
    ++line;
  }
  // One vectorised normalisation of the whole chunk; Eigen's squaredNorm of a 3-vector sums
  // as x^2 + (y^2 + z^2). Eigen's packet sqrt is its rsqrt-based fast-math kernel and the
  // last count % 4 rays take std::sqrt instead, so the bits depend on evaluating exactly
  // this expression over the chunk's rays in this order.
  const RayBatch& r = rays_;
  inv_norm_ = (r.dir_x * r.dir_x + (r.dir_y * r.dir_y + r.dir_z * r.dir_z)).sqrt().inverse();
  rays_.dir_x *= inv_norm_;
  rays_.dir_y *= inv_norm_;
  rays_.dir_z *= inv_norm_;
}

void ChunkSimulator::buildLinePiece(const ScanLine& L, int beam, Eigen::Index j, Eigen::Index len) {
  // Beams of the piece side by side, coordinate by coordinate: the same float operations,
  // in the same order, as the per-beam vector expressions
  //   nominal = cb u + sb v, in_plane = cb v - sb u, d = nominal + jitter in_plane,
  //   sub-ray k: d + sub_p[k] in_plane + sub_a[k] w,
  // evaluated four beams at a time.
  const Eigen::Map<const Eigen::ArrayXf> cb(t_.cos_beam.data() + beam, len);
  const Eigen::Map<const Eigen::ArrayXf> sb(t_.sin_beam.data() + beam, len);
  const Eigen::Map<const Eigen::ArrayXf> z(z_.data() + j, len);
  auto jitter = jitter_.head(len);
  jitter = t_.jitter_sigma * z;  // angular jitter (small angle: a step along the scan plane)
  const int sub = t_.sub;
  for (int a = 0; a < 3; ++a) {
    in_plane_[a].head(len) = cb * L.v[a] - sb * L.u[a];  // direction of increasing angle
    d_[a].head(len) = (cb * L.u[a] + sb * L.v[a]) + jitter * in_plane_[a].head(len);
    for (int k = 1; k < sub; ++k) {
      dk_[3 * k + a].head(len) =
          (d_[a].head(len) + t_.sub_p[k] * in_plane_[a].head(len)) + t_.sub_a[k] * L.w[a];
    }
  }
  const Eigen::Index q0 = j * sub;
  rays_.org_x.segment(q0, len * sub).setConstant(L.origin.x());
  rays_.org_y.segment(q0, len * sub).setConstant(L.origin.y());
  rays_.org_z.segment(q0, len * sub).setConstant(L.origin.z());
  float* dir[3] = {rays_.dir_x.data() + q0, rays_.dir_y.data() + q0, rays_.dir_z.data() + q0};
  for (int a = 0; a < 3; ++a) {
    if (sub == 3) {  // the default: a shuffle, not a strided copy
      interleave3(d_[a].data(), dk_[3 + a].data(), dk_[6 + a].data(), dir[a], len);
      continue;
    }
    using Strided = Eigen::Map<Eigen::ArrayXf, 0, Eigen::InnerStride<>>;
    Strided(dir[a], len, Eigen::InnerStride<>(sub)) = d_[a].head(len);
    for (int k = 1; k < sub; ++k)
      Strided(dir[a] + k, len, Eigen::InnerStride<>(sub)) = dk_[3 * k + a].head(len);
  }
}

void ChunkSimulator::gatherHits(Eigen::Index n) {
  // The default of 3 sub-rays as a constant: the inner loop unrolls, without branches.
  if (t_.sub == 3) {
    gatherHitsOf<3>(n, 3);
  } else {
    gatherHitsOf<0>(n, t_.sub);
  }
  // Only the first hit's normal is used: the facing unit normal castPackets would give.
  facingUnitNormals(n_ref_[0].data(), n_ref_[1].data(), n_ref_[2].data(), first_dir_[0].data(),
                    first_dir_[1].data(), first_dir_[2].data(), n);
}

template <int Sub>
void ChunkSimulator::gatherHitsOf(Eigen::Index n, int runtime_sub) {
  const int sub = Sub > 0 ? Sub : runtime_sub;
  const float* range = hits_.range.data();
  const std::uint32_t* primitive = hits_.primitive.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    // Misses have range +inf: they never lower `nearest`; masked out of `farthest`.
    float nearest = RayHit::kNoHit, farthest = -1.0f;
    int first = -1;
    for (int k = sub - 1; k >= 0; --k) {
      const Eigen::Index q = j * sub + k;
      const bool hit = primitive[q] != RayHit::kNoPrimitive;
      first = hit ? k : first;
      nearest = std::min(nearest, range[q]);
      farthest = std::max(farthest, hit ? range[q] : -1.0f);
    }
    first_[static_cast<std::size_t>(j)] = first;
    nearest_[j] = nearest;
    farthest_[j] = farthest;
    // The first hit's normal and ray (for a beam without hits, unused: a fixed normal).
    const Eigen::Index qf = j * sub + std::max(first, 0);
    const bool hit = first >= 0;
    n_ref_[0][j] = hit ? hits_.ng_x[qf] : 0.0f;
    n_ref_[1][j] = hit ? hits_.ng_y[qf] : 0.0f;
    n_ref_[2][j] = hit ? hits_.ng_z[qf] : 1.0f;
    first_dir_[0][j] = rays_.dir_x[qf];
    first_dir_[1][j] = rays_.dir_y[qf];
    first_dir_[2][j] = rays_.dir_z[qf];
  }
}

}  // namespace mineloop::sensors::detail
