#pragma once
/// Floor and roof of the seam as height fields over the plan: multi-octave value noise
/// (height varies along corridors) plus rubble piles and roof-fall debris as smooth mounds.
#include <cstdint>
#include <vector>

#include "common/geometry.hpp"

namespace mineloop::worldgen {

/// Settings of one undulating surface.
struct SurfaceNoise {
  double amplitude = 0.0;   ///< peak-to-mean height variation [m]
  double wavelength = 10.0; ///< largest feature size [m]
  int octaves = 3;          ///< each octave halves wavelength and amplitude
};

/// A smooth mound on the floor (rubble pile, roof-fall debris): height * (1 - (d/r)^2)^2.
struct Mound {
  Vec2 center;          ///< [m]
  double radius = 1.0;  ///< [m]
  double height = 0.3;  ///< [m]
};

/// Deterministic 2D fractal value noise in [-1, 1] (hash lattice; no tables, thread-safe).
double fractalNoise(std::uint64_t seed, const Vec2& p, double wavelength, int octaves);

/// 1D version, used along rib outlines.
double fractalNoise1(std::uint64_t seed, double s, double wavelength, int octaves);

class Terrain {
 public:
  Terrain() = default;
  Terrain(std::uint64_t seed, double seam_height, SurfaceNoise floor, SurfaceNoise roof,
          std::vector<Mound> mounds);

  double floorZ(const Vec2& p) const;  ///< [m]
  double roofZ(const Vec2& p) const;   ///< [m], always >= floorZ + min_headroom
  const std::vector<Mound>& mounds() const { return mounds_; }
  double seamHeight() const { return seam_height_; }

  static constexpr double kMinHeadroom = 0.5;  ///< [m] roof never comes closer to the floor

 private:
  std::uint64_t seed_ = 0;
  double seam_height_ = 2.0;
  SurfaceNoise floor_, roof_;
  std::vector<Mound> mounds_;
};

}  // namespace mineloop::worldgen
