#pragma once
/// Ray casting against the mine mesh. Embree 3 lives behind a pImpl: this header shows no
/// Embree type. The robust intersection flag is on; Embree errors become exceptions.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "common/geometry.hpp"

namespace mineloop::sensors {

/// One ray: origin, unit direction, and the range beyond which nothing is returned.
struct Ray {
  Eigen::Vector3f origin;     ///< [m]
  Eigen::Vector3f direction;  ///< unit
  float max_range = 80.0f;    ///< [m]
};

/// What a ray hit. `range == kNoHit` (and primitive == kNoPrimitive) when it hit nothing
/// within its max_range.
struct RayHit {
  static constexpr float kNoHit = std::numeric_limits<float>::infinity();
  static constexpr std::uint32_t kNoPrimitive = 0xFFFFFFFFu;
  float range = kNoHit;                       ///< [m] along the ray
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< unit, facing the ray origin
  std::uint32_t primitive = kNoPrimitive;     ///< triangle index in the mesh
  bool hit() const { return primitive != kNoPrimitive; }
};

struct RaycastSceneSettings {
  int build_threads = 0;  ///< threads for the BVH build, 0 = Embree's default
  bool robust = true;     ///< RTC_SCENE_FLAG_ROBUST: no rays slipping through shared edges
};

class RaycastScene {
 public:
  explicit RaycastScene(const TriMesh& mesh, const RaycastSceneSettings& settings = {});
  ~RaycastScene();
  RaycastScene(const RaycastScene&) = delete;
  RaycastScene& operator=(const RaycastScene&) = delete;
  RaycastScene(RaycastScene&&) noexcept;
  RaycastScene& operator=(RaycastScene&&) noexcept;

  /// One ray, on the calling thread.
  RayHit cast(const Ray& ray) const;

  /// A batch, in 16-ray packets, on the calling thread. `hits` is resized to rays.size().
  void castPackets(const std::vector<Ray>& rays, std::vector<RayHit>& hits) const;

  /// A batch split across TBB worker threads (packets within each chunk). Results are the
  /// same as castPackets, whatever the thread count.
  void castParallel(const std::vector<Ray>& rays, std::vector<RayHit>& hits) const;

  std::size_t triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mineloop::sensors
