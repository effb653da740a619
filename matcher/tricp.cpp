#include "matcher/tricp.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace mineloop::matcher {

// ---- pieces -------------------------------------------------------------------------------

const char* toString(IcpStatus status) {
  switch (status) {
    case IcpStatus::kConverged:
      return "converged";
    case IcpStatus::kMaxIterations:
      return "max_iterations";
    case IcpStatus::kEmptySource:
      return "empty_source";
    case IcpStatus::kEmptyTarget:
      return "empty_target";
    case IcpStatus::kTooFewPoints:
      return "too_few_points";
    case IcpStatus::kDegenerate:
      return "degenerate";
    case IcpStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

OverlapEstimate estimateOverlap(const std::vector<double>& sorted, double lambda,
                                double min_overlap) {
  OverlapEstimate best;
  const std::size_t K = sorted.size();
  if (K == 0) return best;
  const std::size_t k_min = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(std::clamp(min_overlap, 0.0, 1.0) * K)));
  best.psi = std::numeric_limits<double>::infinity();
  double sum = 0.0;  // S_k: the cumulative sum of the k smallest squared residuals
  for (std::size_t k = 1; k <= K; ++k) {
    sum += sorted[k - 1];
    if (k < k_min) continue;
    const double xi = static_cast<double>(k) / K;
    const double mse = sum / k;
    const double psi = mse * std::pow(xi, -(1.0 + lambda));  // eq. (1)
    if (psi <= best.psi) best = {xi, mse, k, psi};
  }
  return best;
}

template <int D>
bool fitRigid(const PointList<D>& src, const PointList<D>& dst, Rigid<D>& T_dst_src) {
  const std::size_t n = src.size();
  if (n < 2 || dst.size() != n) return false;
  Point<D> cs = Point<D>::Zero(), cd = Point<D>::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    cs += src[k];
    cd += dst[k];
  }
  cs /= static_cast<double>(n);
  cd /= static_cast<double>(n);
  Eigen::Matrix<double, D, D> H = Eigen::Matrix<double, D, D>::Zero(),
                              S = Eigen::Matrix<double, D, D>::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Point<D> a = src[k] - cs;
    H += a * (dst[k] - cd).transpose();
    S += a * a.transpose();
  }
  // Collinear (or coincident) source points: the second largest spread vanishes.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> spread(S);
  const auto ev = spread.eigenvalues();  // ascending
  if (!(ev(D - 1) > 0.0) || ev(D - 2) <= 1e-10 * ev(D - 1)) return false;
  const Eigen::JacobiSVD<Eigen::Matrix<double, D, D>> svd(
      H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix<double, D, D> fix = Eigen::Matrix<double, D, D>::Identity();
  fix(D - 1, D - 1) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix<double, D, D> R = svd.matrixV() * fix * svd.matrixU().transpose();
  T_dst_src = Rigid<D>::Identity();
  T_dst_src.linear() = R;
  T_dst_src.translation() = cd - R * cs;
  return R.allFinite() && T_dst_src.translation().allFinite();
}

// ---- TrICP --------------------------------------------------------------------------------

constexpr std::size_t kParallelPoints = 8192;  ///< clouds this large query in parallel

namespace {

/// How far [m] past a closest point its search looks, so that the point can be kept while
/// the source point moves less than about half of that (ClosestPoints below).
template <int D>
constexpr float kGuard = 0.005f;
/// [m] what single precision can move a distance by in a mine-sized frame (coordinates of
/// tens of metres rounded to floats, the tree's sums rounded): the clearance a search reports
/// is trusted only this much less.
constexpr double kFloatSlack = 1e-5;
/// [m] how much nearer than any other point a kept closest point must stay, far above
/// kFloatSlack, so that the tree's own single-precision search would find it too.
constexpr double kKeepMargin = 1e-4;

/// The closest points of one alignment's source points, iteration after iteration. A
/// search at x finds the nearest point p and a clearance c: no other point is nearer to x than
/// c. While the moved source point y stays within delta = |y - x| of x, every other point is at
/// least c - delta from y (the triangle inequality), so p is still the nearest, and alone, if
/// |y - p| < c - delta: it is kept without a search. The tree would have found the same
/// point, so the result is the same, to the bit.
template <int D>
class ClosestPoints {
 public:
  /// Source point j is the j-th queried; its state is kept by j, so that it is read in the
  /// order of the queries.
  explicit ClosestPoints(std::size_t n) : at_(n), clearance_(n, 0.0), previous_(n, 0) {}
  std::pair<unsigned, double> find(const KdTree<D>& target, const Point<D>& y, std::size_t j,
                                   bool have_previous) {
    const unsigned previous = previous_[j];
    if constexpr (D == 2) {
      // In 2D a search is cheap (a small tree) and points move centimetres an iteration
      // against a map's 10 cm spacing: the last point only bounds the search.
      const auto found = have_previous ? target.nearest(y, previous) : target.nearest(y);
      previous_[j] = found.first;
      return found;
    }
    if (have_previous && clearance_[j] > 0.0) {
      const double d2 = (target.points()[previous] - y).squaredNorm();
      if (std::sqrt(d2) + (y - at_[j]).norm() + kKeepMargin < clearance_[j])
        return {previous, d2};
    }
    const auto c = target.nearestCleared(y, have_previous ? previous : ~0u, kGuard<D>);
    at_[j] = y;
    clearance_[j] = std::isfinite(c.others2)
                        ? std::sqrt(static_cast<double>(c.others2)) - kFloatSlack
                        : std::numeric_limits<double>::infinity();
    previous_[j] = c.index;
    return {c.index, c.squared_distance};
  }

 private:
  PointList<D> at_;                ///< where each point's last search was made [m]
  std::vector<double> clearance_;  ///< [m] and the clearance it found there
  std::vector<unsigned> previous_; ///< and its closest point now
};

}  // namespace

namespace {

/// A source point's squared residual [m^2] beside its index, so that selecting the xi K
/// smallest reads one array rather than gathering through an index list.
struct Ranked {
  double d2;
  std::size_t k;
};
/// By residual, then by index: a total order, so the trimmed set is unique, and the same
/// comparisons as ordering indices by their residuals, so std::nth_element leaves the same
/// permutation (and the sums below add in the same order).
bool rankedLess(const Ranked& a, const Ranked& b) {
  return a.d2 != b.d2 ? a.d2 < b.d2 : a.k < b.k;
}

}  // namespace

/// xi, MSE and pair count re-estimated from the residuals at the final transform.
template <int D>
void reestimate(TrimmedIcpResult<D>& r, std::vector<double> residuals,
                const TrimmedIcpSettings& s) {
  std::sort(residuals.begin(), residuals.end());
  const OverlapEstimate e = estimateOverlap(residuals, s.lambda, s.min_overlap);
  r.xi = e.xi;
  r.mse = e.mse;
  r.pairs = e.count;
}

template <int D>
TrimmedIcpResult<D> trimmedIcp(const PointList<D>& source, const KdTree<D>& target,
                               const Rigid<D>& T_init, const TrimmedIcpSettings& s,
                               Correspondences* final,
                               const std::vector<std::uint32_t>* query_order) {
  if (final) *final = {};
  TrimmedIcpResult<D> r;
  r.T_target_source = T_init;
  if (source.empty()) return r;  // kEmptySource
  if (target.empty()) {
    r.status = IcpStatus::kEmptyTarget;
    return r;
  }
  if (source.size() < static_cast<std::size_t>(D + 1)) {
    r.status = IcpStatus::kTooFewPoints;
    return r;
  }
  const bool finite =
      T_init.matrix().allFinite() &&
      std::all_of(source.begin(), source.end(), [](const Point<D>& p) { return p.allFinite(); });
  if (!finite) {
    r.status = IcpStatus::kNonFinite;
    return r;
  }
  const std::size_t K = source.size();
  // The order the closest points are queried in (any order gives the same results).
  const std::uint32_t* by_place =
      query_order && query_order->size() == K ? query_order->data() : nullptr;
  std::vector<double> d2(K);
  std::vector<unsigned> nn(K);
  std::vector<Ranked> order(K);
  PointList<D> sel_src, sel_dst;
  ClosestPoints<D> closest_points(K);
  // The source in the order of the queries, read straight through every iteration.
  PointList<D> placed;
  if (by_place) {
    placed.resize(K);
    for (std::size_t j = 0; j < K; ++j) placed[j] = source[by_place[j]];
  }
  const PointList<D>& queried = by_place ? placed : source;
  Rigid<D> T = T_init;
  double xi = s.fixed_overlap > 0.0 ? std::min(1.0, s.fixed_overlap) : 0.0;
  double prev_mse = std::numeric_limits<double>::infinity();
  r.status = IcpStatus::kMaxIterations;
  for (int it = 0; it <= s.max_iterations; ++it) {
    // Closest points of the moved source (Chetverikov et al., step 1). Each point's query is
    // independent, so they are made in a spatially coherent order, and large clouds are
    // split over threads, with the same result.
    auto closest = [&](std::size_t lo, std::size_t hi) {
      for (std::size_t j = lo; j < hi; ++j) {
        const std::size_t k = by_place ? by_place[j] : j;
        // From the second iteration on, the last closest point is kept, or bounds the search.
        const auto [i, d] = closest_points.find(target, T * queried[j], j, it > 0);
        nn[k] = i;
        d2[k] = d;
      }
    };
    if (K >= kParallelPoints) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, K, kParallelPoints / 2),
                        [&](const auto& r) { closest(r.begin(), r.end()); });
    } else {
      closest(0, K);
    }
    if (xi <= 0.0) {
      std::vector<double> sorted = d2;
      std::sort(sorted.begin(), sorted.end());
      xi = estimateOverlap(sorted, s.lambda, s.min_overlap).xi;
    }
    // The xi K smallest residuals (step 2) and their trimmed MSE.
    const std::size_t n = std::clamp<std::size_t>(static_cast<std::size_t>(std::llround(xi * K)),
                                                  static_cast<std::size_t>(D + 1), K);
    for (std::size_t k = 0; k < K; ++k) order[k] = {d2[k], k};
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n - 1), order.end(),
                     rankedLess);
    double sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) sum += order[k].d2;
    const double mse = sum / n;
    r.xi = xi;
    r.pairs = n;
    r.mse = mse;
    r.T_target_source = T;
    // Convergence (step 3): small trimmed MSE or too little relative change.
    if (mse <= s.mse_floor ||
        (std::isfinite(prev_mse) && std::abs(prev_mse - mse) <= s.relative_tolerance * prev_mse)) {
      r.status = IcpStatus::kConverged;
      break;
    }
    if (it == s.max_iterations) break;
    // Optimal motion for the trimmed pairs (step 4) and the update (step 5).
    sel_src.resize(n);
    sel_dst.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      sel_src[k] = T * source[order[k].k];  // as moved for the queries, to the bit
      sel_dst[k] = target.points()[nn[order[k].k]];
    }
    Rigid<D> dT;
    if (!fitRigid<D>(sel_src, sel_dst, dT)) {
      r.status = IcpStatus::kDegenerate;
      break;
    }
    T = dT * T;
    prev_mse = mse;
    ++r.iterations;
  }
  // d2 and nn now hold the correspondences at r.T_target_source: the last iteration computed
  // them there, and every way out of the loop leaves T unchanged after that.
  r.converged = r.status == IcpStatus::kConverged;
  if (r.ok() && s.reestimate_at_end && s.fixed_overlap <= 0.0) reestimate(r, d2, s);
  if (final) *final = {std::move(nn), std::move(d2)};
  return r;
}

template <int D>
TrimmedIcpResult<D> trimmedIcpReestimating(const PointList<D>& source, const KdTree<D>& target,
                                           const Rigid<D>& T_init, const TrimmedIcpSettings& s,
                                           int max_outer, double xi_tolerance,
                                           Correspondences* final,
                                           const std::vector<std::uint32_t>* query_order) {
  TrimmedIcpSettings inner = s;
  inner.reestimate_at_end = false;
  TrimmedIcpResult<D> r;
  Correspondences at_end;
  Rigid<D> T = T_init;
  int iterations = 0;
  for (int outer = 1; outer <= std::max(1, max_outer); ++outer) {
    // xi estimated at its first iteration
    r = trimmedIcp<D>(source, target, T, inner, &at_end, query_order);
    iterations += r.iterations;
    r.iterations = iterations;
    r.outer_iterations = outer;
    if (!r.ok()) break;
    const double xi_used = r.xi;
    reestimate(r, at_end.squared_distance, s);
    if (std::abs(r.xi - xi_used) < xi_tolerance || s.fixed_overlap > 0.0) break;
    T = r.T_target_source;
  }
  if (final) *final = std::move(at_end);
  return r;
}

template bool fitRigid<2>(const PointList<2>&, const PointList<2>&, Rigid<2>&);
template bool fitRigid<3>(const PointList<3>&, const PointList<3>&, Rigid<3>&);
using Order = std::vector<std::uint32_t>;
template TrimmedIcpResult<2> trimmedIcp<2>(const PointList<2>&, const KdTree<2>&, const Rigid<2>&,
                                           const TrimmedIcpSettings&, Correspondences*,
                                           const Order*);
template TrimmedIcpResult<3> trimmedIcp<3>(const PointList<3>&, const KdTree<3>&, const Rigid<3>&,
                                           const TrimmedIcpSettings&, Correspondences*,
                                           const Order*);
template TrimmedIcpResult<2> trimmedIcpReestimating<2>(const PointList<2>&, const KdTree<2>&,
                                                       const Rigid<2>&, const TrimmedIcpSettings&,
                                                       int, double, Correspondences*, const Order*);
template TrimmedIcpResult<3> trimmedIcpReestimating<3>(const PointList<3>&, const KdTree<3>&,
                                                       const Rigid<3>&, const TrimmedIcpSettings&,
                                                       int, double, Correspondences*, const Order*);

}  // namespace mineloop::matcher
