#include "matcher/compare.hpp"

#include "common/stopwatch.hpp"
#include "matcher/parallel.hpp"
#include "matcher/strided.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <unordered_set>

namespace mineloop::matcher {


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

Alignment3d align3d(const PreparedNode& source, const Target3d& target, const Rigid<2>& T2,
                    const MatchSettings& s) {
  Alignment3d out;
  // Seed: x, y and yaw of the 2D alignment; z, roll and pitch are left to TrICP (Sec. 3.3).
  Rigid<3> T_init = Rigid<3>::Identity();
  T_init.linear().topLeftCorner<2, 2>() = T2.linear();
  T_init.translation().head<2>() = T2.translation();
  Correspondences at_end;
  out.icp = trimmedIcpReestimating<3>(source.source3d, target.tree, T_init, s.icp3d, s.max_outer,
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
                          b = target.normals[at_end.target_index[k]];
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

namespace {

/// The 3D stage of matchAll, target by target: the pairs `in3d` (positions in `pairs`) grouped
/// by target, each target made by `targets` once, in parallel over the targets and over each
/// target's pairs (so that the last targets do not leave a core idle).
template <typename Run>
void byTarget(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
              const std::vector<std::size_t>& in3d, const Target3dLoader& targets, Run&& run) {
  std::vector<std::size_t> order(in3d.size());
  for (std::size_t m = 0; m < order.size(); ++m) order[m] = m;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return pairs[in3d[a]].second < pairs[in3d[b]].second;
  });
  std::vector<std::size_t> starts;  // first entry of `order` of each target
  for (std::size_t m = 0; m < order.size(); ++m)
    if (m == 0 || pairs[in3d[order[m]]].second != pairs[in3d[order[m - 1]]].second)
      starts.push_back(m);
  starts.push_back(order.size());
  parallelFor(starts.size() - 1, [&](std::size_t g) {
    const Target3d target = targets(pairs[in3d[order[starts[g]]]].second);
    parallelFor(starts[g + 1] - starts[g], [&](std::size_t m) { run(order[starts[g] + m], target); });
  });
}

}  // namespace

void matchAll(const std::vector<PreparedNode>& nodes, const MatcherModel& model,
              const MatchSettings& s, const PairSink& sink, MatchTiming* timing,
              const RetrievalSet* retrieval, const Target3dLoader* targets,
              std::size_t first_source, std::size_t last_source) {
  // Stage by stage, each in parallel over the pairs still in: the same values as
  // compareNodes pair by pair, and a time per stage. Only the pairs that reach 2D are held;
  // the others are given as their topological test is made again, in order.
  using Clock = std::chrono::steady_clock;
  const std::size_t n = nodes.size(), first = std::min(first_source, n),
                    last = std::min(last_source, n);
  auto gate = [&](std::size_t i, std::size_t j, PairResult& r) -> const DegreeModel* {
    const DegreeModel* m = topological(nodes[i], nodes[j], model, r);
    if (m && retrieval && !retrieval->kept(static_cast<int>(i), static_cast<int>(j))) {
      r.stage = Stage::kRetrieval;
      return nullptr;
    }
    return m;
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (i, j) of the pairs in 2D
  std::vector<PairResult> out;                                 // their results
  std::vector<const DegreeModel*> models;
  auto t0 = Clock::now();
  for (std::size_t i = first; i < last; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      PairResult r;
      if (const DegreeModel* m = gate(i, j, r)) {
        pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
        out.push_back(r);
        models.push_back(m);
      }
    }
  if (timing) timing->topological = secondsSince(t0);
  t0 = Clock::now();
  std::vector<Alignment2d> a2(pairs.size());
  parallelFor(pairs.size(), [&](std::size_t m) {
    a2[m] = align2d(nodes[pairs[m].first], nodes[pairs[m].second], s);
  });
  std::vector<std::size_t> in3d;  // positions in `pairs`
  for (std::size_t m = 0; m < pairs.size(); ++m)
    if (after2d(a2[m], *models[m], out[m])) in3d.push_back(m);
  if (timing) timing->mse2d = secondsSince(t0);
  t0 = Clock::now();
  auto run3d = [&](std::size_t m, const Target3d& target) {
    const std::size_t p = in3d[m];
    after3d(align3d(nodes[pairs[p].first], target, a2[p].icp.T_target_source, s), *models[p], s,
            out[p]);
  };
  if (targets)
    byTarget(pairs, in3d, *targets, run3d);
  else
    parallelFor(in3d.size(), [&](std::size_t m) {
      run3d(m, nodes[pairs[in3d[m]].second].target3d);
    });
  if (timing) timing->classifier = secondsSince(t0);
  std::size_t next = 0;  // the next pair in 2D
  for (std::size_t i = first; i < last; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      if (next < pairs.size() && pairs[next] == std::pair<std::uint32_t, std::uint32_t>(
                                                    static_cast<std::uint32_t>(i),
                                                    static_cast<std::uint32_t>(j))) {
        sink(out[next++]);
        continue;
      }
      PairResult r;
      gate(i, j, r);
      sink(r);
    }
}

std::vector<PairResult> matchAll(const std::vector<PreparedNode>& nodes, const MatcherModel& model,
                                 const MatchSettings& s, MatchTiming* timing,
                                 const RetrievalSet* retrieval, const Target3dLoader* targets) {
  std::vector<PairResult> out;
  out.reserve(nodes.size() * (nodes.empty() ? 0 : nodes.size() - 1));
  matchAll(nodes, model, s, [&](const PairResult& r) { out.push_back(r); }, timing, retrieval,
           targets);
  return out;
}

}  // namespace mineloop::matcher
