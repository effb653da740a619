#pragma once
/// Internal to the LMS-200 model: the per-sweep tables and the simulation of one fixed chunk
/// of beams (rays, casts, noise), with scratch buffers kept across the chunks a thread runs.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/rng.hpp"
#include "sensors/lms200.hpp"
#include "sensors/raycast_scene.hpp"

namespace mineloop::sensors::detail {

/// Beams per random stream: the same numbers whatever the thread count.
inline constexpr std::size_t kChunk = 256;

/// One scan line in the world frame: the origin, the tilted scan plane's axes u (beam 0 deg)
/// and v (beam +90 deg), and its normal w = u x v. A beam at angle b points along
/// cos(b) u + sin(b) v.
struct ScanLine {
  Eigen::Vector3f origin, u, v, w;
  float tilt_deg, time;
  float cos_tilt, sin_tilt;  ///< for points in the mount frame
};

/// Everything a chunk needs that is the same for every beam of a sweep: computed once per
/// sweep, so the per-beam work has no trigonometry and no matrix product.
struct SweepTables {
  SweepTables(const LaserSettings& settings, std::vector<ScanLine> scan_lines, Rng scan_rng);

  const LaserSettings& s;
  std::vector<ScanLine> lines;
  int beams;
  std::vector<float> cos_beam, sin_beam, beam_deg, beam_time;  ///< per beam of a line
  int sub;                          ///< sub-rays per beam (divergence_rays)
  std::vector<float> sub_p, sub_a;  ///< sub-ray offsets along the scan plane and along w
  float jitter_sigma;               ///< [rad] 1-sigma angular jitter
  float tmax;                       ///< [m] cast range, beyond max_range
  double inv_max_range, inv_resolution;
  Eigen::Matrix3f R_vehicle_mount;
  Eigen::Vector3f t_vehicle_mount;
  Rng scan_rng;
};

/// Simulates chunks of beams on one thread. Not shared between threads.
class ChunkSimulator {
 public:
  ChunkSimulator(const SweepTables& tables, const RaycastScene& scene);

  /// Beams [lo, hi) of the sweep (line-major), lo a multiple of kChunk, into returns[lo, hi).
  void run(std::size_t lo, std::size_t hi, LaserReturn* returns);

 private:
  void buildRays(std::size_t lo, std::size_t n);
  void buildLinePiece(const ScanLine& L, int beam, Eigen::Index j, Eigen::Index len);
  void gatherHits(Eigen::Index n);
  template <int Sub>  // Sub > 0: the sub-ray count as a constant; 0: runtime_sub
  void gatherHitsOf(Eigen::Index n, int runtime_sub);
  // From the hits to the returns (lms200_returns.cpp), in passes over the chunk so that the
  // arithmetic of one pass runs across beams and only the random draws stay sequential.
  void reduce(std::size_t lo, Eigen::Index n, Rng& rng, LaserReturn* returns);
  void baseRanges(Eigen::Index n);
  bool straddlesEdge(Eigen::Index j) const;
  double blendedRange(Eigen::Index j) const;
  void dropoutProbabilities(Eigen::Index n);
  void drawNoise(Eigen::Index n, Rng& rng);
  void writeReturns(std::size_t lo, Eigen::Index n, LaserReturn* returns);
  void points(const ScanLine& L, int beam, Eigen::Index j, Eigen::Index len);

  const SweepTables& t_;
  const RaycastScene& scene_;
  std::vector<float> z_;  ///< two standard normals per beam: angular jitter, range noise
  // Per beam of a line piece (kChunk long, used through head()): the in-plane direction,
  // the jittered centre direction and each sub-ray's direction (dk_[3 k + axis]).
  Eigen::ArrayXf jitter_, in_plane_[3], d_[3];
  std::vector<Eigen::ArrayXf> dk_;
  Eigen::ArrayXf inv_norm_;  ///< per ray: 1 / norm of its direction before normalisation
  RayBatch rays_;
  HitBatch hits_;
  // Per beam, from the sub-rays' hits: the first sub-ray that hit (-1: none), the nearest
  // and farthest ranges [m], and the unit normal of the first hit, facing its ray.
  std::vector<int> first_;
  Eigen::ArrayXf nearest_, farthest_, n_ref_[3], first_dir_[3];
  // Per beam, on the way to its return: the range [m] (as a double from the mixed-pixel
  // blend on), |cos| of the incidence angle, the dropout probability, the flags, whether a
  // range is reported, the reported range [m], and the point in the mount and vehicle frames.
  Eigen::ArrayXd range_, cos_inc_, p_drop_;
  std::vector<std::uint8_t> flags_, valid_;
  Eigen::ArrayXf rf_, pm_[3], pv_[3];
};

}  // namespace mineloop::sensors::detail
