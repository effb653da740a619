#include "robot/gvd_skeleton.hpp"

#include <algorithm>
#include <numbers>

namespace mineloop::robot::detection {
namespace {

constexpr double kPiGvd = std::numbers::pi;

/// Number of separate directions among the angles, a gap of more than `gap` [rad] separating them.
int directionClusters(std::vector<double>& angles, double gap) {
  if (angles.empty()) return 0;
  std::sort(angles.begin(), angles.end());
  int clusters = 0;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double next = k + 1 < angles.size() ? angles[k + 1] : angles.front() + 2.0 * kPiGvd;
    if (next - angles[k] > gap) ++clusters;
  }
  return std::max(clusters, 1);
}

/// The meet cells near the query (step 4's first part).
std::vector<int> meetCells(const Grid& g, const FeatureTransform& ft,
                           const std::vector<char>& skeleton, const Eigen::Vector2d& query,
                           const NodeDetectionSettings& s) {
  const double gap = s.direction_gap_deg * kPiGvd / 180.0;
  const int search = static_cast<int>(std::ceil(s.search_radius / g.res));
  const Eigen::Vector2i qc = g.cell(query);
  std::vector<int> out;
  std::vector<double> angles;
  for (int y = std::max(2, qc.y() - search); y < std::min(g.h - 2, qc.y() + search + 1); ++y) {
    for (int x = std::max(2, qc.x() - search); x < std::min(g.w - 2, qc.x() + search + 1); ++x) {
      const int c = g.index(x, y);
      if (!skeleton[c] || (g.centre(x, y) - query).norm() > s.search_radius) continue;
      angles.clear();
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int f = ft.feature[g.index(x + dx, y + dy)];
          if (f >= 0) angles.push_back(std::atan2(g.y(f) - y, g.x(f) - x));
        }
      }
      if (directionClusters(angles, gap) >= 3) out.push_back(c);
    }
  }
  return out;
}

/// Meet cells within two cells of each other are one meet point, at their mean.
std::vector<MeetPoint> groupCells(const Grid& g, const FeatureTransform& ft,
                                  const std::vector<int>& cells) {
  std::vector<MeetPoint> meets;
  std::vector<int> group(cells.size(), -1);
  int groups = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (group[i] >= 0) continue;
    std::vector<std::size_t> stack{i};
    group[i] = groups;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      sum += g.centre(g.x(cells[k]), g.y(cells[k]));
      ++n;
      for (std::size_t j = 0; j < cells.size(); ++j) {
        if (group[j] >= 0) continue;
        if (std::abs(g.x(cells[j]) - g.x(cells[k])) <= 2 &&
            std::abs(g.y(cells[j]) - g.y(cells[k])) <= 2) {
          group[j] = groups;
          stack.push_back(j);
        }
      }
    }
    ++groups;
    const Eigen::Vector2d p = sum / n;
    const Eigen::Vector2i pc = g.cell(p);
    meets.push_back({p, ft.dist[g.index(pc.x(), pc.y())]});
  }
  return meets;
}

}  // namespace

std::vector<char> gvdSkeleton(const Grid& g, const Occupancy& occ, const FeatureTransform& ft,
                              double min_clearance, double angle_deg) {
  const double cos_min = std::cos(angle_deg * kPiGvd / 180.0);
  std::vector<char> skeleton(g.cells(), 0);
  auto candidate = [&](int c) {
    return occ.known_free[c] && ft.feature[c] >= 0 && ft.dist[c] >= min_clearance;
  };
  for (int y = 0; y + 1 < g.h; ++y) {
    for (int x = 1; x + 1 < g.w; ++x) {
      const int c = g.index(x, y);
      if (!candidate(c)) continue;
      const Eigen::Vector2d a(g.x(ft.feature[c]) - x, g.y(ft.feature[c]) - y);
      for (const auto& [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {-1, 1}}) {
        const int q = g.index(x + dx, y + dy);
        if (ft.feature[q] < 0 || ft.feature[q] == ft.feature[c]) continue;
        const Eigen::Vector2d b(g.x(ft.feature[q]) - x, g.y(ft.feature[q]) - y);
        if (a.dot(b) < cos_min * a.norm() * b.norm()) {
          skeleton[c] = 1;
          if (candidate(q)) skeleton[q] = 1;
        }
      }
    }
  }
  return skeleton;
}

std::vector<double> skeletonCrossings(const Grid& g, const std::vector<char>& skeleton,
                                      const Eigen::Vector2d& centre, double rho) {
  std::vector<double> headings;
  const int samples = std::max(64, static_cast<int>(std::ceil(2.0 * kPiGvd * rho / (0.5 * g.res))));
  std::vector<char> on(samples, 0);
  for (int k = 0; k < samples; ++k) {
    const double a = 2.0 * kPiGvd * k / samples;
    const Eigen::Vector2i c = g.cell(centre + rho * Eigen::Vector2d(std::cos(a), std::sin(a)));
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
    headings.push_back(
        std::remainder(2.0 * kPiGvd * (i + 0.5 * (len - 1)) / samples, 2.0 * kPiGvd));
  }
  return headings;
}

std::vector<MeetPoint> meetPoints(const Grid& g, const FeatureTransform& ft,
                                  const std::vector<char>& skeleton, const Eigen::Vector2d& query,
                                  const NodeDetectionSettings& s, std::vector<int>& cells) {
  cells = meetCells(g, ft, skeleton, query, s);
  std::vector<MeetPoint> meets = groupCells(g, ft, cells);
  // A meet point is a branching of the skeleton: at least three branches cross a small
  // circle around it. Where a branch kinks past a pillar corner and a prop, three obstacle
  // directions can meet without a branching; such a point would pull the node off by metres.
  std::vector<MeetPoint> branching;
  for (const MeetPoint& m : meets) {
    if (skeletonCrossings(g, skeleton, m.p, s.branch_check_radius).size() >= 3)
      branching.push_back(m);
  }
  if (!branching.empty()) meets = std::move(branching);
  return meets;
}

}  // namespace mineloop::robot::detection
