#pragma once
/// CompareNodes, the paper's Fig. 3: degree, Voronoi radius threshold, 2D TrICP from 8 start
/// rotations about the Voronoi nodes, 2D MSE threshold, 3D TrICP seeded from the 2D result
/// with the outer xi loop, the error vector, and the per-degree classifier.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "matcher/classifier.hpp"
#include "matcher/node.hpp"
#include "matcher/retrieval.hpp"
#include "matcher/tricp.hpp"

namespace mineloop::matcher {

/// Where a pair stopped: rejected at a stage, or accepted as a candidate match. kRetrieval is
/// the optional stage of retrieval.hpp, between the radius test and the 2D alignment.
enum class Stage { kDegree, kRadius, kRetrieval, kMse2d, kClassifier, kAccepted };
const char* toString(Stage stage);

/// The error vector E (Sec. 4.4), in this order.
enum ErrorElement { kRadiusDiff = 0, kMse2d = 1, kMse3d = 2, kNormalAngle = 3, kErrorElements = 4 };
const char* errorName(int element);

struct PrepareSettings {
  double map2d_range = 10.0;        ///< [m] 2D points farther from the node are dropped
  double map2d_cell = 0.1;          ///< [m] 2D map thinned to one point per cell (0: all points)
  std::size_t max_source2d = 1000;  ///< 2D points used as TrICP source (evenly strided)
  double scan3d_range = 15.0;       ///< [m] 3D points farther from the node are dropped
  std::size_t max_source3d = 1000;  ///< 3D points used as TrICP source (evenly strided)
};

/// A node as the target of 3D alignments: every 3D point within scan3d_range in a k-d tree,
/// with its normal. Most of a prepared node's memory, so matchAll can make it only for the
/// nodes a pair reaches 3D with, one at a time.
struct Target3d {
  KdTree<3> tree{{}};
  std::vector<Eigen::Vector3d> normals;  ///< of tree's points
};

/// A node ready for matching: centred on its Voronoi node, k-d trees built once (Sec. 3.2:
/// the node positions give the initial alignment in position).
struct PreparedNode {
  int id = 0;
  int degree = 0;
  double radius = 0.0;
  PointList<2> source2d;  ///< centred 2D points, the TrICP source
  KdTree<2> tree2d{{}};   ///< centred 2D points, the TrICP target
  PointList<3> source3d;
  std::vector<Eigen::Vector3d> source_normals3d;
  Target3d target3d;  ///< empty when prepared without it
  /// coherentOrder of source2d and source3d: the order TrICP queries them in, once per node
  /// rather than once per alignment.
  std::vector<std::uint32_t> order2d, order3d;
};

/// With `with_target3d` false, target3d is left empty (prepareTarget3d makes it).
PreparedNode prepareNode(const NodeRecord& node, const PrepareSettings& settings = {},
                         bool with_target3d = true);
Target3d prepareTarget3d(const NodeRecord& node, const PrepareSettings& settings = {});
/// prepareNode of every node, in parallel.
std::vector<PreparedNode> prepareNodes(const std::vector<NodeRecord>& nodes,
                                       const PrepareSettings& settings = {});

struct MatchSettings {
  TrimmedIcpSettings icp2d{2.0, 0.4, 0.0, 40, 1e-4, 1e-12, true};  ///< lambda 2 (Sec. 4.3)
  TrimmedIcpSettings icp3d{1.5, 0.4, 0.0, 30, 1e-4, 1e-12, true};  ///< lambda 1.5 (Sec. 4.4)
  int start_rotations = 8;                                         ///< 45 deg apart (Sec. 3.2)
  int max_outer = 3;  ///< 3D outer loop rounds (Sec. 3.3)
  /// The start rotations are compared on a coarse run (this many source points, this many
  /// iterations) and only the best is run in full: the same choice in most pairs at a
  /// seventh of the cost. 0: every start runs in full.
  std::size_t coarse_points = 0;
  int coarse_iterations = 15;
  double xi_tolerance = 0.01;       ///< the outer loop stops when xi changes less than this
  double accept_probability = 0.1;  ///< keep a candidate when P >= this (Sec. 4.5)
  /// Pick the 2D start with the smallest psi(xi) instead of the smallest trimmed MSE (the
  /// paper's rule). Off: the paper's rule.
  bool select_start_by_psi = false;
};

struct Alignment2d {
  bool ok = false;
  TrimmedIcpResult<2> icp;
  int best_start = -1;
};

struct Alignment3d {
  bool ok = false;
  TrimmedIcpResult<3> icp;
  double normal_angle = 0.0;  ///< [rad] median angle between normals of the xi K best pairs
};

/// 2D TrICP of `source` onto `target` from the start rotations; the result with the smallest
/// trimmed MSE (xi re-estimated at the end).
Alignment2d align2d(const PreparedNode& source, const PreparedNode& target,
                    const MatchSettings& settings);

/// 3D TrICP seeded with the 2D alignment's x, y and yaw, with the outer xi loop.
Alignment3d align3d(const PreparedNode& source, const Target3d& target,
                    const Rigid<2>& T_target_source_2d, const MatchSettings& settings);
inline Alignment3d align3d(const PreparedNode& source, const PreparedNode& target,
                           const Rigid<2>& T_target_source_2d, const MatchSettings& settings) {
  return align3d(source, target.target3d, T_target_source_2d, settings);
}

/// Thresholds and classifier for one node degree, learnt from training data.
struct DegreeModel {
  double radius_threshold = 0.0;  ///< T_r^d [m]
  double mse2d_threshold = 0.0;   ///< T_e^d [m^2]
  NodeClassifier classifier;
  /// Keep a candidate when P >= this, learnt by cross-validation on the training mines
  /// (TrainingSettings::cv_missed_cost); none: MatchSettings::accept_probability.
  std::optional<double> accept_probability;
  int training_pairs = 0, training_correct = 0;  ///< pairs the classifier was fitted on
};

struct MatcherModel {
  std::map<int, DegreeModel> degrees;  ///< no entry: no pair of that degree can match
};

/// Everything CompareNodes computed for one ordered pair (source i, target j).
struct PairResult {
  int i = 0, j = 0;              ///< node ids (source, target)
  Stage stage = Stage::kDegree;  ///< where it stopped
  bool has2d = false, has3d = false;
  Eigen::Matrix<double, kErrorElements, 1> errors =
      Eigen::Matrix<double, kErrorElements, 1>::Zero();
  double xi2d = 0.0, xi3d = 0.0;
  int iterations2d = 0, iterations3d = 0;
  IcpStatus status2d = IcpStatus::kEmptySource, status3d = IcpStatus::kEmptySource;
  double probability = 0.0;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< node frames, j <- i
};

/// Fig. 3 for one ordered pair.
PairResult compareNodes(const PreparedNode& source, const PreparedNode& target,
                        const MatcherModel& model, const MatchSettings& settings);

/// Wall time of each stage of matchAll [s] (not reproducible; kept apart from the results).
struct MatchTiming {
  double topological = 0.0;  ///< degree and radius
  double mse2d = 0.0;        ///< 2D alignments and the T_e test
  double classifier = 0.0;   ///< 3D alignments, error vectors and the classifier
};

/// The 3D target of the node at a position of matchAll's `nodes`, made on demand.
using Target3dLoader = std::function<Target3d(std::size_t position)>;
/// Takes matchAll's results one pair at a time, in order.
using PairSink = std::function<void(const PairResult&)>;

/// Every ordered pair (i != j) of `nodes`, stage by stage, each stage in parallel (TBB) over
/// the pairs still in; the same results as compareNodes pair by pair, whatever the number of
/// threads. Order: i major, j minor. With `retrieval` (by position in `nodes`), a pair that
/// passes the radius test but is not kept stops at Stage::kRetrieval. With `targets`, the
/// nodes are prepared without their 3D targets: the 3D stage runs target by target, each
/// target made once and dropped when its pairs are done.
std::vector<PairResult> matchAll(const std::vector<PreparedNode>& nodes, const MatcherModel& model,
                                 const MatchSettings& settings, MatchTiming* timing = nullptr,
                                 const RetrievalSet* retrieval = nullptr,
                                 const Target3dLoader* targets = nullptr);
/// The same, each result given to `sink` as it is final, none held beyond the pairs in 2D;
/// only the pairs whose source is at a position in [first_source, last_source).
void matchAll(const std::vector<PreparedNode>& nodes, const MatcherModel& model,
              const MatchSettings& settings, const PairSink& sink, MatchTiming* timing = nullptr,
              const RetrievalSet* retrieval = nullptr, const Target3dLoader* targets = nullptr,
              std::size_t first_source = 0,
              std::size_t last_source = static_cast<std::size_t>(-1));

}  // namespace mineloop::matcher
