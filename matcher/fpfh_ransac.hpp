#pragma once
/// fpfh_ransac: global 3D registration with no initial guess. Each node's thinned scan gets
/// normals and FPFH descriptors (Rusu, Blodow and Beetz 2009) once; each pair of equal degree
/// is aligned by PCL's SampleConsensusPrerejective (Buch, Kraft, Kamarainen, Petersen and
/// Krueger 2013: RANSAC over 3 feature correspondences, triangles of dissimilar edge lengths
/// rejected before the pose is fitted). The score is PCL's inlier fraction of the pose it keeps
/// (source points within `max_correspondence` of the target over all source points; 0 when no
/// pose reaches `inlier_fraction`). Accepted above the threshold of maximum F1 learnt on the
/// training mines.
///
/// PCL keeps, of the poses over `inlier_fraction`, the one of lowest inlier MSE: on the planar
/// floor and roof of a mine that is often one slid along a corridor by a few decimetres. The
/// transform reported is therefore that pose refined by `refine_iterations` of point-to-plane
/// ICP (0: PCL's pose as is); the score stays PCL's.
///
/// PCL draws its samples with std::rand(): the RANSAC runs serially, after
/// std::srand(seed of the pair), so the pairs come out the same whatever the thread count
/// (and the global std::rand state is left as the last pair set it).
#include "matcher/registry.hpp"
#include "matcher/threshold_matcher.hpp"

namespace mineloop::matcher {

class FpfhRansacMatcher : public ThresholdMatcher {
 public:
  explicit FpfhRansacMatcher(ParamValues params);
  /// inlier_fraction, inliers, converged (0/1).
  std::vector<FeatureDecl> features() const override;

 protected:
  ScoreRun scorePairs(const std::vector<NodeRecord>& nodes) const override;
};

MatcherInfo fpfhRansacInfo();

/// The std::srand seed of the pair (source id i, target id j) under the matcher's `seed`:
/// a hash of the three, so a pair draws the same samples in whatever set it is scored.
unsigned fpfhPairSeed(long long seed, int i, int j);

}  // namespace mineloop::matcher
