#pragma once
/// Seeded random streams named by stage. Every random draw in mineloop comes from a stream
/// made as `Rng(seed, "worldgen.pillars")`; sub-streams per element (`fork(i)`) keep results
/// independent of the order, or the thread, in which elements are processed.
/// The generator is xoshiro256** seeded through SplitMix64; the distributions are written
/// here (not std::) so the same seed gives the same numbers on every standard library.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace mineloop {

class Rng {
 public:
  /// A stream for one stage of one run.
  Rng(std::uint64_t seed, std::string_view stream_name);

  /// An independent sub-stream, e.g. one per pillar or per beam.
  Rng fork(std::uint64_t index) const;

  std::uint64_t next() {  ///< 64 random bits (xoshiro256**)
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  ///< [0, 1)
  double uniform(double lo, double hi);                                       ///< [lo, hi)
  double normal();  ///< standard normal (Box-Muller)
  double normal(double mean, double sigma);
  /// Two independent standard normals from one Box-Muller draw (half the cost of two calls).
  void normalPair(double& a, double& b);
  /// n standard normals in single precision, in bulk (two uniforms per pair; tails reach
  /// 5.7 sigma). For per-beam noise, where the count is large and float is enough.
  void normals(float* out, std::size_t n);
  bool bernoulli(double p) { return uniform() < p; }
  std::uint64_t below(std::uint64_t n);  ///< uniform integer in [0, n)

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  explicit Rng(const std::uint64_t state[4]);
  std::uint64_t s_[4];
};

/// FNV-1a hash of a name: how stream names become seeds.
std::uint64_t hashName(std::string_view name);

}  // namespace mineloop
