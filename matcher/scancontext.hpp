#pragma once
/// scancontext: the baseline of Kim and Kim, "Scan Context: Egocentric Spatial Descriptor for
/// Place Recognition within 3D Point Cloud Map" (IROS 2018), scaled to a mine. Each node's 3D
/// scan becomes a polar grid of rings x sectors bins around the node holding the largest height
/// above the floor of the points in the bin (Sec. III-A); two grids are compared column by
/// column under every column shift (eq. 5-6), the best shift giving the yaw between the scans.
/// As a matcher: degree gate, score 1 - distance, threshold of maximum F1 (ThresholdMatcher).
#include <Eigen/Core>
#include <vector>

#include "matcher/registry.hpp"
#include "matcher/threshold_matcher.hpp"

namespace mineloop::matcher {

/// Defaults, scaled from the paper's outdoor 80 m to a mine (see scanContextParams()).
struct ScanContextSettings {
  int rings = 20;                ///< N_r: radial bins over [0, max_range]
  int sectors = 60;              ///< N_s: azimuth bins over [0, 2 pi)
  double max_range = 30.0;       ///< [m] L_max: horizontal distance from the node
  double max_height = 3.0;       ///< [m] heights above the floor are clamped to [0, max_height]
  double floor_quantile = 0.05;  ///< the floor level: this quantile of z of the points in range
};

/// One scan's Scan Context.
struct ScanContextDescriptor {
  /// rings x sectors; (r, s): the largest height above the floor [m] of the points whose
  /// horizontal range falls in ring r and azimuth (from +x towards +y) in sector s; 0 empty.
  Eigen::MatrixXd bins;
  /// rings: the mean of each ring over its sectors [m]; invariant to rotation about z, the
  /// key of the retrieval step (Sec. III-C, where the paper's key is the occupied fraction).
  Eigen::VectorXd ring_key;
  double floor_z = 0.0;  ///< [m] the floor level the heights are measured from (node frame)
};

/// The distance of two descriptors under their best column shift (eq. 5-6).
struct ScanContextDistance {
  double distance = 1.0;  ///< in [0, 1]; 0: the same columns; 1: no column to compare
  int shift = 0;          ///< n* in [0, N_s): column s of `a` matches column s + n* of `b`
  /// n* 2 pi / N_s wrapped to (-pi, pi] [rad]: `b`'s frame from `a`'s by the rotation about z,
  /// p_b = R_z(yaw) p_a.
  double yaw_rad = 0.0;
};

/// The settings held by a matcher's parameters (scanContextParams()' names).
ScanContextSettings scanContextSettings(const ParamValues& params);

/// The descriptor of a scan given in its node frame (x, y horizontal, z up, origin at the
/// node). Points at or beyond max_range (horizontally) or not finite are ignored, for the
/// floor level too. std::invalid_argument when the settings are out of their ranges.
ScanContextDescriptor scanContext(const std::vector<Eigen::Vector3d>& points_node,
                                  const ScanContextSettings& settings);

/// min over shifts n of the mean over sectors s, where column s of `a` and column s + n of
/// `b` are both non-empty, of 1 - cos(a_s, b_{s+n}) (eq. 5-6); ties go to the smallest n.
/// std::invalid_argument when the two grids differ in size.
ScanContextDistance scanContextDistance(const ScanContextDescriptor& a,
                                        const ScanContextDescriptor& b);

/// Every ordered pair of equal degree: score 1 - distance, T_target_source the rotation about
/// z by the yaw of the best shift (both node frames are centred at their Voronoi node).
class ScanContextMatcher : public ThresholdMatcher {
 public:
  explicit ScanContextMatcher(ParamValues params);
  std::vector<FeatureDecl> features() const override;

 protected:
  ScoreRun scorePairs(const std::vector<NodeRecord>& nodes) const override;
};

/// The declared parameters: rings, sectors, max_range, max_height, floor_quantile.
std::vector<ParamDecl> scanContextParams();

MatcherInfo scanContextInfo();

}  // namespace mineloop::matcher
