// PCL's templates are compiled into this file: Debian's precompiled k-d tree enters an OpenMP
// region on every query (DEPENDENCIES.md, trap 1).
#define PCL_NO_PRECOMPILE
#include "matcher/gicp_matcher.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/stopwatch.hpp"
#include "matcher/parallel.hpp"
#include "matcher/voxel_thin.hpp"

namespace mineloop::matcher {
namespace {

using Point = pcl::PointXYZ;
using Cloud = pcl::PointCloud<Point>;
using Tree = pcl::search::KdTree<Point>;

/// PCL's GICP with the two protected members the matcher needs: the covariances of a whole
/// node (computed once per node, not per pair) and the iterations of the last alignment.
class Gicp : public pcl::GeneralizedIterativeClosestPoint<Point, Point> {
 public:
  /// Segal et al. Sec. III-B: each point's k-neighbourhood covariance, its eigenvalues
  /// replaced by (1, 1, epsilon) (the plane-to-plane model).
  void nodeCovariances(const Cloud::ConstPtr& cloud, const Tree::Ptr& tree, MatricesVector& out) {
    computeCovariances<Point>(cloud, tree, out);
  }
  int iterations() const { return nr_iterations_; }
};

struct Settings {
  double voxel, max_range, max_correspondence, inlier_distance;
  int starts, max_iterations, neighbours;
  std::size_t max_source;
};

Settings settingsFrom(const ParamValues& p) {
  return {p.get("voxel"),
          p.get("max_range"),
          p.get("max_correspondence"),
          p.get("inlier_distance"),
          p.getInt("start_rotations"),
          p.getInt("max_iterations"),
          p.getInt("covariance_neighbours"),
          static_cast<std::size_t>(p.getInt("max_source"))};
}

/// The node's scan thinned to voxel centroids (voxel_thin.hpp) as a PCL cloud.
Cloud::Ptr thinned(const NodeRecord& node, double max_range, double voxel) {
  auto cloud = pcl::make_shared<Cloud>();
  for (const Eigen::Vector3f& c : voxelCentroids(node.points3d, max_range, voxel))
    cloud->push_back(Point(c.x(), c.y(), c.z()));
  return cloud;
}

/// What a node brings to every pair it is in: as target its thinned scan, k-d tree and
/// covariances; as source at most `max_source` of those points (evenly strided) with theirs.
struct PreparedNode {
  Cloud::Ptr cloud, source;
  Tree::Ptr tree, source_tree;
  Gicp::MatricesVectorPtr covariances, source_covariances;
  bool usable() const { return source != nullptr; }
};

PreparedNode prepare(const NodeRecord& node, const Settings& s) {
  PreparedNode n;
  n.cloud = thinned(node, s.max_range, s.voxel);
  // Fewer points than a covariance neighbourhood: nothing to register (PCL would refuse).
  if (n.cloud->size() <= static_cast<std::size_t>(s.neighbours)) return n;
  n.tree = pcl::make_shared<Tree>();
  n.tree->setInputCloud(n.cloud);
  n.covariances = pcl::make_shared<Gicp::MatricesVector>(n.cloud->size());
  Gicp gicp;
  gicp.setCorrespondenceRandomness(s.neighbours);
  gicp.nodeCovariances(n.cloud, n.tree, *n.covariances);
  const std::size_t total = n.cloud->size(),
                    m = s.max_source == 0 ? total : std::min(total, s.max_source);
  n.source = pcl::make_shared<Cloud>();
  n.source_covariances = pcl::make_shared<Gicp::MatricesVector>();
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t at = k * total / m;
    n.source->push_back((*n.cloud)[at]);
    n.source_covariances->push_back((*n.covariances)[at]);
  }
  n.source_tree = pcl::make_shared<Tree>();
  n.source_tree->setInputCloud(n.source);
  return n;
}

struct Alignment {
  Eigen::Matrix4f T_target_source = Eigen::Matrix4f::Identity();
  double fitness = std::numeric_limits<double>::infinity();  ///< [m^2]
  int start = -1;
  bool converged = false;  ///< stopped by PCL's test before the iteration cap
};

/// GICP from each start yaw about the node (the paper's MinimumErrorRotation starts, Sec. 3.2);
/// the start of lowest fitness wins (the first on ties).
Alignment alignFromStarts(const PreparedNode& source, const PreparedNode& target,
                          const Settings& s) {
  Gicp gicp;
  gicp.setMaximumIterations(s.max_iterations);
  gicp.setMaxCorrespondenceDistance(s.max_correspondence);
  gicp.setCorrespondenceRandomness(s.neighbours);
  gicp.setInputSource(source.source);
  gicp.setSourceCovariances(source.source_covariances);  // after the source: it resets them
  gicp.setSearchMethodSource(source.source_tree, true);
  gicp.setInputTarget(target.cloud);
  gicp.setTargetCovariances(target.covariances);
  gicp.setSearchMethodTarget(target.tree, true);  // the node's tree, shared read-only
  Alignment best;
  Cloud aligned;
  for (int k = 0; k < s.starts; ++k) {
    const float yaw = static_cast<float>(2.0 * std::numbers::pi * k / s.starts);
    Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();
    guess.topLeftCorner<3, 3>() = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).matrix();
    gicp.align(aligned, guess);
    const double fitness = gicp.getFitnessScore();
    if (!(fitness < best.fitness)) continue;
    best = {gicp.getFinalTransformation(), fitness, k,
            gicp.hasConverged() && gicp.iterations() < s.max_iterations};
  }
  return best;
}

/// The fraction of `source`'s points within `distance` [m] of `target` under T.
double overlap(const Cloud& source, const Tree& target, const Eigen::Matrix4f& T, double distance) {
  pcl::Indices index(1);
  std::vector<float> d2(1);
  std::size_t near = 0;
  for (const Point& p : source) {
    const Eigen::Vector3f q =
        T.topLeftCorner<3, 3>() * p.getVector3fMap() + T.topRightCorner<3, 1>();
    target.nearestKSearch(Point(q.x(), q.y(), q.z()), 1, index, d2);
    near += d2[0] <= distance * distance;
  }
  return source.empty() ? 0.0 : static_cast<double>(near) / static_cast<double>(source.size());
}

/// One compared pair: score, transform and features (an unusable node scores 0).
void scorePair(const PreparedNode& source, const PreparedNode& target, const Settings& s,
               PairScore& p) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  p.stage = 1;
  p.score = 0.0;
  p.features = {none, 0.0, none, 0.0};
  if (!source.usable() || !target.usable()) return;
  const Alignment a = alignFromStarts(source, target, s);
  if (a.start < 0) return;  // no finite fitness from any start
  const double ov = overlap(*source.cloud, *target.tree, a.T_target_source, s.inlier_distance);
  p.score = ov;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = a.T_target_source.cast<double>();
  p.T_target_source = T;
  p.features = {a.fitness, ov, 360.0 * a.start / s.starts, a.converged ? 1.0 : 0.0};
}

}  // namespace

GicpMatcher::GicpMatcher(ParamValues params)
    : ThresholdMatcher("gicp", "fitness", std::move(params)) {}

std::vector<FeatureDecl> GicpMatcher::features() const {
  return {
      {"fitness_m2", 6, {}}, {"overlap", 4, {}}, {"best_start_deg", 1, {}}, {"converged", 0, {}}};
}

ScoreRun GicpMatcher::scorePairs(const std::vector<NodeRecord>& nodes) const {
  const Settings s = settingsFrom(params());
  ScoreRun run;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<PreparedNode> prepared(nodes.size());
  parallelFor(nodes.size(), [&](std::size_t k) { prepared[k] = prepare(nodes[k], s); });
  run.timing.emplace_back("prepare", secondsSince(t0));
  const auto t1 = std::chrono::steady_clock::now();
  const double none = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::size_t, std::size_t>> compared;  // (i, j) of each compared slot
  std::vector<std::size_t> slots;
  std::vector<PairScore> pairs;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      if (i == j) continue;
      PairScore p;
      p.i = nodes[i].id;
      p.j = nodes[j].id;
      p.score = kNotCompared;
      p.features.assign(4, none);
      if (nodes[i].degree == nodes[j].degree) {
        compared.emplace_back(i, j);
        slots.push_back(pairs.size());
      }
      pairs.push_back(std::move(p));
    }
  }
  parallelFor(compared.size(), [&](std::size_t k) {
    scorePair(prepared[compared[k].first], prepared[compared[k].second], s, pairs[slots[k]]);
  });
  run.pairs = PairScores(pairs);
  run.timing.emplace_back("pairs", secondsSince(t1));
  return run;
}

MatcherInfo gicpInfo() {
  using T = ParamDecl::Type;
  return {
      "gicp",
      "PCL Generalized-ICP from the paper's start yaws about the node, scored by the overlap "
      "after the best start: registration alone, no error vector or classifier",
      {{"voxel", T::kFloat, "m", 0.25, 0.05, 2.0, "scans thinned to one point (centroid) per cube"},
       {"max_range", T::kFloat, "m", 15.0, 1.0, 50.0,
        "points farther from the node horizontally are dropped"},
       {"start_rotations", T::kInt, "", 8, 1, 36,
        "start yaws about the node, 360/N deg apart (Sec. 3.2)"},
       {"max_iterations", T::kInt, "", 10, 1, 200, "GICP iterations per start (PCL's cap)"},
       {"max_correspondence", T::kFloat, "m", 1.0, 0.05, 10.0,
        "GICP correspondences farther apart are ignored"},
       {"covariance_neighbours", T::kInt, "", 20, 3, 100,
        "neighbours of each point's covariance (PCL's k)"},
       {"max_source", T::kInt, "", 300, 0, 100000,
        "source points per alignment, evenly strided (0: all)"},
       {"inlier_distance", T::kFloat, "m", 0.3, 0.01, 5.0,
        "a source point within it of the target counts in the overlap (the score)"}},
      [](const ParamValues& p) { return std::make_unique<GicpMatcher>(p); }};
}

}  // namespace mineloop::matcher
