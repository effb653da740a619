#include "common/rng.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace mineloop {
namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t hashName(std::string_view name) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ull;
  }
  return h;
}

Rng::Rng(std::uint64_t seed, std::string_view stream_name) {
  std::uint64_t x = seed ^ rotl(hashName(stream_name), 17);
  for (auto& s : s_) s = splitmix64(x);
}

Rng::Rng(const std::uint64_t state[4]) {
  for (int i = 0; i < 4; ++i) s_[i] = state[i];
}

Rng Rng::fork(std::uint64_t index) const {
  std::uint64_t x = s_[0] ^ rotl(s_[1], 13) ^ rotl(s_[2], 29) ^ rotl(s_[3], 41);
  x ^= splitmix64(index);
  std::uint64_t state[4];
  for (auto& s : state) s = splitmix64(x);
  return Rng(state);
}

double Rng::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}

double Rng::normal() {
  // Box-Muller; one value per call keeps the stream position independent of parity.
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double Rng::normal(double mean, double sigma) {
  return mean + sigma * normal();
}

void Rng::normalPair(double& a, double& b) {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1)), t = 2.0 * std::numbers::pi * uniform();
  a = r * std::cos(t);
  b = r * std::sin(t);
}

void Rng::normals(float* out, std::size_t n) {
  // Box-Muller on 24-bit uniforms, the transcendentals evaluated by Eigen's SIMD kernels.
  const std::size_t pairs = (n + 1) / 2;
  Eigen::ArrayXf u1(pairs), u2(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    u1[k] = static_cast<float>((next() >> 40) + 1) * 0x1.0p-24f;  // (0, 1]
    u2[k] = static_cast<float>(next() >> 40) * 0x1.0p-24f;        // [0, 1)
  }
  const Eigen::ArrayXf radius = (-2.0f * u1.log()).sqrt();
  const Eigen::ArrayXf angle = (2.0f * std::numbers::pi_v<float>)*u2;
  const Eigen::ArrayXf a = radius * angle.cos(), b = radius * angle.sin();
  for (std::size_t k = 0; k < pairs; ++k) {
    out[2 * k] = a[k];
    if (2 * k + 1 < n) out[2 * k + 1] = b[k];
  }
}

std::uint64_t Rng::below(std::uint64_t n) {
  // Lemire's nearly-divisionless method is not needed at our rates; plain rejection.
  if (n <= 1) return 0;
  const std::uint64_t limit = ~0ull - (~0ull % n);
  std::uint64_t x;
  do {
    x = next();
  } while (x >= limit);
  return x % n;
}

}  // namespace mineloop
