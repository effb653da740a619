#include "matcher/scancontext.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>

#include "common/stopwatch.hpp"
#include "matcher/parallel.hpp"

namespace mineloop::matcher {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void checkSettings(const ScanContextSettings& s) {
  if (s.rings < 1 || s.sectors < 1 || !(s.max_range > 0.0) || !(s.max_height > 0.0) ||
      !(s.floor_quantile >= 0.0 && s.floor_quantile <= 1.0))
    throw std::invalid_argument("scan context settings out of range");
}

/// The `q` quantile of `z` (the element of rank floor(q (n - 1))), 0 when there is none.
double lowQuantile(std::vector<double> z, double q) {
  if (z.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(std::floor(q * static_cast<double>(z.size() - 1)));
  std::nth_element(z.begin(), z.begin() + k, z.end());
  return z[static_cast<std::size_t>(k)];
}

/// Azimuth in [0, 2 pi) from +x towards +y [rad].
double azimuth(const Eigen::Vector3d& p) {
  const double a = std::atan2(p.y(), p.x());
  return a < 0.0 ? a + kTwoPi : a;
}

/// The grid with each non-empty column scaled to unit length (empty ones stay 0), and which
/// columns are non-empty.
std::pair<Eigen::MatrixXd, std::vector<char>> unitColumns(const Eigen::MatrixXd& bins) {
  Eigen::MatrixXd unit = bins;
  std::vector<char> filled(static_cast<std::size_t>(bins.cols()), 0);
  for (Eigen::Index c = 0; c < bins.cols(); ++c) {
    const double norm = bins.col(c).norm();
    if (norm == 0.0) continue;
    unit.col(c) /= norm;
    filled[static_cast<std::size_t>(c)] = 1;
  }
  return {std::move(unit), std::move(filled)};
}

}  // namespace

ScanContextSettings scanContextSettings(const ParamValues& p) {
  ScanContextSettings s;
  s.rings = p.getInt("rings");
  s.sectors = p.getInt("sectors");
  s.max_range = p.get("max_range");
  s.max_height = p.get("max_height");
  s.floor_quantile = p.get("floor_quantile");
  return s;
}

// Sec. III-A: the scan is split into N_r x N_s bins of equal range and azimuth steps, each
// bin's value the largest height of its points, 0 for an empty bin. The paper takes the
// points' z; here heights are measured from the floor seen in the scan, so that the sensor's
// height above the floor drops out.
ScanContextDescriptor scanContext(const std::vector<Eigen::Vector3d>& points_node,
                                  const ScanContextSettings& s) {
  checkSettings(s);
  std::vector<std::pair<double, const Eigen::Vector3d*>> in_range;  // (range [m], point)
  std::vector<double> z;
  for (const Eigen::Vector3d& p : points_node) {
    const double range = p.head<2>().norm();
    if (!p.allFinite() || !(range < s.max_range)) continue;
    in_range.emplace_back(range, &p);
    z.push_back(p.z());
  }
  ScanContextDescriptor d;
  d.floor_z = lowQuantile(std::move(z), s.floor_quantile);
  d.bins = Eigen::MatrixXd::Zero(s.rings, s.sectors);
  const double ring_step = s.max_range / s.rings, sector_step = kTwoPi / s.sectors;
  for (const auto& [range, p] : in_range) {
    const int r = std::min(static_cast<int>(range / ring_step), s.rings - 1);
    const int c = std::min(static_cast<int>(azimuth(*p) / sector_step), s.sectors - 1);
    const double h = std::clamp(p->z() - d.floor_z, 0.0, s.max_height);
    d.bins(r, c) = std::max(d.bins(r, c), h);
  }
  d.ring_key = d.bins.rowwise().mean();
  return d;
}

// Eq. 5: d = mean over the compared sectors of 1 - c_a . c_b / (|c_a| |c_b|); eq. 6: the
// minimum over the column shifts of b, whose argmin n* gives the yaw. Every cosine comes from
// one product of the unit-column grids, so each shift costs N_s additions.
ScanContextDistance scanContextDistance(const ScanContextDescriptor& a,
                                        const ScanContextDescriptor& b) {
  if (a.bins.rows() != b.bins.rows() || a.bins.cols() != b.bins.cols())
    throw std::invalid_argument("scan contexts of different sizes");
  const auto n = static_cast<int>(a.bins.cols());
  if (n == 0) return {};  // no column: distance 1
  const auto [ua, fa] = unitColumns(a.bins);
  const auto [ub, fb] = unitColumns(b.bins);
  const Eigen::MatrixXd cosine = ua.transpose() * ub;  // (s, m): cos(a_s, b_m)
  ScanContextDistance best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int shift = 0; shift < n; ++shift) {
    double sum = 0.0;
    int compared = 0;
    for (int s = 0, m = shift; s < n; ++s, m = m + 1 == n ? 0 : m + 1) {  // m = s + shift mod n
      if (!fa[s] || !fb[m]) continue;  // an empty column: nothing to compare
      sum += std::clamp(1.0 - cosine(s, m), 0.0, 1.0);
      ++compared;
    }
    const double d = compared > 0 ? sum / compared : 1.0;
    if (d < best.distance) {
      best.distance = d;
      best.shift = shift;
    }
  }
  const double yaw = kTwoPi * best.shift / n;
  best.yaw_rad = yaw > std::numbers::pi ? yaw - kTwoPi : yaw;
  return best;
}

ScanContextMatcher::ScanContextMatcher(ParamValues params)
    : ThresholdMatcher("scancontext", "distance", std::move(params)) {}

std::vector<FeatureDecl> ScanContextMatcher::features() const {
  return {{"sc_distance", 6, {}}, {"yaw_deg", 3, {}}, {"ring_key_distance", 6, {}}};
}

namespace {

/// Pair (source a, target b). The features are computed for every pair, like radius_only's;
/// only pairs of equal degree are compared (score, stage 1, transform).
PairScore scorePair(const NodeRecord& a, const NodeRecord& b, const ScanContextDescriptor& da,
                    const ScanContextDescriptor& db) {
  const ScanContextDistance d = scanContextDistance(da, db);
  PairScore p;
  p.i = a.id;
  p.j = b.id;
  p.features = {d.distance, d.yaw_rad * 180.0 / std::numbers::pi,
                (da.ring_key - db.ring_key).norm()};
  if (a.degree != b.degree) {
    p.stage = 0;
    p.score = ThresholdMatcher::kNotCompared;
    return p;
  }
  p.stage = 1;
  p.score = 1.0 - d.distance;
  // The target's column s + n* sees what the source's column s sees: p_target = R_z(yaw) p_source.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(d.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.T_target_source = T;
  return p;
}

}  // namespace

ScoreRun ScanContextMatcher::scorePairs(const std::vector<NodeRecord>& nodes) const {
  const ScanContextSettings s = scanContextSettings(params());  // loadModel may change them
  const std::size_t n = nodes.size();
  auto t0 = std::chrono::steady_clock::now();
  std::vector<ScanContextDescriptor> desc(n);
  parallelFor(n, [&](std::size_t k) { desc[k] = scanContext(nodes[k].points3d, s); });
  ScoreRun run;
  run.timing.emplace_back("descriptor", secondsSince(t0));
  t0 = std::chrono::steady_clock::now();
  std::vector<PairScore> pairs(n * (n > 0 ? n - 1 : 0));  // i major, j minor, j != i
  parallelFor(pairs.size(), [&](std::size_t k) {
    const std::size_t i = k / (n - 1), r = k % (n - 1), j = r < i ? r : r + 1;
    pairs[k] = scorePair(nodes[i], nodes[j], desc[i], desc[j]);
  });
  run.pairs = PairScores(pairs);
  run.timing.emplace_back("pairs", secondsSince(t0));
  return run;
}

std::vector<ParamDecl> scanContextParams() {
  using T = ParamDecl::Type;
  return {
      {"rings", T::kInt, "", 20, 1, 200,
       "radial bins over [0, max_range]: 20 (the paper's) gives 1.5 m rings over 30 m, a "
       "quarter of a 6 m entry, so a rib and the entry beside it fall in different rings"},
      {"sectors", T::kInt, "", 60, 1, 720,
       "azimuth bins (the paper's 60): 6 deg, the yaw resolution; a 6 m entry seen from 15 m "
       "still spans about 4 sectors"},
      {"max_range", T::kFloat, "m", 30.0, 0.1, 200.0,
       "horizontal range of the descriptor: the LMS-200's indoor reach, about one pillar "
       "length and an entry (the paper's 80 m is outdoor)"},
      {"max_height", T::kFloat, "m", 3.0, 0.1, 20.0,
       "heights above the floor are clamped to [0, max_height]: a ~2 m seam with headroom"},
      {"floor_quantile", T::kFloat, "", 0.05, 0.0, 0.5,
       "the floor level is this quantile of z over the points within max_range: low, yet above "
       "the few returns below the floor (noise, mixed pixels)"},
  };
}

MatcherInfo scanContextInfo() {
  return {"scancontext",
          "Scan Context (Kim and Kim 2018): polar grid of the largest height above the floor "
          "around the node, compared under every column shift; no 2D map, no ICP",
          scanContextParams(),
          [](const ParamValues& p) { return std::make_unique<ScanContextMatcher>(p); }};
}

}  // namespace mineloop::matcher
