#include "matcher/kdtree.hpp"

#include <xmmintrin.h>  // SSE: part of every x86-64 target

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <tuple>
#include <limits>
#include <nanoflann.hpp>

#include "matcher/delaunay_walk.hpp"

namespace mineloop::matcher {
namespace {

constexpr std::size_t kLeafSize = 10;  ///< nanoflann's leaf_max_size
constexpr int kStackDepth = 64;        ///< search stack on the call's own frame up to this depth
constexpr std::uint32_t kLanes = 4;    ///< floats in an SSE register
constexpr std::uint32_t kLeafGroups = (kLeafSize + kLanes - 1) / kLanes;

/// nanoflann's tree over single-precision points: the data (PCD floats, 5 cm voxels) carry no
/// more than that, and half the memory traffic.
template <int D>
struct FloatCloud {
  const std::vector<Eigen::Matrix<float, D, 1>>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
template <int D>
using NanoflannTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FloatCloud<D>>,
                                        FloatCloud<D>, D>;

}  // namespace

template <int D>
struct KdTree<D>::Impl {
  /// One node of nanoflann's tree, in preorder: an inner node's first child follows it.
  struct Node {
    float low = 0.0f, high = 0.0f;  ///< inner: nanoflann's divlow, divhigh
    std::uint32_t a = 0;            ///< inner: index of the second child; leaf: first group
    std::int32_t b = 0;             ///< inner: split dimension (>= 0); leaf: -1 - point count
    bool leaf() const { return b < 0; }
  };
  /// kLanes points of a leaf laid out by dimension (x x x x y y y y ...), so that one SSE
  /// operation serves four points, and their indices in `points`: in 3D one cache line.
  /// Unused lanes hold +inf: their distance is +inf, never below the best.
  struct Group {
    alignas(16) float c[D][kLanes];
    std::uint32_t index[kLanes];
  };
  /// A subtree whose visit waits for the nearer one (nanoflann's recursion, unrolled): its
  /// lower bound on the squared distance and the per-dimension terms of that bound.
  struct Pending {
    std::uint32_t node;
    float mindist;
    std::array<float, D> dists;
  };
  PointList<D> points;        ///< as given
  std::vector<std::uint32_t> slot_of;  ///< the slot of each point of `points`
  std::vector<Node> nodes;    ///< preorder
  std::vector<Group> groups;  ///< the points in leaf order (nanoflann's vAcc)
  /// Slot kLanes g + l (group g, lane l) in double precision, unless every point is a float
  /// widened (PCD data): then the group's floats are the points, exactly.
  PointList<D> slots_d;
  bool floats_exact = false;
  std::array<float, D> box_low{}, box_high{};  ///< nanoflann's root bounding box
  int depth = 0;                               ///< inner nodes on the longest root-leaf path
  /// 2D: the hinted query answered by a walk on the Delaunay graph when it can certify the
  /// answer (delaunay_walk.hpp), the same point the search below finds, in fewer steps.
  std::unique_ptr<DelaunayWalk> walk;

  template <class NfNode>
  void count(const NfNode* n, std::size_t& node_count, std::size_t& group_count) const;
  template <class NfNode>
  void flatten(const NfNode* n, const std::vector<Eigen::Matrix<float, D, 1>>& pf,
               const std::vector<unsigned>& order, std::size_t& group_at, int level);

  /// nanoflann's computeInitialDistances: the bound at the root and its terms.
  float rootBound(const std::array<float, D>& q, std::array<float, D>& dists) const {
    float mindist = 0.0f;
    for (int d = 0; d < D; ++d) {
      if (q[d] < box_low[d]) {
        dists[d] = (q[d] - box_low[d]) * (q[d] - box_low[d]);
        mindist += dists[d];
      }
      if (q[d] > box_high[d]) {
        dists[d] = (q[d] - box_high[d]) * (q[d] - box_high[d]);
        mindist += dists[d];
      }
    }
    return mindist;
  }
  /// Squared distances [m^2] of a group's four points, as nanoflann's L2_Simple_Adaptor sums
  /// them (0 + t0^2 + t1^2 + ..., in single precision, in this order).
  static __m128 groupDistances(const __m128 (&qv)[D], const Group& g) {
    __m128 t = _mm_sub_ps(qv[0], _mm_load_ps(g.c[0]));
    __m128 sum = _mm_mul_ps(t, t);  // 0 + t*t: the same value
    for (int d = 1; d < D; ++d) {
      t = _mm_sub_ps(qv[d], _mm_load_ps(g.c[d]));
      sum = _mm_add_ps(sum, _mm_mul_ps(t, t));
    }
    return sum;
  }

  /// With kCleared, the search also bounds the other points' distances (see nearestCleared).
  template <bool kCleared>
  std::uint32_t search(const std::array<float, D>& q, std::uint32_t hint, float guard,
                       float& others2, Pending* stack) const;
  std::pair<unsigned, double> nearest(const Point<D>& query, std::uint32_t hint, float guard,
                                      float* others2) const;
};

/// Nodes and leaf groups in nanoflann's subtree `n`, so that the flat arrays are sized once.
template <int D>
template <class NfNode>
void KdTree<D>::Impl::count(const NfNode* n, std::size_t& node_count,
                            std::size_t& group_count) const {
  ++node_count;
  if (n->child1 == nullptr && n->child2 == nullptr) {
    group_count += (n->node_type.lr.right - n->node_type.lr.left + kLanes - 1) / kLanes;
    return;
  }
  count(n->child1, node_count, group_count);
  count(n->child2, node_count, group_count);
}

/// Appends nanoflann's node `n` and its subtree to `nodes` (preorder) and writes its leaves'
/// points, in nanoflann's order (`order`: its vAcc), from group `group_at` on; `n` is at depth
/// `level`.
template <int D>
template <class NfNode>
void KdTree<D>::Impl::flatten(const NfNode* n, const std::vector<Eigen::Matrix<float, D, 1>>& pf,
                              const std::vector<unsigned>& order, std::size_t& group_at,
                              int level) {
  const std::size_t at = nodes.size();
  Node& node = nodes.emplace_back();
  if (n->child1 == nullptr && n->child2 == nullptr) {
    const std::size_t left = n->node_type.lr.left, count = n->node_type.lr.right - left;
    node.a = static_cast<std::uint32_t>(group_at);
    node.b = -1 - static_cast<std::int32_t>(count);
    for (std::size_t k = 0; k < count; k += kLanes, ++group_at) {
      Group& grp = groups[group_at];
      for (std::size_t l = 0; l < kLanes; ++l) {
        const unsigned i = k + l < count ? order[left + k + l] : order[left];
        for (int d = 0; d < D; ++d)
          grp.c[d][l] = k + l < count ? pf[i][d] : std::numeric_limits<float>::infinity();
        grp.index[l] = i;
        if (k + l < count) slot_of[i] = static_cast<std::uint32_t>(group_at * kLanes + l);
        if (!floats_exact) slots_d[group_at * kLanes + l] = points[i];
      }
    }
    depth = std::max(depth, level);
    return;
  }
  node.low = n->node_type.sub.divlow;
  node.high = n->node_type.sub.divhigh;
  node.b = n->node_type.sub.divfeat;
  flatten(n->child1, pf, order, group_at, level + 1);
  nodes[at].a = static_cast<std::uint32_t>(nodes.size());  // the second child comes next
  flatten(n->child2, pf, order, group_at, level + 1);
}

template <int D>
KdTree<D>::KdTree(PointList<D> points, bool walk) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.points = std::move(points);
  if (m.points.empty()) return;
  std::vector<Eigen::Matrix<float, D, 1>> pf(m.points.size());
  for (std::size_t k = 0; k < pf.size(); ++k) pf[k] = m.points[k].template cast<float>();
  const FloatCloud<D> cloud{&pf};
  // The constructor builds the index (nanoflann 1.4).
  const NanoflannTree<D> tree(D, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  std::size_t node_count = 0, group_count = 0, group_at = 0;
  m.count(tree.root_node, node_count, group_count);
  m.nodes.reserve(node_count);
  m.groups.resize(group_count);
  m.floats_exact = std::all_of(m.points.begin(), m.points.end(), [](const Point<D>& p) {
    return p.allFinite() && p.template cast<float>().template cast<double>() == p;
  });
  if (!m.floats_exact) m.slots_d.resize(group_count * kLanes);
  m.slot_of.assign(m.points.size(), std::numeric_limits<std::uint32_t>::max());
  m.flatten(tree.root_node, pf, tree.vAcc, group_at, 0);
  for (int d = 0; d < D; ++d) {
    m.box_low[d] = tree.root_bbox[d].low;
    m.box_high[d] = tree.root_bbox[d].high;
  }
  if constexpr (D == 2)
    if (walk) m.walk = std::make_unique<DelaunayWalk>(pf);
}

template <int D>
KdTree<D>::~KdTree() = default;
template <int D>
KdTree<D>::KdTree(KdTree&&) noexcept = default;
template <int D>
KdTree<D>& KdTree<D>::operator=(KdTree&&) noexcept = default;
template <int D>
const PointList<D>& KdTree<D>::points() const {
  return impl_->points;
}

/// nanoflann's findNeighbors with a KNNResultSet of one (eps 0): the same float operations in
/// the same order, so the same nodes are visited and the same point is found. Its recursion
/// decides the far child's bound before the near child is searched, and that bound does not
/// depend on the near child's search, so the far child is pushed before descending and tested
/// against the best distance when popped, as the recursion tests it on the way back. A leaf's
/// point replaces the best when strictly nearer, so of equally near points the first in
/// nanoflann's order stays. Returns the slot found, or UINT32_MAX when no distance was below
/// FLT_MAX (nanoflann then leaves the index it was given).
///
/// With a hint (a slot), the best starts at the hinted point's distance instead of FLT_MAX.
/// Every subtree holding a point at the least distance m* still has a bound <= m* <= that
/// start, so it is still visited, in the same order; only subtrees that cannot hold a point
/// nearer than the hint are skipped. Until a point is met, one at exactly the start distance
/// also replaces the hint, so ties go to the point the unbounded search meets first.
///
/// With kCleared, subtrees are visited while their bound is within `guard` of the best
/// distance rather than at most the best (a superset of the visits, in the same order, so the
/// same point is found), and `others2` is the least of the distances met other than the
/// point found and of the bounds of the subtrees left out: no other point is nearer.
template <int D>
template <bool kCleared>
std::uint32_t KdTree<D>::Impl::search(const std::array<float, D>& q, std::uint32_t hint,
                                      float guard, float& others2, Pending* stack) const {
  std::array<float, D> dists{};
  float mindist = rootBound(q, dists);
  __m128 qv[D];
  for (int d = 0; d < D; ++d) qv[d] = _mm_set1_ps(q[d]);
  float best = std::numeric_limits<float>::max();  // KNNResultSet::init
  std::uint32_t found = std::numeric_limits<std::uint32_t>::max();
  bool met = true;  // whether `found` was met by this search
  if (hint < groups.size() * kLanes) {
    alignas(16) float lane[kLanes];
    _mm_store_ps(lane, groupDistances(qv, groups[hint / kLanes]));  // as its leaf computes it
    if (lane[hint % kLanes] < best) {
      best = lane[hint % kLanes];
      found = hint;
      met = false;
    }
  }
  // The visiting limit: the best, or with kCleared the best widened by the guard.
  const auto limitOf = [guard](float b) {
    if constexpr (!kCleared) return b;
    const float r = std::sqrt(b) + guard;
    return b < std::numeric_limits<float>::max() ? r * r : b;
  };
  float limit = limitOf(best);
  float second = std::numeric_limits<float>::infinity();  // kCleared: least other distance met
  int top = 0;
  std::uint32_t at = 0;
  for (;;) {
    while (!nodes[at].leaf()) {
      const Node& n = nodes[at];
      const int f = n.b;
      const float val = q[f];
      Pending& far = stack[top++];
      float cut;
      if ((val - n.low) + (val - n.high) < 0) {
        far.node = n.a;
        cut = (val - n.high) * (val - n.high);
        ++at;
      } else {
        far.node = at + 1;
        cut = (val - n.low) * (val - n.low);
        at = n.a;
      }
      far.mindist = mindist + cut - dists[f];
      far.dists = dists;
      far.dists[f] = cut;
    }
    const Node& leaf = nodes[at];
    const auto count = static_cast<std::uint32_t>(-1 - leaf.b);
    __m128 dist[kLeafGroups];
    __m128 least = _mm_set1_ps(std::numeric_limits<float>::infinity());
    const std::uint32_t used = (count + kLanes - 1) / kLanes;
    for (std::uint32_t g = 0; g < used; ++g) {
      const __m128 sum = groupDistances(qv, groups[leaf.a + g]);
      dist[g] = sum;
      least = _mm_min_ps(least, sum);
    }
    least = _mm_min_ps(least, _mm_movehl_ps(least, least));
    least = _mm_min_ss(least, _mm_shuffle_ps(least, least, 1));
    const float m = _mm_cvtss_f32(least);
    if (m < best || (!met && m == best)) {
      if constexpr (kCleared)
        if (met) second = std::min(second, best);  // the point found so far is now another
      best = m;
      met = true;
      const __m128 mv = _mm_set1_ps(m);
      std::uint32_t g = 0;
      int lanes = 0;
      while ((lanes = _mm_movemask_ps(_mm_cmpeq_ps(dist[g], mv))) == 0) ++g;
      const int lane = std::countr_zero(static_cast<unsigned>(lanes));
      found = (leaf.a + g) * kLanes + static_cast<std::uint32_t>(lane);
      if constexpr (kCleared) {
        // The leaf's other points: its least distance once the point found is left out.
        alignas(16) float d[kLanes];
        _mm_store_ps(d, dist[g]);
        d[lane] = std::numeric_limits<float>::infinity();
        dist[g] = _mm_load_ps(d);
        __m128 rest = _mm_set1_ps(std::numeric_limits<float>::infinity());
        for (std::uint32_t k = 0; k < used; ++k) rest = _mm_min_ps(rest, dist[k]);
        rest = _mm_min_ps(rest, _mm_movehl_ps(rest, rest));
        rest = _mm_min_ss(rest, _mm_shuffle_ps(rest, rest, 1));
        second = std::min(second, _mm_cvtss_f32(rest));
        limit = limitOf(best);
      } else {
        limit = best;
      }
    } else if constexpr (kCleared) {
      second = std::min(second, m);
    }
    for (;;) {
      if (top == 0) {
        if constexpr (kCleared) others2 = met ? second : best;  // unmet hint: no clearance
        return found;
      }
      const Pending& p = stack[--top];
      if constexpr (kCleared)
        if (p.mindist > limit) second = std::min(second, p.mindist);  // left out
      if (p.mindist <= limit) {
        at = p.node;
        mindist = p.mindist;
        dists = p.dists;
        break;
      }
    }
  }
}

template <int D>
std::pair<unsigned, double> KdTree<D>::Impl::nearest(const Point<D>& query, std::uint32_t hint,
                                                     float guard, float* others2) const {
  if (nodes.empty()) return {0u, std::numeric_limits<double>::infinity()};
  std::array<float, D> q;
  for (int d = 0; d < D; ++d) q[d] = static_cast<float>(query[d]);
  float unused = 0.0f;
  std::vector<Pending> deep;
  Pending shallow[kStackDepth];
  Pending* stack = shallow;
  if (depth >= kStackDepth) {
    deep.resize(static_cast<std::size_t>(depth) + 1);
    stack = deep.data();
  }
  const std::uint32_t slot = others2 ? search<true>(q, hint, guard, *others2, stack)
                                     : search<false>(q, hint, guard, unused, stack);
  if (slot == std::numeric_limits<std::uint32_t>::max())
    return {0u, (points[0] - query).squaredNorm()};
  // The exact squared distance to the point found, in double precision.
  const auto& grp = groups[slot / kLanes];
  const std::uint32_t lane = slot % kLanes;
  if (!floats_exact) return {grp.index[lane], (slots_d[slot] - query).squaredNorm()};
  Point<D> p;
  for (int d = 0; d < D; ++d) p[d] = grp.c[d][lane];  // the point itself, exactly
  return {grp.index[lane], (p - query).squaredNorm()};
}

template <int D>
std::pair<unsigned, double> KdTree<D>::nearest(const Point<D>& query) const {
  return impl_->nearest(query, std::numeric_limits<std::uint32_t>::max(), 0.0f, nullptr);
}

template <int D>
std::pair<unsigned, double> KdTree<D>::nearest(const Point<D>& query, unsigned hint) const {
  const Impl& m = *impl_;
  if constexpr (D == 2) {
    if (m.walk) {  // it declines a hint out of range
      const std::uint32_t i = m.walk->nearest(query.template cast<float>(), hint);
      // The point the search finds; its distance as the search computes it (the point is its
      // single-precision copy exactly, or the double one kept beside it).
      if (i != DelaunayWalk::kNone) return {i, (m.points[i] - query).squaredNorm()};
    }
  }
  return m.nearest(query,
                   hint < m.slot_of.size() ? m.slot_of[hint]
                                           : std::numeric_limits<std::uint32_t>::max(),
                   0.0f, nullptr);
}

template <int D>
typename KdTree<D>::Cleared KdTree<D>::nearestCleared(const Point<D>& query, unsigned hint,
                                                      float guard) const {
  const Impl& m = *impl_;
  Cleared c;
  c.others2 = std::numeric_limits<float>::infinity();
  std::tie(c.index, c.squared_distance) =
      m.nearest(query,
                hint < m.slot_of.size() ? m.slot_of[hint]
                                        : std::numeric_limits<std::uint32_t>::max(),
                guard, &c.others2);
  return c;
}

template class KdTree<2>;
template class KdTree<3>;

}  // namespace mineloop::matcher
