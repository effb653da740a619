#include "matcher/compare.hpp"

#include "matcher/parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <unordered_set>

namespace mineloop::matcher {
namespace {

/// Every k-th element so that at most `cap` remain (all when cap is 0).
template <typename T>
std::vector<T> strided(const std::vector<T>& in, std::size_t cap) {
  if (cap == 0 || in.size() <= cap) return in;
  std::vector<T> out;
  out.reserve(cap);
  for (std::size_t k = 0; k < cap; ++k) out.push_back(in[k * in.size() / cap]);
  return out;
}

/// A 2D cell's hash: the two cell indices mixed (splitmix64's finaliser on the second).
struct CellHash {
  std::size_t operator()(const std::pair<long long, long long>& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c.second) + 0x9e3779b97f4a7c15ull;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    return static_cast<std::size_t>((h ^ (h >> 31)) ^ static_cast<std::uint64_t>(c.first));
  }
};

}  // namespace

const char* toString(Stage stage) {
  switch (stage) {
    case Stage::kDegree:
      return "degree";
    case Stage::kRadius:
      return "radius";
    case Stage::kRetrieval:
      return "retrieval";
    case Stage::kMse2d:
      return "mse2d";
    case Stage::kClassifier:
      return "classifier";
    case Stage::kAccepted:
      return "accepted";
  }
  return "unknown";
}

const char* errorName(int element) {
  static const char* const names[kErrorElements] = {"radius_diff", "mse2d", "mse3d",
                                                    "normal_angle"};
  return element >= 0 && element < kErrorElements ? names[element] : "unknown";
}

PreparedNode prepareNode(const NodeRecord& node, const PrepareSettings& s) {
  PreparedNode out;
  out.id = node.id;
  out.degree = node.degree;
  out.radius = node.radius;
  // 2D: centred on the Voronoi node, cropped, one point per cell (first in scan order).
  PointList<2> centred;
  std::unordered_set<std::pair<long long, long long>, CellHash> seen;
  seen.reserve(node.map2d.size());
  for (const Eigen::Vector2d& p : node.map2d) {
    const Eigen::Vector2d q = p - node.position;
    if (!q.allFinite() || q.norm() > s.map2d_range) continue;
    if (s.map2d_cell > 0.0) {
      const std::pair<long long, long long> cell{std::llround(std::floor(q.x() / s.map2d_cell)),
                                                 std::llround(std::floor(q.y() / s.map2d_cell))};
      if (!seen.insert(cell).second) continue;
    }
    centred.push_back(q);
  }
  out.source2d = strided(centred, s.max_source2d);
  out.order2d = coherentOrder<2>(out.source2d);
  out.tree2d = KdTree<2>(std::move(centred));
  // 3D: already in the node frame; cropped; normals kept beside their points.
  PointList<3> points;
  std::vector<Eigen::Vector3d> normals;
  points.reserve(node.points3d.size());
  normals.reserve(node.points3d.size());
  for (std::size_t k = 0; k < node.points3d.size(); ++k) {
    const Eigen::Vector3d& p = node.points3d[k];
    if (!p.allFinite() || p.head<2>().norm() > s.scan3d_range) continue;
    points.push_back(p);
    normals.push_back(k < node.normals3d.size() ? node.normals3d[k] : Eigen::Vector3d::Zero());
  }
  out.source3d = strided(points, s.max_source3d);
  out.order3d = coherentOrder<3>(out.source3d);
  out.source_normals3d = strided(normals, s.max_source3d);
  out.normals3d = std::move(normals);
  out.tree3d = KdTree<3>(std::move(points));
  return out;
}

std::vector<PreparedNode> prepareNodes(const std::vector<NodeRecord>& nodes,
                                       const PrepareSettings& settings) {
  std::vector<PreparedNode> out(nodes.size());
  parallelFor(nodes.size(), [&](std::size_t k) { out[k] = prepareNode(nodes[k], settings); });
  return out;
}

Alignment2d align2d(const PreparedNode& source, const PreparedNode& target,
                    const MatchSettings& s) {
  Alignment2d best;
  double best_score = std::numeric_limits<double>::infinity();
  const int starts = std::max(1, s.start_rotations);
  const bool coarse = s.coarse_points > 0 && s.coarse_points < source.source2d.size();
  const PointList<2> few = coarse ? strided(source.source2d, s.coarse_points) : PointList<2>{};
  const std::vector<std::uint32_t> few_order = coherentOrder<2>(few);
  TrimmedIcpSettings quick = s.icp2d;
  quick.max_iterations = std::min(quick.max_iterations, s.coarse_iterations);
  for (int k = 0; k < starts; ++k) {
    // MinimumErrorRotation (Fig. 3): starts 360/starts deg apart about the Voronoi nodes.
    Rigid<2> T_init = Rigid<2>::Identity();
    T_init.linear() = Eigen::Rotation2Dd(2.0 * std::numbers::pi * k / starts).toRotationMatrix();
    const TrimmedIcpResult<2> r =
        coarse ? trimmedIcp<2>(few, target.tree2d, T_init, quick, nullptr, &few_order)
               : trimmedIcp<2>(source.source2d, target.tree2d, T_init, s.icp2d, nullptr,
                               &source.order2d);
    if (!r.ok()) {
      if (!best.ok && best.best_start < 0) best.icp = r;
      continue;
    }
    const double score =
        s.select_start_by_psi ? r.mse * std::pow(r.xi, -(1.0 + s.icp2d.lambda)) : r.mse;
    if (score < best_score) {
      best_score = score;
      best.ok = true;
      best.icp = r;
      best.best_start = k;
    }
  }
  if (coarse && best.ok) {
    // The best start in full, from where its coarse run ended.
    const TrimmedIcpResult<2> r =
        trimmedIcp<2>(source.source2d, target.tree2d, best.icp.T_target_source, s.icp2d, nullptr,
                      &source.order2d);
    best.ok = r.ok();
    best.icp = r;
    best.icp.iterations += quick.max_iterations;
  }
  return best;
}

Alignment3d align3d(const PreparedNode& source, const PreparedNode& target, const Rigid<2>& T2,
                    const MatchSettings& s) {
  Alignment3d out;
  // Seed: x, y and yaw of the 2D alignment; z, roll and pitch are left to TrICP (Sec. 3.3).
  Rigid<3> T_init = Rigid<3>::Identity();
  T_init.linear().topLeftCorner<2, 2>() = T2.linear();
  T_init.translation().head<2>() = T2.translation();
  Correspondences at_end;
  out.icp = trimmedIcpReestimating<3>(source.source3d, target.tree3d, T_init, s.icp3d, s.max_outer,
                                      s.xi_tolerance, &at_end, &source.order3d);
  if (!out.icp.ok()) return out;
  out.ok = true;
  // Median angle between the normals of the xi K best correspondences (Sec. 4.4), taken from
  // TrICP's own correspondences at the final alignment. Normals of a PCA fit have no sign, so
  // the angle is taken between lines (0 to 90 deg).
  const std::size_t K = source.source3d.size();
  std::vector<std::pair<double, double>> pairs(K);  // squared distance, angle
  const Eigen::Matrix3d R = out.icp.T_target_source.linear();
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Vector3d a = R * source.source_normals3d[k],
                          b = target.normals3d[at_end.target_index[k]];
    const double c = std::abs(a.dot(b)) / std::max(1e-12, a.norm() * b.norm());
    pairs[k] = {at_end.squared_distance[k], std::acos(std::min(1.0, c))};
  }
  const std::size_t n = std::clamp<std::size_t>(out.icp.pairs, 1, K);
  std::nth_element(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(n - 1), pairs.end());
  std::vector<double> angles(n);
  for (std::size_t k = 0; k < n; ++k) angles[k] = pairs[k].second;
  std::nth_element(angles.begin(), angles.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   angles.end());
  out.normal_angle = angles[n / 2];
  return out;
}

namespace {

/// Fig. 3 up to the radius test. Returns the degree's model when the pair goes on to 2D.
const DegreeModel* topological(const PreparedNode& a, const PreparedNode& b,
                               const MatcherModel& model, PairResult& r) {
  r.i = a.id;
  r.j = b.id;
  r.errors(kRadiusDiff) = std::abs(a.radius - b.radius);
  // 1. Degree.
  r.stage = Stage::kDegree;
  if (a.degree != b.degree) return nullptr;
  // 2. Voronoi radius against T_r^d (no model for the degree: nothing can match).
  r.stage = Stage::kRadius;
  const auto found = model.degrees.find(a.degree);
  if (found == model.degrees.end()) return nullptr;
  if (r.errors(kRadiusDiff) > found->second.radius_threshold) return nullptr;
  r.stage = Stage::kMse2d;
  return &found->second;
}

/// 3. The 2D alignment's values; true when the pair passes T_e^d.
bool after2d(const Alignment2d& a2, const DegreeModel& m, PairResult& r) {
  r.status2d = a2.icp.status;
  if (!a2.ok) return false;
  r.has2d = true;
  r.errors(kMse2d) = a2.icp.mse;
  r.xi2d = a2.icp.xi;
  r.iterations2d = a2.icp.iterations;
  r.T_target_source.linear().topLeftCorner<2, 2>() = a2.icp.T_target_source.linear();
  r.T_target_source.translation().head<2>() = a2.icp.T_target_source.translation();
  if (r.errors(kMse2d) > m.mse2d_threshold) return false;
  r.stage = Stage::kClassifier;
  return true;
}

/// 4-5. The 3D alignment's values, the error vector and the classifier.
void after3d(const Alignment3d& a3, const DegreeModel& m, const MatchSettings& s, PairResult& r) {
  r.status3d = a3.icp.status;
  if (!a3.ok) return;
  r.has3d = true;
  r.errors(kMse3d) = a3.icp.mse;
  r.errors(kNormalAngle) = a3.normal_angle;
  r.xi3d = a3.icp.xi;
  r.iterations3d = a3.icp.iterations;
  r.T_target_source = Eigen::Isometry3d(a3.icp.T_target_source.matrix());
  r.probability = m.classifier.probability(r.errors);
  if (r.probability >= m.accept_probability.value_or(s.accept_probability))
    r.stage = Stage::kAccepted;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PairResult compareNodes(const PreparedNode& a, const PreparedNode& b, const MatcherModel& model,
                        const MatchSettings& s) {
  PairResult r;
  const DegreeModel* m = topological(a, b, model, r);
  if (!m) return r;
  const Alignment2d a2 = align2d(a, b, s);
  if (!after2d(a2, *m, r)) return r;
  after3d(align3d(a, b, a2.icp.T_target_source, s), *m, s, r);
  return r;
}

std::vector<PairResult> matchAll(const std::vector<PreparedNode>& nodes, const MatcherModel& model,
                                 const MatchSettings& s, MatchTiming* timing,
                                 const RetrievalSet* retrieval) {
  // Stage by stage, each in parallel over the pairs still in: the same values as
  // compareNodes pair by pair, and a time per stage.
  using Clock = std::chrono::steady_clock;
  const std::size_t n = nodes.size();
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) pairs.emplace_back(i, j);
  std::vector<PairResult> out(pairs.size());
  std::vector<const DegreeModel*> models(pairs.size(), nullptr);
  auto t0 = Clock::now();
  std::vector<std::size_t> in2d, in3d;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    models[k] = topological(nodes[pairs[k].first], nodes[pairs[k].second], model, out[k]);
    if (models[k] && retrieval &&
        !retrieval->kept(static_cast<int>(pairs[k].first), static_cast<int>(pairs[k].second))) {
      out[k].stage = Stage::kRetrieval;
      models[k] = nullptr;
    }
    if (models[k]) in2d.push_back(k);
  }
  if (timing) timing->topological = secondsSince(t0);
  t0 = Clock::now();
  std::vector<Alignment2d> a2(pairs.size());
  parallelFor(in2d.size(), [&](std::size_t m) {
    const std::size_t k = in2d[m];
    a2[k] = align2d(nodes[pairs[k].first], nodes[pairs[k].second], s);
  });
  for (std::size_t k : in2d)
    if (after2d(a2[k], *models[k], out[k])) in3d.push_back(k);
  if (timing) timing->mse2d = secondsSince(t0);
  t0 = Clock::now();
  parallelFor(in3d.size(), [&](std::size_t m) {
    const std::size_t k = in3d[m];
    after3d(align3d(nodes[pairs[k].first], nodes[pairs[k].second], a2[k].icp.T_target_source, s),
            *models[k], s, out[k]);
  });
  if (timing) timing->classifier = secondsSince(t0);
  return out;
}

}  // namespace mineloop::matcher
