#include "robot/detection_grid.hpp"

#include <cstdlib>
#include <limits>

namespace mineloop::robot::detection {
namespace {

constexpr double kFar = std::numeric_limits<double>::infinity();

/// Bresenham from `o` towards `e`, calling `visit(cell)` on each cell before `e` until it
/// returns false.
template <class Visit>
void trace(const Grid& g, const Eigen::Vector2i& o, const Eigen::Vector2i& e, Visit&& visit) {
  int x = o.x(), y = o.y();
  const int dx = std::abs(e.x() - x), dy = -std::abs(e.y() - y);
  const int sx = x < e.x() ? 1 : -1, sy = y < e.y() ? 1 : -1;
  int err = dx + dy;
  while (!(x == e.x() && y == e.y())) {
    if (g.inside(x, y) && !visit(g.index(x, y))) return;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

/// Isolated returns (dust, phantom points that no other beam contradicted) are no obstacle.
void dropIsolated(const Grid& g, std::vector<char>& occupied) {
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      const int c = g.index(x, y);
      if (!occupied[c]) continue;
      int neighbours = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx || dy) && g.inside(x + dx, y + dy))
            neighbours += occupied[g.index(x + dx, y + dy)] == 1;
        }
      }
      if (neighbours == 0) occupied[c] = 2;  // marked, cleared below
    }
  }
  for (char& c : occupied) {
    if (c == 2) c = 0;
  }
}

/// Squared distance to, and index of, the nearest feature along one line (the 1D pass of
/// Felzenszwalb & Huttenlocher 2012), where the input is f(i) = g[i] (kFar: no feature).
/// Returns d[i] = min_j (i - j)^2 + g[j] and arg[i].
void envelope1d(const std::vector<double>& g, std::vector<double>& d, std::vector<int>& arg,
                std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(g.size());
  d.assign(n, kFar);
  arg.assign(n, -1);
  v.resize(n);
  z.resize(n + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (g[q] == kFar) continue;
    double s = -kFar;
    while (k >= 0) {
      s = ((g[q] + q * double(q)) - (g[v[k]] + v[k] * double(v[k]))) / (2.0 * (q - v[k]));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kFar : s;
    z[k + 1] = kFar;
  }
  if (k < 0) return;
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    d[q] = (q - v[j]) * double(q - v[j]) + g[v[j]];
    arg[q] = v[j];
  }
}

}  // namespace

Occupancy occupancy(const LocalMap2d& map, const Grid& g, double occupied_ratio) {
  const std::size_t cells = g.cells();
  Occupancy o;
  o.hits.assign(cells, 0);
  o.passes.assign(cells, 0);
  o.point_sum.assign(cells, Eigen::Vector2d::Zero());
  for (const ScanSlice& scan : map.scans) {
    const Eigen::Vector2i origin = g.cell(scan.origin);
    for (const Eigen::Vector2d& p : scan.points) {
      const Eigen::Vector2i e = g.cell(p);
      if (g.inside(e.x(), e.y())) {
        ++o.hits[g.index(e.x(), e.y())];
        o.point_sum[g.index(e.x(), e.y())] += p;
      }
      trace(g, origin, e, [&](int c) {
        ++o.passes[c];
        return true;
      });
    }
  }
  // Beams without a return, after all returns are in: they stop at the first cell that holds
  // a return, so a dropout on a wall does not clear the inside of the pillar behind it.
  for (const ScanSlice& scan : map.scans) {
    const Eigen::Vector2i origin = g.cell(scan.origin);
    for (const Eigen::Vector2d& p : scan.misses) {
      trace(g, origin, g.cell(p), [&](int c) {
        if (o.hits[c] > 0) return false;
        ++o.passes[c];
        return true;
      });
    }
  }
  o.occupied.assign(cells, 0);
  o.known_free.assign(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    o.occupied[c] = o.hits[c] > 0 && o.hits[c] >= occupied_ratio * (o.hits[c] + o.passes[c]);
  }
  dropIsolated(g, o.occupied);
  for (std::size_t c = 0; c < cells; ++c) o.known_free[c] = !o.occupied[c] && o.passes[c] > 0;
  return o;
}

FeatureTransform featureTransform(const std::vector<char>& occupied, const Grid& g) {
  const std::size_t cells = g.cells();
  FeatureTransform out{std::vector<int>(cells, -1), std::vector<double>(cells, kFar)};
  std::vector<double> col_d2(cells, kFar);
  std::vector<int> col_arg(cells, -1);
  std::vector<double> line, d, z;
  std::vector<int> arg, v;
  for (int x = 0; x < g.w; ++x) {
    line.assign(g.h, kFar);
    for (int y = 0; y < g.h; ++y) line[y] = occupied[g.index(x, y)] ? 0.0 : kFar;
    envelope1d(line, d, arg, v, z);
    for (int y = 0; y < g.h; ++y) {
      col_d2[g.index(x, y)] = d[y];
      col_arg[g.index(x, y)] = arg[y];
    }
  }
  for (int y = 0; y < g.h; ++y) {
    line.assign(g.w, kFar);
    for (int x = 0; x < g.w; ++x) line[x] = col_d2[g.index(x, y)];
    envelope1d(line, d, arg, v, z);
    for (int x = 0; x < g.w; ++x) {
      if (arg[x] < 0) continue;
      out.feature[g.index(x, y)] = g.index(arg[x], col_arg[g.index(arg[x], y)]);
      out.dist[g.index(x, y)] = std::sqrt(d[x]) * g.res;
    }
  }
  return out;
}

}  // namespace mineloop::robot::detection
