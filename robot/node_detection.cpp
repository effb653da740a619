#include "robot/node_detection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>

namespace mineloop::robot {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Squared distance to, and index of, the nearest feature along one line (the 1D pass of
/// Felzenszwalb & Huttenlocher, "Distance transforms of sampled functions", 2012), where the
/// input is f(i) = g[i] (kInf: no feature). Returns d[i] = min_j (i - j)^2 + g[j] and arg[i].
void envelope1d(const std::vector<double>& g, std::vector<double>& d, std::vector<int>& arg,
                std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(g.size());
  d.assign(n, kInf);
  arg.assign(n, -1);
  v.resize(n);
  z.resize(n + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (g[q] == kInf) continue;
    double s = -kInf;
    while (k >= 0) {
      s = ((g[q] + q * double(q)) - (g[v[k]] + v[k] * double(v[k]))) / (2.0 * (q - v[k]));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : s;
    z[k + 1] = kInf;
  }
  if (k < 0) return;
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    d[q] = (q - v[j]) * double(q - v[j]) + g[v[j]];
    arg[q] = v[j];
  }
}

struct Grid {
  int w = 0, h = 0;
  double res = 0.05;
  Eigen::Vector2d lo;  ///< corner of cell (0, 0)
  int index(int x, int y) const { return y * w + x; }
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h; }
  Eigen::Vector2i cell(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - lo.x()) / res)),
            static_cast<int>(std::floor((p.y() - lo.y()) / res))};
  }
  Eigen::Vector2d centre(int x, int y) const {
    return lo + res * Eigen::Vector2d(x + 0.5, y + 0.5);
  }
};

/// Number of separate directions among the angles, a gap of more than `gap` [rad] separating them.
int directionClusters(std::vector<double>& angles, double gap) {
  if (angles.empty()) return 0;
  std::sort(angles.begin(), angles.end());
  int clusters = 0;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double next = k + 1 < angles.size() ? angles[k + 1] : angles.front() + 2.0 * kPi;
    if (next - angles[k] > gap) ++clusters;
  }
  return std::max(clusters, 1);
}

}  // namespace

std::size_t LocalMap2d::size() const {
  std::size_t n = 0;
  for (const ScanSlice& s : scans) n += s.points.size();
  return n;
}

std::vector<Eigen::Vector2d> LocalMap2d::points() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(size());
  for (const ScanSlice& s : scans) out.insert(out.end(), s.points.begin(), s.points.end());
  return out;
}

double angularCoverage(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                       double range, int bins) {
  if (bins <= 0) return 0.0;
  std::vector<char> seen(bins, 0);
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d d = p - centre;
    if (d.squaredNorm() > range * range || d.squaredNorm() < 1e-12) continue;
    const double a = std::atan2(d.y(), d.x()) + kPi;  // [0, 2 pi]
    seen[std::min(bins - 1, static_cast<int>(a / (2.0 * kPi) * bins))] = 1;
  }
  return static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / bins;
}

NodeDetection detectNode(const LocalMap2d& map, const Eigen::Vector2d& query,
                         const NodeDetectionSettings& s) {
  NodeDetection out;
  Grid g;
  g.res = s.resolution;
  g.w = g.h = static_cast<int>(std::ceil(2.0 * s.half_extent / s.resolution));
  g.lo = query - Eigen::Vector2d::Constant(s.half_extent);
  const std::size_t cells = static_cast<std::size_t>(g.w) * g.h;

  // 1. Occupancy with ray-traced free space: hits where beams end, passes where they cross.
  std::vector<std::uint32_t> hits(cells, 0), passes(cells, 0);
  std::vector<Eigen::Vector2d> point_sum(cells, Eigen::Vector2d::Zero());
  // Bresenham from `o` towards `e`, calling `visit(cell)` on each cell before `e` until it
  // returns false.
  auto trace = [&](const Eigen::Vector2i& o, const Eigen::Vector2i& e, auto&& visit) {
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
  };
  for (const ScanSlice& scan : map.scans) {
    const Eigen::Vector2i o = g.cell(scan.origin);
    for (const Eigen::Vector2d& p : scan.points) {
      const Eigen::Vector2i e = g.cell(p);
      if (g.inside(e.x(), e.y())) {
        ++hits[g.index(e.x(), e.y())];
        point_sum[g.index(e.x(), e.y())] += p;
      }
      trace(o, e, [&](int c) {
        ++passes[c];
        return true;
      });
    }
  }
  // Beams without a return, after all returns are in: they stop at the first cell that holds
  // a return, so a dropout on a wall does not clear the inside of the pillar behind it.
  for (const ScanSlice& scan : map.scans) {
    const Eigen::Vector2i o = g.cell(scan.origin);
    for (const Eigen::Vector2d& p : scan.misses) {
      trace(o, g.cell(p), [&](int c) {
        if (hits[c] > 0) return false;
        ++passes[c];
        return true;
      });
    }
  }
  std::vector<char> occupied(cells, 0), known_free(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    occupied[c] = hits[c] > 0 && hits[c] >= s.occupied_ratio * (hits[c] + passes[c]);
  }
  // Isolated returns (dust, phantom points that no other beam contradicted) are no obstacle.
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
  for (std::size_t c = 0; c < cells; ++c) {
    if (occupied[c] == 2) occupied[c] = 0;
    known_free[c] = !occupied[c] && passes[c] > 0;
  }

  // 2. Exact feature transform: nearest occupied cell of every cell (columns, then rows).
  std::vector<int> feature(cells, -1);
  std::vector<double> dist(cells, kInf);  // [m]
  {
    std::vector<double> col_d2(cells, kInf);
    std::vector<int> col_arg(cells, -1);
    std::vector<double> line, d;
    std::vector<int> arg, v;
    std::vector<double> z;
    for (int x = 0; x < g.w; ++x) {
      line.assign(g.h, kInf);
      for (int y = 0; y < g.h; ++y) line[y] = occupied[g.index(x, y)] ? 0.0 : kInf;
      envelope1d(line, d, arg, v, z);
      for (int y = 0; y < g.h; ++y) {
        col_d2[g.index(x, y)] = d[y];
        col_arg[g.index(x, y)] = arg[y];
      }
    }
    for (int y = 0; y < g.h; ++y) {
      line.assign(g.w, kInf);
      for (int x = 0; x < g.w; ++x) line[x] = col_d2[g.index(x, y)];
      envelope1d(line, d, arg, v, z);
      for (int x = 0; x < g.w; ++x) {
        if (arg[x] < 0) continue;
        feature[g.index(x, y)] = g.index(arg[x], col_arg[g.index(arg[x], y)]);
        dist[g.index(x, y)] = std::sqrt(d[x]) * g.res;
      }
    }
  }
  auto fx = [&](int c) { return c % g.w; };
  auto fy = [&](int c) { return c / g.w; };

  // 3. GVD skeleton: known free cells whose neighbour's nearest obstacle point lies in a
  // clearly different direction (DESIGN.md, GVD notes: corners of one body make no branch).
  const double cos_min = std::cos(s.skeleton_angle_deg * kPi / 180.0);
  std::vector<char> skeleton(cells, 0);
  auto candidate = [&](int c) {
    return known_free[c] && feature[c] >= 0 && dist[c] >= s.min_clearance;
  };
  for (int y = 0; y + 1 < g.h; ++y) {
    for (int x = 1; x + 1 < g.w; ++x) {
      const int c = g.index(x, y);
      if (!candidate(c)) continue;
      const Eigen::Vector2d a(fx(feature[c]) - x, fy(feature[c]) - y);
      for (const auto& [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {-1, 1}}) {
        const int q = g.index(x + dx, y + dy);
        if (feature[q] < 0 || feature[q] == feature[c]) continue;
        const Eigen::Vector2d b(fx(feature[q]) - x, fy(feature[q]) - y);
        if (a.dot(b) < cos_min * a.norm() * b.norm()) {
          skeleton[c] = 1;
          if (candidate(q)) skeleton[q] = 1;
        }
      }
    }
  }

  // 4. Meet points: skeleton cells near the query with three or more obstacle directions
  // among the nearest points of their 5 x 5 neighbourhood.
  const double gap = s.direction_gap_deg * kPi / 180.0;
  const int search = static_cast<int>(std::ceil(s.search_radius / g.res));
  const Eigen::Vector2i qc = g.cell(query);
  std::vector<int> meet_cells;
  std::vector<double> angles;
  for (int y = std::max(2, qc.y() - search); y < std::min(g.h - 2, qc.y() + search + 1); ++y) {
    for (int x = std::max(2, qc.x() - search); x < std::min(g.w - 2, qc.x() + search + 1); ++x) {
      const int c = g.index(x, y);
      if (!skeleton[c] || (g.centre(x, y) - query).norm() > s.search_radius) continue;
      angles.clear();
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int f = feature[g.index(x + dx, y + dy)];
          if (f >= 0) angles.push_back(std::atan2(fy(f) - y, fx(f) - x));
        }
      }
      if (directionClusters(angles, gap) >= 3) meet_cells.push_back(c);
    }
  }
  // Meet cells within two cells of each other are one meet point.
  struct Meet {
    Eigen::Vector2d p;
    double r;
  };
  std::vector<Meet> meets;
  {
    std::vector<int> group(meet_cells.size(), -1);
    int groups = 0;
    for (std::size_t i = 0; i < meet_cells.size(); ++i) {
      if (group[i] >= 0) continue;
      std::vector<std::size_t> stack{i};
      group[i] = groups;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int n = 0;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        sum += g.centre(fx(meet_cells[k]), fy(meet_cells[k]));
        ++n;
        for (std::size_t j = 0; j < meet_cells.size(); ++j) {
          if (group[j] >= 0) continue;
          if (std::abs(fx(meet_cells[j]) - fx(meet_cells[k])) <= 2 &&
              std::abs(fy(meet_cells[j]) - fy(meet_cells[k])) <= 2) {
            group[j] = groups;
            stack.push_back(j);
          }
        }
      }
      ++groups;
      const Eigen::Vector2d p = sum / n;
      const Eigen::Vector2i pc = g.cell(p);
      meets.push_back({p, dist[g.index(pc.x(), pc.y())]});
    }
  }

  auto crossings = [&](const Eigen::Vector2d& centre, double rho) {
    std::vector<double> headings;
    const int samples = std::max(64, static_cast<int>(std::ceil(2.0 * kPi * rho / (0.5 * g.res))));
    std::vector<char> on(samples, 0);
    for (int k = 0; k < samples; ++k) {
      const double a = 2.0 * kPi * k / samples;
      const Eigen::Vector2i c =
          g.cell(centre + rho * Eigen::Vector2d(std::cos(a), std::sin(a)));
      for (int dy = -1; dy <= 1 && !on[k]; ++dy) {
        for (int dx = -1; dx <= 1 && !on[k]; ++dx) {
          if (g.inside(c.x() + dx, c.y() + dy)) on[k] = skeleton[g.index(c.x() + dx, c.y() + dy)];
        }
      }
    }
    if (std::all_of(on.begin(), on.end(), [](char v) { return v != 0; })) return headings;
    int start = 0;
    while (on[start]) ++start;  // begin in a gap so that no run wraps around
    for (int k = 0; k < samples;) {
      const int i = (start + k) % samples;
      if (!on[i]) {
        ++k;
        continue;
      }
      int len = 0;
      while (k < samples && on[(start + k) % samples]) {
        ++k;
        ++len;
      }
      headings.push_back(std::remainder(2.0 * kPi * (i + 0.5 * (len - 1)) / samples, 2.0 * kPi));
    }
    return headings;
  };
  // A meet point is a branching of the skeleton: at least three branches cross a small
  // circle around it. Where a branch kinks past a pillar corner and a prop, three obstacle
  // directions can meet without a branching; such a point would pull the node off by metres.
  {
    std::vector<Meet> branching;
    for (const Meet& m : meets) {
      if (crossings(m.p, s.branch_check_radius).size() >= 3) branching.push_back(m);
    }
    if (!branching.empty()) meets = std::move(branching);
  }

  // Clearance at a point: the nearest sensed return around its nearest occupied cell.
  auto clearance = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2i pc = g.cell(p);
    if (!g.inside(pc.x(), pc.y())) return kInf;
    const int f = feature[g.index(pc.x(), pc.y())];
    if (f < 0) return kInf;
    double best = kInf;
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const int x = fx(f) + dx, y = fy(f) + dy;
        if (!g.inside(x, y) || !occupied[g.index(x, y)]) continue;
        const int c = g.index(x, y);
        best = std::min(best, (point_sum[c] / hits[c] - p).norm());
      }
    }
    return best;
  };

  // 5. The node: meet points with overlapping clearance disks are one node; take the node
  // nearest the query. Without meet points, the skeleton point nearest the query (a bend or
  // the end of a dead end).
  double spread = 0.0;
  if (!meets.empty()) {
    std::vector<int> parent(meets.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (std::size_t i = 0; i < meets.size(); ++i) {
      for (std::size_t j = i + 1; j < meets.size(); ++j) {
        if ((meets[i].p - meets[j].p).norm() < meets[i].r + meets[j].r) parent[root(i)] = root(j);
      }
    }
    int best_root = -1;
    double best = kInf;
    for (std::size_t i = 0; i < meets.size(); ++i) {
      // Distance of the cluster's mean to the query.
      const int r = root(static_cast<int>(i));
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      int n = 0;
      for (std::size_t j = 0; j < meets.size(); ++j) {
        if (root(static_cast<int>(j)) == r) {
          sum += meets[j].p;
          ++n;
        }
      }
      const double d = (sum / n - query).norm();
      if (d < best) {
        best = d;
        best_root = r;
        out.position = sum / n;
        out.meet_points = n;
      }
    }
    for (std::size_t j = 0; j < meets.size(); ++j) {
      if (root(static_cast<int>(j)) == best_root)
        spread = std::max(spread, (meets[j].p - out.position).norm());
    }
    out.found = true;
  } else {
    double best = kInf;
    for (int y = std::max(0, qc.y() - search); y < std::min(g.h, qc.y() + search + 1); ++y) {
      for (int x = std::max(0, qc.x() - search); x < std::min(g.w, qc.x() + search + 1); ++x) {
        if (!skeleton[g.index(x, y)]) continue;
        const double d = (g.centre(x, y) - query).norm();
        if (d < best && d <= s.search_radius) {
          best = d;
          out.position = g.centre(x, y);
        }
      }
    }
    out.found = best < kInf;
  }
  if (!out.found) return out;
  out.radius = clearance(out.position);

  // 6. Degree: GVD branches crossing circles around the node. A branch must cross at least
  // two of three concentric circles at about the same heading, so that a stray skeleton spur
  // (a crib's shadow) or one gap in a branch does not change the degree.
  const double rho = s.circle_factor * out.radius + spread;
  out.circle_radius = rho;
  std::vector<std::pair<double, int>> all;  // heading, circle
  for (int ring = 0; ring < 3; ++ring) {
    for (double h : crossings(out.position, rho + 0.5 * ring)) all.emplace_back(h, ring);
  }
  std::sort(all.begin(), all.end());
  const double same = 20.0 * kPi / 180.0;
  std::vector<std::vector<std::pair<double, int>>> groups;
  for (const auto& e : all) {
    if (!groups.empty() && e.first - groups.back().back().first < same) {
      groups.back().push_back(e);
    } else {
      groups.push_back({e});
    }
  }
  if (groups.size() > 1 &&
      groups.front().front().first + 2.0 * kPi - groups.back().back().first < same) {
    for (auto e : groups.front()) groups.back().push_back({e.first + 2.0 * kPi, e.second});
    groups.erase(groups.begin());
  }
  for (const auto& grp : groups) {
    int rings = 0;
    for (int ring = 0; ring < 3; ++ring) {
      rings += std::any_of(grp.begin(), grp.end(), [&](const auto& e) { return e.second == ring; });
    }
    if (rings < 2) continue;
    double sx = 0.0, sy = 0.0;
    for (const auto& e : grp) {
      sx += std::cos(e.first);
      sy += std::sin(e.first);
    }
    out.headings.push_back(std::atan2(sy, sx));
  }
  std::sort(out.headings.begin(), out.headings.end());
  out.degree = static_cast<int>(out.headings.size());
  out.coverage = angularCoverage(map.points(), out.position, s.coverage_range, s.coverage_bins);
  if (s.keep_grid) {
    DetectionGrid& dg = out.grid;
    dg.width = g.w;
    dg.height = g.h;
    dg.resolution = g.res;
    dg.origin = g.lo;
    dg.cells.assign(cells, DetectionGrid::kUnknown);
    for (std::size_t c = 0; c < cells; ++c) {
      if (occupied[c])
        dg.cells[c] = DetectionGrid::kOccupied;
      else if (skeleton[c])
        dg.cells[c] = DetectionGrid::kSkeleton;
      else if (known_free[c])
        dg.cells[c] = DetectionGrid::kFree;
    }
    for (int c : meet_cells) dg.cells[c] = DetectionGrid::kMeet;
  }
  return out;
}

}  // namespace mineloop::robot
