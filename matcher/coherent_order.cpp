#include "matcher/kdtree.hpp"

#include <algorithm>
#include <limits>
#include <utility>

namespace mineloop::matcher {
namespace {

/// The low 32 (2D) or 21 (3D) bits of v spread to every D-th bit.
template <int D>
std::uint64_t spreadBits(std::uint64_t v) {
  if constexpr (D == 2) {
    v &= 0xffffffffull;
    v = (v | (v << 16)) & 0x0000ffff0000ffffull;
    v = (v | (v << 8)) & 0x00ff00ff00ff00ffull;
    v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    v = (v | (v << 1)) & 0x5555555555555555ull;
  } else {
    v &= 0x1fffffull;
    v = (v | (v << 32)) & 0x001f00000000ffffull;
    v = (v | (v << 16)) & 0x001f0000ff0000ffull;
    v = (v | (v << 8)) & 0x100f00f00f00f00full;
    v = (v | (v << 4)) & 0x10c30c30c30c30c3ull;
    v = (v | (v << 2)) & 0x1249249249249249ull;
  }
  return v;
}

}  // namespace

template <int D>
std::vector<std::uint32_t> coherentOrder(const PointList<D>& points) {
  constexpr int bits = D == 2 ? 32 : 21;
  Point<D> lo = Point<D>::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Point<D>& p : points)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const double cells = static_cast<double>((std::uint64_t{1} << bits) - 1);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::uint64_t code = std::numeric_limits<std::uint64_t>::max();
    if (points[k].allFinite()) {
      code = 0;
      for (int d = 0; d < D; ++d) {
        const double span = hi[d] - lo[d];
        const double t = span > 0.0 ? (points[k][d] - lo[d]) / span : 0.0;
        code |= spreadBits<D>(static_cast<std::uint64_t>(std::clamp(t, 0.0, 1.0) * cells)) << d;
      }
    }
    keyed[k] = {code, static_cast<std::uint32_t>(k)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) order[k] = keyed[k].second;
  return order;
}

template std::vector<std::uint32_t> coherentOrder<2>(const PointList<2>&);
template std::vector<std::uint32_t> coherentOrder<3>(const PointList<3>&);

}  // namespace mineloop::matcher
