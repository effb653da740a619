#pragma once
/// Evenly strided subsets: the TrICP sources of a node (Sec. 3.2 uses a fixed number of
/// source points per alignment).
#include <cstddef>
#include <vector>

namespace mineloop::matcher {

/// Every k-th element so that at most `cap` remain (all when cap is 0).
template <typename T>
std::vector<T> strided(const std::vector<T>& in, std::size_t cap) {
  if (cap == 0 || in.size() <= cap) return in;
  std::vector<T> out;
  out.reserve(cap);
  for (std::size_t k = 0; k < cap; ++k) out.push_back(in[k * in.size() / cap]);
  return out;
}

}  // namespace mineloop::matcher
