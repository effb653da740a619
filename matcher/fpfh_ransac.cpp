// PCL's templates are compiled into this file: Debian's precompiled k-d tree enters an OpenMP
// region on every query (DEPENDENCIES.md, trap 1).
#define PCL_NO_PRECOMPILE
#include "matcher/fpfh_ransac.hpp"

// GCC 12 warns falsely inside Eigen through PCL's SVD on PointNormal, as it does for
// -Warray-bounds (DEPENDENCIES.md, trap 4); CMake silences the others for this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>

#include "common/stopwatch.hpp"
#include "matcher/parallel.hpp"
#include "matcher/voxel_thin.hpp"

namespace mineloop::matcher {
namespace {

using Xyz = pcl::PointCloud<pcl::PointXYZ>;
using Point = pcl::PointNormal;  ///< a thinned point and its normal
using Cloud = pcl::PointCloud<Point>;
using Feature = pcl::FPFHSignature33;
using Features = pcl::PointCloud<Feature>;
using Tree = pcl::search::KdTree<Point>;
constexpr int kSamples = 3;             ///< points per pose hypothesis (the minimum for a 3D pose)
constexpr std::size_t kMinRefine = 10;  ///< inliers below which a pose is not refined

struct Settings {
  double voxel, max_range, normal_radius, feature_radius, similarity, max_correspondence,
      inlier_fraction;
  int max_iterations, randomness, refine_iterations;
  std::size_t max_source;
  long long seed;
};

Settings settingsFrom(const ParamValues& p) {
  return {p.get("voxel"),
          p.get("max_range"),
          p.get("normal_radius"),
          p.get("feature_radius"),
          p.get("similarity_threshold"),
          p.get("max_correspondence"),
          p.get("inlier_fraction"),
          p.getInt("max_iterations"),
          p.getInt("correspondence_randomness"),
          p.getInt("refine_iterations"),
          static_cast<std::size_t>(p.getInt("max_source")),
          static_cast<long long>(p.get("seed"))};
}

/// The position of the ordered pair (i, j), i != j, among n nodes' pairs (i major).
std::size_t slotOf(std::size_t n, std::size_t i, std::size_t j) {
  return i * (n - 1) + (j < i ? j : j - 1);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The node's scan thinned to voxel centroids (voxel_thin.hpp) as a PCL cloud.
Xyz::Ptr thinned(const NodeRecord& node, double max_range, double voxel) {
  auto cloud = pcl::make_shared<Xyz>();
  for (const Eigen::Vector3f& c : voxelCentroids(node.points3d, max_range, voxel))
    cloud->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
  return cloud;
}

/// What a node brings to every pair it is in: as target its thinned points, their k-d tree
/// and FPFH; as source at most `max_source` of them (evenly strided) with theirs.
struct PreparedNode {
  Cloud::Ptr cloud, source;
  Tree::Ptr tree;
  Features::Ptr features, source_features;
  bool usable(int randomness) const {
    return source != nullptr && source->size() >= kSamples &&
           cloud->size() >= static_cast<std::size_t>(std::max(randomness, kSamples));
  }
};

/// `points` with their normals by PCA over `normal_radius` [m], turned towards the node (the
/// sensor's side); the points with too few neighbours for a normal are dropped.
Cloud::Ptr withNormals(const Xyz::Ptr& points, double normal_radius) {
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(points);
  ne.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>(false));  // unsorted
  ne.setRadiusSearch(normal_radius);
  ne.setViewPoint(0.0f, 0.0f, 0.0f);
  ne.compute(normals);
  auto out = pcl::make_shared<Cloud>();
  for (std::size_t k = 0; k < points->size(); ++k) {
    const pcl::Normal& nk = normals[k];
    if (!std::isfinite(nk.normal_x) || !std::isfinite(nk.curvature)) continue;
    Point p;
    p.getVector3fMap() = (*points)[k].getVector3fMap();
    p.getNormalVector3fMap() = nk.getNormalVector3fMap();
    p.curvature = nk.curvature;
    out->push_back(p);
  }
  return out;
}

PreparedNode prepare(const NodeRecord& node, const Settings& s) {
  PreparedNode n;
  const Xyz::Ptr all = thinned(node, s.max_range, s.voxel);
  if (all->size() < kSamples) return n;
  const Cloud::Ptr points = withNormals(all, s.normal_radius);
  if (points->size() < kSamples) return n;
  // FPFH (Rusu et al. 2009, Sec. IV): each point's SPFH plus its neighbours' weighted by 1/d;
  // the points whose descriptor is undefined are dropped.
  Features raw;
  pcl::FPFHEstimation<Point, Point, Feature> fpfh;
  fpfh.setInputCloud(points);
  fpfh.setInputNormals(points);
  fpfh.setSearchMethod(pcl::make_shared<Tree>(false));  // neighbours unsorted
  fpfh.setRadiusSearch(s.feature_radius);
  fpfh.compute(raw);
  n.cloud = pcl::make_shared<Cloud>();
  n.features = pcl::make_shared<Features>();
  for (std::size_t k = 0; k < points->size(); ++k) {
    const float* h = raw[k].histogram;
    if (!std::all_of(h, h + Feature::descriptorSize(), [](float v) { return std::isfinite(v); }))
      continue;
    n.cloud->push_back((*points)[k]);
    n.features->push_back(raw[k]);
  }
  const std::size_t total = n.cloud->size(),
                    m = s.max_source == 0 ? total : std::min(total, s.max_source);
  if (m < kSamples) return n;
  n.tree = pcl::make_shared<Tree>();
  n.tree->setInputCloud(n.cloud);
  n.source = pcl::make_shared<Cloud>();
  n.source_features = pcl::make_shared<Features>();
  for (std::size_t k = 0; k < m; ++k) {
    n.source->push_back((*n.cloud)[k * total / m]);
    n.source_features->push_back((*n.features)[k * total / m]);
  }
  return n;
}

using Ransac = pcl::SampleConsensusPrerejective<Point, Point, Feature>;

void configure(Ransac& ransac, const PreparedNode& target, const Settings& s) {
  ransac.setInputTarget(target.cloud);
  ransac.setSearchMethodTarget(target.tree, true);  // the node's own tree, not rebuilt
  ransac.setTargetFeatures(target.features);        // builds the descriptor k-d tree
  ransac.setMaximumIterations(s.max_iterations);
  ransac.setNumberOfSamples(kSamples);
  ransac.setCorrespondenceRandomness(s.randomness);
  ransac.setSimilarityThreshold(static_cast<float>(s.similarity));
  ransac.setMaxCorrespondenceDistance(s.max_correspondence);
  ransac.setInlierFraction(static_cast<float>(s.inlier_fraction));
}

/// The pose PCL keeps for one pair: of the hypotheses with at least `inlier_fraction` of the
/// source within `max_correspondence` of the target, the one of lowest inlier MSE.
struct Hypothesis {
  bool converged = false;  ///< some hypothesis reached the inlier fraction
  std::size_t inliers = 0;
  Eigen::Matrix4f T_target_source = Eigen::Matrix4f::Identity();
};

Hypothesis ransacPair(Ransac& ransac, const PreparedNode& source, unsigned seed) {
  ransac.setInputSource(source.source);
  ransac.setSourceFeatures(source.source_features);
  std::srand(seed);  // PCL's samples and correspondences are drawn with std::rand()
  Cloud aligned;
  ransac.align(aligned);
  Hypothesis h;
  h.converged = ransac.hasConverged();
  if (!h.converged) return h;
  h.inliers = ransac.getInliers().size();
  h.T_target_source = ransac.getFinalTransformation();
  return h;
}

/// The kept pose refit to its consensus (Fischler and Bolles 1981), iterated: point-to-plane
/// ICP (Chen and Medioni 1992) from it, correspondences within `max_correspondence`.
Eigen::Matrix4f refined(const PreparedNode& source, const PreparedNode& target, const Hypothesis& h,
                        const Settings& s) {
  if (s.refine_iterations == 0 || h.inliers < kMinRefine) return h.T_target_source;
  pcl::IterativeClosestPointWithNormals<Point, Point> icp;
  icp.setInputSource(source.source);
  icp.setInputTarget(target.cloud);
  icp.setSearchMethodTarget(target.tree, true);  // shared read-only between tasks
  icp.setMaxCorrespondenceDistance(s.max_correspondence);
  icp.setMaximumIterations(s.refine_iterations);
  icp.setTransformationEpsilon(1e-8);  // [m^2]; 0 would always run to the cap (trap 5)
  Cloud aligned;
  icp.align(aligned, h.T_target_source);
  const Eigen::Matrix4f T = icp.getFinalTransformation();
  return T.allFinite() ? T : h.T_target_source;
}

/// A compared pair's score (PCL's inlier fraction), transform and features.
void fill(const Hypothesis& h, const Eigen::Matrix4f& T_target_source, std::size_t source_size,
          PairScore& p) {
  const double inliers = static_cast<double>(h.inliers);
  p.score = h.converged ? inliers / static_cast<double>(source_size) : 0.0;
  p.features = {p.score, inliers, h.converged ? 1.0 : 0.0};
  if (!h.converged) return;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = T_target_source.cast<double>();
  p.T_target_source = T;
}

}  // namespace

unsigned fpfhPairSeed(long long seed, int i, int j) {
  std::uint64_t h = splitmix64(static_cast<std::uint64_t>(seed));
  h = splitmix64(h ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)));
  h = splitmix64(h ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(j)) << 32));
  return static_cast<unsigned>(h >> 32);
}

FpfhRansacMatcher::FpfhRansacMatcher(ParamValues params)
    : ThresholdMatcher("fpfh_ransac", "inliers", std::move(params)) {}

std::vector<FeatureDecl> FpfhRansacMatcher::features() const {
  return {{"inlier_fraction", 4, {}}, {"inliers", 0, {}}, {"converged", 0, {}}};
}

namespace {

/// Every ordered pair in its slot of `pairs` (i major): unequal degree not compared (stage 0),
/// the others stage 1, score 0 until scored. Returns the (i, j) to score, target-major.
std::vector<std::pair<std::size_t, std::size_t>> layOut(const std::vector<NodeRecord>& nodes,
                                                        const std::vector<PreparedNode>& prepared,
                                                        int randomness,
                                                        std::vector<PairScore>& pairs) {
  const std::size_t n = nodes.size();
  const double none = std::numeric_limits<double>::quiet_NaN();
  pairs.resize(n > 1 ? n * (n - 1) : 0);
  std::vector<std::pair<std::size_t, std::size_t>> compared;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < n; ++i) {
      if (i == j) continue;
      PairScore& p = pairs[slotOf(n, i, j)];
      p.i = nodes[i].id;
      p.j = nodes[j].id;
      const bool same = nodes[i].degree == nodes[j].degree;
      p.stage = same ? 1 : 0;
      p.score = same ? 0.0 : FpfhRansacMatcher::kNotCompared;
      p.features = same ? std::vector<double>{0.0, 0.0, 0.0} : std::vector<double>(3, none);
      if (same && prepared[i].usable(randomness) && prepared[j].usable(randomness))
        compared.emplace_back(i, j);
    }
  }
  return compared;
}

/// PCL's pose of each pair, serially: std::rand() is one global state, seeded per pair, so
/// the order does not matter; target-major, so that each target's descriptor tree is built once.
std::vector<Hypothesis> ransacAll(const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                                  const std::vector<NodeRecord>& nodes,
                                  const std::vector<PreparedNode>& prepared, const Settings& s) {
  std::vector<Hypothesis> out(pairs.size());
  std::unique_ptr<Ransac> ransac;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (k == 0 || j != pairs[k - 1].second) {
      ransac = std::make_unique<Ransac>();
      configure(*ransac, prepared[j], s);
    }
    out[k] = ransacPair(*ransac, prepared[i], fpfhPairSeed(s.seed, nodes[i].id, nodes[j].id));
  }
  return out;
}

}  // namespace

ScoreRun FpfhRansacMatcher::scorePairs(const std::vector<NodeRecord>& nodes) const {
  const Settings s = settingsFrom(params());
  ScoreRun run;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PreparedNode> prepared(nodes.size());
  parallelFor(nodes.size(), [&](std::size_t k) { prepared[k] = prepare(nodes[k], s); });
  run.timing.emplace_back("prepare", secondsSince(t0));
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<PairScore> pairs;
  const auto compared = layOut(nodes, prepared, s.randomness, pairs);
  const std::vector<Hypothesis> hypotheses = ransacAll(compared, nodes, prepared, s);
  // The refinement is deterministic: in parallel, each task writing its own pair.
  parallelFor(compared.size(), [&](std::size_t k) {
    const auto [i, j] = compared[k];
    const Hypothesis& h = hypotheses[k];
    const Eigen::Matrix4f T =
        h.converged ? refined(prepared[i], prepared[j], h, s) : h.T_target_source;
    fill(h, T, prepared[i].source->size(), pairs[slotOf(nodes.size(), i, j)]);
  });
  run.pairs = PairScores(pairs);
  run.timing.emplace_back("pairs", secondsSince(t1));
  return run;
}

MatcherInfo fpfhRansacInfo() {
  using T = ParamDecl::Type;
  return {
      "fpfh_ransac",
      "PCL FPFH descriptors and SampleConsensusPrerejective: global registration with no "
      "initial guess, scored by the inlier fraction of the pose it keeps",
      {{"voxel", T::kFloat, "m", 0.4, 0.05, 2.0, "scans thinned to one point (centroid) per cube"},
       {"max_range", T::kFloat, "m", 15.0, 1.0, 50.0,
        "points farther from the node horizontally are dropped"},
       {"normal_radius", T::kFloat, "m", 1.0, 0.1, 10.0, "neighbourhood of each normal"},
       {"feature_radius", T::kFloat, "m", 2.0, 0.1, 20.0, "neighbourhood of each FPFH descriptor"},
       {"max_source", T::kInt, "", 500, 0, 100000,
        "source points per alignment, evenly strided (0: all)"},
       {"max_iterations", T::kInt, "", 2000, 1, 1000000, "RANSAC pose hypotheses per pair"},
       {"refine_iterations", T::kInt, "", 10, 0, 200,
        "ICP refinement of the kept pose (0: PCL's pose as is)"},
       {"correspondence_randomness", T::kInt, "", 3, 1, 50,
        "a sample's match is drawn among its N nearest descriptors"},
       {"similarity_threshold", T::kFloat, "", 0.9, 0.0, 0.99,
        "edge-length ratio below which a sample triangle is rejected"},
       {"max_correspondence", T::kFloat, "m", 0.5, 0.01, 10.0,
        "a source point within it of the target is an inlier"},
       {"inlier_fraction", T::kFloat, "", 0.5, 0.0, 1.0,
        "a pose is kept only with at least this inlier fraction"},
       {"seed", T::kInt, "", 1, 0, 2147483647.0,
        "mixed with the pair's ids into its std::srand seed"}},
      [](const ParamValues& p) { return std::make_unique<FpfhRansacMatcher>(p); }};
}

}  // namespace mineloop::matcher
