#pragma once
/// Trimmed ICP (Chetverikov, Svirko, Stepanov and Krsek, 2002), one implementation for 2D and
/// 3D, as the paper uses it (Sec. 3.2 and 3.3): nearest neighbours from a k-d tree built once
/// per point set; at every iteration only the xi K source points with the smallest squared
/// distances are used for the closed-form rigid fit; xi is chosen by minimising
/// psi(xi) = MSE(xi) xi^-(1 + lambda) (the paper's eq. 1) over the sorted residuals.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "matcher/kdtree.hpp"

namespace mineloop::matcher {

template <int D>
using Rigid = Eigen::Transform<double, D, Eigen::Isometry>;

struct TrimmedIcpSettings {
  double lambda = 2.0;         ///< psi's exponent (eq. 1): 2 in 2D, 1.5 in 3D (Sec. 4.3, 4.4)
  double min_overlap = 0.4;    ///< xi is searched in [min_overlap, 1] (Chetverikov et al.)
  double fixed_overlap = 0.0;  ///< > 0: use this xi instead of estimating it
  int max_iterations = 100;
  double relative_tolerance = 1e-6;  ///< converged when the trimmed MSE falls by less than this
                                     ///< fraction in one iteration
  double mse_floor = 1e-12;          ///< [m^2] converged when the trimmed MSE is below this
  bool reestimate_at_end = true;     ///< report xi and MSE re-estimated at the final alignment
};

enum class IcpStatus {
  kConverged,
  kMaxIterations,  ///< ran to the cap; the alignment is the last one
  kEmptySource,
  kEmptyTarget,
  kTooFewPoints,  ///< fewer source points than a rigid fit needs
  kDegenerate,    ///< the trimmed source points are (nearly) collinear: no unique fit
  kNonFinite,     ///< a point or the initial transform is not finite
};

/// A short name of the status, for files.
const char* toString(IcpStatus status);

template <int D>
struct TrimmedIcpResult {
  IcpStatus status = IcpStatus::kEmptySource;
  bool converged = false;  ///< status == kConverged
  int iterations = 0;      ///< inner iterations (summed over outer rounds)
  int outer_iterations = 0;
  double xi = 0.0;        ///< overlap ratio used (re-estimated at the end if asked)
  double mse = 0.0;       ///< [m^2] trimmed MSE of the xi K best pairs at the final transform
  std::size_t pairs = 0;  ///< xi K
  Rigid<D> T_target_source = Rigid<D>::Identity();
  /// Alignment usable: a rigid fit was made and no input was invalid.
  bool ok() const { return status == IcpStatus::kConverged || status == IcpStatus::kMaxIterations; }
};

/// xi minimising psi(xi) = MSE(xi) xi^-(1 + lambda) over xi = k / K, k >= min_overlap K, where
/// MSE(xi) is the mean of the k smallest of the K squared residuals (`sorted`, ascending).
/// One pass over the cumulative sums; ties go to the larger xi.
struct OverlapEstimate {
  double xi = 1.0;
  double mse = 0.0;  ///< [m^2]
  std::size_t count = 0;
  double psi = 0.0;
};
OverlapEstimate estimateOverlap(const std::vector<double>& sorted, double lambda,
                                double min_overlap);

/// Closed-form least-squares rigid motion T minimising sum |T src_k - dst_k|^2 (Kabsch: SVD of
/// the cross-covariance, reflection removed). False when the source points are collinear.
template <int D>
bool fitRigid(const PointList<D>& src, const PointList<D>& dst, Rigid<D>& T_dst_src);

/// Every source point's nearest target point at a transform.
struct Correspondences {
  std::vector<unsigned> target_index;
  std::vector<double> squared_distance;  ///< [m^2]
};

/// TrICP from `T_init`; xi is estimated at the first iteration unless fixed. `final`, when
/// given, receives the correspondences at the final transform (empty when no iteration ran).
/// `query_order`, when given (a permutation of the source's indices, e.g. coherentOrder), is
/// the order the closest points are queried in: it changes no result, only how fast the tree
/// answers (none: the source's own order).
template <int D>
TrimmedIcpResult<D> trimmedIcp(const PointList<D>& source, const KdTree<D>& target,
                               const Rigid<D>& T_init, const TrimmedIcpSettings& settings = {},
                               Correspondences* final = nullptr,
                               const std::vector<std::uint32_t>* query_order = nullptr);

/// TrICP with the paper's outer loop (Sec. 3.3): after TrICP converges, xi is re-estimated
/// from the final alignment, which is fed back as the new initial alignment, until xi changes
/// by less than `xi_tolerance` or `max_outer` rounds have run.
template <int D>
TrimmedIcpResult<D> trimmedIcpReestimating(const PointList<D>& source, const KdTree<D>& target,
                                           const Rigid<D>& T_init,
                                           const TrimmedIcpSettings& settings = {},
                                           int max_outer = 10, double xi_tolerance = 0.01,
                                           Correspondences* final = nullptr,
                                           const std::vector<std::uint32_t>* query_order = nullptr);

}  // namespace mineloop::matcher
