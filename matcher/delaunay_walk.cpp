#include "matcher/delaunay_walk.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <numeric>
#include <utility>

namespace mineloop::matcher {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;

constexpr int kMaxSteps = 32;   ///< a longer descent declines: the tree is then faster
constexpr float kTiny = 1e-20f; ///< [m^2] below any distance between distinct points here

/// Squared distance [m^2] in single precision, as the k-d tree sums it (t0^2, then + t1^2).
float squaredDistance(const Eigen::Vector2f& q, float x, float y) {
  const float t0 = q.x() - x, t1 = q.y() - y;
  return t0 * t0 + t1 * t1;
}

/// The Delaunay edges (a, b) of the points `sites` (indices into `points`, no two at the same
/// coordinates). CGAL's exact predicates make it a true Delaunay triangulation of these
/// coordinates. Empty when the points span no triangle.
std::vector<std::pair<std::uint32_t, std::uint32_t>> delaunayEdges(
    const std::vector<Eigen::Vector2f>& points, const std::vector<std::uint32_t>& site_indices) {
  std::vector<std::pair<K::Point_2, std::uint32_t>> sites;
  for (const std::uint32_t k : site_indices)
    sites.emplace_back(K::Point_2(points[k].x(), points[k].y()), k);
  const Delaunay dt(sites.begin(), sites.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  if (dt.dimension() < 2) return edges;
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const auto& face = e->first;
    edges.emplace_back(face->vertex(Delaunay::cw(e->second))->info(),
                       face->vertex(Delaunay::ccw(e->second))->info());
  }
  return edges;
}

}  // namespace

DelaunayWalk::DelaunayWalk(const std::vector<Eigen::Vector2f>& points) : points_(points) {
  const std::size_t n = points_.size();
  if (n < 3 || !std::all_of(points_.begin(), points_.end(),
                            [](const Eigen::Vector2f& p) { return p.allFinite(); }))
    return;
  // Points with the same coordinates: each is marked, and the first of them is the site.
  std::vector<std::uint32_t> by_place(n), sites;
  std::iota(by_place.begin(), by_place.end(), 0u);
  const auto place = [&](std::uint32_t k) { return std::pair(points_[k].x(), points_[k].y()); };
  std::sort(by_place.begin(), by_place.end(), [&](std::uint32_t a, std::uint32_t b) {
    return place(a) != place(b) ? place(a) < place(b) : a < b;
  });
  shared_.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const bool same = k > 0 && place(by_place[k]) == place(by_place[k - 1]);
    if (same) shared_[by_place[k]] = shared_[by_place[k - 1]] = 1;
    if (!same) sites.push_back(by_place[k]);
  }
  const auto edges = delaunayEdges(points_, sites);
  if (edges.empty()) return;
  // Adjacency in compressed rows, each point's neighbours by index.
  first_.assign(n + 1, 0);
  for (const auto& [a, b] : edges) {
    ++first_[a + 1];
    ++first_[b + 1];
  }
  std::partial_sum(first_.begin(), first_.end(), first_.begin());
  std::vector<std::uint32_t> at(first_.begin(), first_.end() - 1), adjacent(first_.back());
  for (const auto& [a, b] : edges) {
    adjacent[at[a]++] = b;
    adjacent[at[b]++] = a;
  }
  neighbours_.reserve(adjacent.size());
  for (std::size_t k = 0; k < n; ++k) {
    std::sort(adjacent.begin() + first_[k], adjacent.begin() + first_[k + 1]);
    for (std::uint32_t e = first_[k]; e < first_[k + 1]; ++e)
      neighbours_.push_back({points_[adjacent[e]].x(), points_[adjacent[e]].y(), adjacent[e]});
  }
}

std::uint32_t DelaunayWalk::nearest(const Eigen::Vector2f& q, std::uint32_t start) const {
  // A start that is not a site (a repeated point) has no neighbours, and is marked shared.
  if (first_.empty() || start >= shared_.size() || shared_[start]) return kNone;
  std::uint32_t v = start;
  float dv = squaredDistance(q, points_[v].x(), points_[v].y());
  for (int step = 0; step < kMaxSteps; ++step) {
    float least = std::numeric_limits<float>::infinity();
    std::uint32_t next = kNone;
    for (std::uint32_t e = first_[v]; e < first_[v + 1]; ++e) {
      const Neighbour& u = neighbours_[e];
      const float d = squaredDistance(q, u.x, u.y);
      if (d < least) {
        least = d;
        next = u.index;
      }
    }
    if (least < dv) {  // (a): descend
      v = next;
      dv = least;
      continue;
    }
    // (a) and (b): v is the nearest point and every other is at least `least` away.
    return !shared_[v] && least > dv * (1.0f + kMargin) + kTiny ? v : kNone;
  }
  return kNone;
}

}  // namespace mineloop::matcher
