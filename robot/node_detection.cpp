#include "robot/node_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "robot/detection_grid.hpp"
#include "robot/gvd_skeleton.hpp"

namespace mineloop::robot {
namespace {

using detection::FeatureTransform;
using detection::Grid;
using detection::MeetPoint;
using detection::Occupancy;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Step 6: the clearance at a point, the nearest sensed return around its nearest occupied
/// cell [m].
double clearance(const Grid& g, const Occupancy& occ, const FeatureTransform& ft,
                 const Eigen::Vector2d& p) {
  const Eigen::Vector2i pc = g.cell(p);
  if (!g.inside(pc.x(), pc.y())) return kInf;
  const int f = ft.feature[g.index(pc.x(), pc.y())];
  if (f < 0) return kInf;
  double best = kInf;
  for (int dy = -3; dy <= 3; ++dy) {
    for (int dx = -3; dx <= 3; ++dx) {
      const int x = g.x(f) + dx, y = g.y(f) + dy;
      if (!g.inside(x, y) || !occ.occupied[g.index(x, y)]) continue;
      const int c = g.index(x, y);
      best = std::min(best, (occ.point_sum[c] / occ.hits[c] - p).norm());
    }
  }
  return best;
}

/// Step 4, the node of the meet points: those with overlapping clearance disks are one node; the
/// node is the cluster whose mean is nearest the query. Returns the spread of its meet points [m].
double nodeOfMeets(const std::vector<MeetPoint>& meets, const Eigen::Vector2d& query,
                   NodeDetection& out) {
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
  double spread = 0.0;
  for (std::size_t j = 0; j < meets.size(); ++j) {
    if (root(static_cast<int>(j)) == best_root)
      spread = std::max(spread, (meets[j].p - out.position).norm());
  }
  out.found = true;
  return spread;
}

/// Step 4 without meet points: the skeleton point nearest the query (a bend or the end of a
/// dead end).
void nodeOfSkeleton(const Grid& g, const std::vector<char>& skeleton, const Eigen::Vector2d& query,
                    double search_radius, NodeDetection& out) {
  const int search = static_cast<int>(std::ceil(search_radius / g.res));
  const Eigen::Vector2i qc = g.cell(query);
  double best = kInf;
  for (int y = std::max(0, qc.y() - search); y < std::min(g.h, qc.y() + search + 1); ++y) {
    for (int x = std::max(0, qc.x() - search); x < std::min(g.w, qc.x() + search + 1); ++x) {
      if (!skeleton[g.index(x, y)]) continue;
      const double d = (g.centre(x, y) - query).norm();
      if (d < best && d <= search_radius) {
        best = d;
        out.position = g.centre(x, y);
      }
    }
  }
  out.found = best < kInf;
}

/// Step 5: GVD branches crossing circles around the node. A branch must cross at least two of
/// three concentric circles (radius rho, rho + 0.5, rho + 1 [m]) at about the same heading, so
/// that a stray skeleton spur (a crib's shadow) or one gap in a branch does not change the
/// degree. Returns the branches' headings [rad], ascending.
std::vector<double> branchHeadings(const Grid& g, const std::vector<char>& skeleton,
                                   const Eigen::Vector2d& node, double rho) {
  std::vector<std::pair<double, int>> all;  // heading, circle
  for (int ring = 0; ring < 3; ++ring) {
    for (double h : detection::skeletonCrossings(g, skeleton, node, rho + 0.5 * ring))
      all.emplace_back(h, ring);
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
  std::vector<double> headings;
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
    headings.push_back(std::atan2(sy, sx));
  }
  std::sort(headings.begin(), headings.end());
  return headings;
}

DetectionGrid classifiedGrid(const Grid& g, const Occupancy& occ, const std::vector<char>& skeleton,
                             const std::vector<int>& meets) {
  DetectionGrid dg;
  dg.width = g.w;
  dg.height = g.h;
  dg.resolution = g.res;
  dg.origin = g.lo;
  dg.cells.assign(g.cells(), DetectionGrid::kUnknown);
  for (std::size_t c = 0; c < g.cells(); ++c) {
    if (occ.occupied[c])
      dg.cells[c] = DetectionGrid::kOccupied;
    else if (skeleton[c])
      dg.cells[c] = DetectionGrid::kSkeleton;
    else if (occ.known_free[c])
      dg.cells[c] = DetectionGrid::kFree;
  }
  for (int c : meets) dg.cells[c] = DetectionGrid::kMeet;
  return dg;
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
  Grid g;
  g.res = s.resolution;
  g.w = g.h = static_cast<int>(std::ceil(2.0 * s.half_extent / s.resolution));
  g.lo = query - Eigen::Vector2d::Constant(s.half_extent);
  // The steps of robot/README.md, "Node detection": 1. occupancy, 2. feature transform,
  // 3. skeleton, 4. meet points and the node they make, 5. degree, 6. radius.
  const Occupancy occ = detection::occupancy(map, g, s.occupied_ratio);
  const FeatureTransform ft = detection::featureTransform(occ.occupied, g);
  const std::vector<char> skeleton =
      detection::gvdSkeleton(g, occ, ft, s.min_clearance, s.skeleton_angle_deg);
  std::vector<int> meet_cells;
  const std::vector<MeetPoint> meets = detection::meetPoints(g, ft, skeleton, query, s, meet_cells);
  NodeDetection out;
  double spread = 0.0;
  if (!meets.empty())
    spread = nodeOfMeets(meets, query, out);
  else
    nodeOfSkeleton(g, skeleton, query, s.search_radius, out);
  if (!out.found) return out;
  out.radius = clearance(g, occ, ft, out.position);
  out.circle_radius = s.circle_factor * out.radius + spread;
  out.headings = branchHeadings(g, skeleton, out.position, out.circle_radius);
  out.degree = static_cast<int>(out.headings.size());
  out.coverage = angularCoverage(map.points(), out.position, s.coverage_range, s.coverage_bins);
  if (s.keep_grid) out.grid = classifiedGrid(g, occ, skeleton, meet_cells);
  return out;
}

}  // namespace mineloop::robot
