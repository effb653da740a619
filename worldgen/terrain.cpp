#include "worldgen/terrain.hpp"

#include <algorithm>
#include <cmath>

namespace mineloop::worldgen {
namespace {

std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xFF51AFD7ED558CCDull;
  x ^= x >> 33;
  x *= 0xC4CEB9FE1A85EC53ull;
  x ^= x >> 33;
  return x;
}

/// Value in [-1, 1] at an integer lattice point.
double lattice(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h = mix(seed ^ mix(static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
                                         static_cast<std::uint64_t>(j) * 0xD1B54A32D192ED03ull));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

double smooth(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

double valueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  const double tx = smooth(x - fx), ty = smooth(y - fy);
  const double a = lattice(seed, i, j), b = lattice(seed, i + 1, j);
  const double c = lattice(seed, i, j + 1), d = lattice(seed, i + 1, j + 1);
  return (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
}

}  // namespace

double fractalNoise(std::uint64_t seed, const Vec2& p, double wavelength, int octaves) {
  double sum = 0.0, norm = 0.0, amp = 1.0, freq = 1.0 / wavelength;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * valueNoise(mix(seed + static_cast<std::uint64_t>(o)), p.x() * freq, p.y() * freq);
    norm += amp;
    amp *= 0.5;
    freq *= 2.0;
  }
  return norm > 0.0 ? sum / norm : 0.0;
}

double fractalNoise1(std::uint64_t seed, double s, double wavelength, int octaves) {
  return fractalNoise(seed, Vec2(s, 0.5), wavelength, octaves);
}

Terrain::Terrain(std::uint64_t seed, double seam_height, SurfaceNoise floor, SurfaceNoise roof,
                 std::vector<Mound> mounds)
    : seed_(seed), seam_height_(seam_height), floor_(floor), roof_(roof), mounds_(std::move(mounds)) {}

double Terrain::floorZ(const Vec2& p) const {
  double z = 0.0;
  if (floor_.amplitude > 0.0) {
    z += floor_.amplitude * fractalNoise(seed_ ^ 0xF1002ull, p, floor_.wavelength, floor_.octaves);
  }
  for (const Mound& m : mounds_) {
    const double d2 = (p - m.center).squaredNorm() / (m.radius * m.radius);
    if (d2 < 1.0) z += m.height * (1.0 - d2) * (1.0 - d2);
  }
  return z;
}

double Terrain::roofZ(const Vec2& p) const {
  double z = seam_height_;
  if (roof_.amplitude > 0.0) {
    z += roof_.amplitude * fractalNoise(seed_ ^ 0x400Full, p, roof_.wavelength, roof_.octaves);
  }
  return std::max(z, floorZ(p) + kMinHeadroom);
}

}  // namespace mineloop::worldgen
