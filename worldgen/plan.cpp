#include "worldgen/plan.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <queue>
#include <set>
#include <tuple>
#include <sstream>
#include <stdexcept>

#include "common/error.hpp"
#include "common/rng.hpp"
#include "worldgen/plan_ops.hpp"

namespace mineloop::worldgen {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

std::string cellName(int row, int col) {
  return "(" + std::to_string(row) + "," + std::to_string(col) + ")";
}

Eigen::Matrix2d rotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return r;
}

/// Spalled corners: cut each corner by a chamfer of random size along both edges.
Polygon2 chamferCorners(const Polygon2& polygon, Rng& rng, double max_cut) {
  if (max_cut <= 0.0) return polygon;
  Polygon2 out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& prev = polygon[(i + n - 1) % n];
    const Vec2& p = polygon[i];
    const Vec2& next = polygon[(i + 1) % n];
    const double limit = 0.3 * std::min((p - prev).norm(), (next - p).norm());
    const double cut_a = std::min(limit, rng.uniform(0.15, 1.0) * max_cut);
    const double cut_b = std::min(limit, rng.uniform(0.15, 1.0) * max_cut);
    out.push_back(p + (prev - p).normalized() * cut_a);
    out.push_back(p + (next - p).normalized() * cut_b);
  }
  return out;
}

/// Multi-scale rib roughness: densify each edge and displace the new vertices along the edge
/// normal by fractal noise of the arclength. Displacement tapers to 0 at the corners, so the
/// outline stays simple where edges meet.
Polygon2 roughen(const Polygon2& polygon, std::vector<int>& labels, std::uint64_t seed,
                 const MineSettings::Roughness& r) {
  if (r.amplitude <= 0.0) return polygon;  // smooth ribs: no collinear vertices to add
  const double seg = r.segment_length;
  Polygon2 out;
  std::vector<int> out_labels;
  const std::size_t n = polygon.size();
  double s0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    const double len = (b - a).norm();
    const Vec2 dir = (b - a) / len;
    const Vec2 normal(dir.y(), -dir.x());
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / seg)));
    // Fade over a few amplitudes, so neighbouring edges cannot cross at sharp corners.
    const double taper = std::min(std::max(1.0, 4.0 * r.amplitude), 0.5 * len);
    out.push_back(a);
    out_labels.push_back(labels[i]);
    for (int k = 1; k < pieces; ++k) {
      const double t = len * k / pieces;
      const double edge_dist = std::min(t, len - t);
      const double w = std::clamp(edge_dist / taper, 0.0, 1.0);
      const double fade = w * w * (3.0 - 2.0 * w);
      const double d = r.amplitude > 0.0
                           ? r.amplitude * fade * fractalNoise1(seed, s0 + t, r.wavelength, r.octaves)
                           : 0.0;
      out.push_back(a + dir * t + normal * d);
      out_labels.push_back(labels[i]);
    }
    s0 += len;
  }
  labels = std::move(out_labels);
  return out;
}

/// The label of each edge of a ring of the free space: the solid whose outline it lies on.
std::vector<int> labelEdges(const Polygon2& ring, const std::vector<Polygon2>& solids,
                            const std::vector<int>& solid_labels, const Polygon2& container) {
  std::vector<int> labels(ring.size(), 0);
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Vec2 mid = 0.5 * (ring[k] + ring[(k + 1) % ring.size()]);
    double best = distanceToOutline(mid, container);
    int label = 0;
    for (std::size_t s = 0; s < solids.size(); ++s) {
      const double d = distanceToOutline(mid, solids[s]);
      if (d < best) {
        best = d;
        label = solid_labels[s];
      }
    }
    labels[k] = label;
  }
  return labels;
}

struct Box {
  Vec2 lo, hi;
  bool near(const Vec2& p, double margin) const {
    return p.x() >= lo.x() - margin && p.y() >= lo.y() - margin && p.x() <= hi.x() + margin &&
           p.y() <= hi.y() + margin;
  }
  bool near(const Box& o, double margin) const {
    return o.lo.x() <= hi.x() + margin && o.hi.x() >= lo.x() - margin &&
           o.lo.y() <= hi.y() + margin && o.hi.y() >= lo.y() - margin;
  }
};

Box boxOf(const Polygon2& polygon) {
  Box b{polygon.front(), polygon.front()};
  for (const Vec2& p : polygon) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  return b;
}

double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  // Segments in the plan never cross (checked by the polygon operations), so the distance is
  // attained at an endpoint.
  return std::min({distanceToSegment(a, c, d), distanceToSegment(b, c, d),
                   distanceToSegment(c, a, b), distanceToSegment(d, a, b)});
}

double outlineDistance(const Polygon2& p, const Polygon2& q) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = 0; j < q.size(); ++j) {
      best = std::min(best, segmentDistance(p[i], p[(i + 1) % p.size()], q[j],
                                            q[(j + 1) % q.size()]));
    }
  }
  return best;
}

/// Grid connectivity of the corridor network, used to refuse stress layouts that cut the mine
/// in two before any geometry is built. Nodes are grid crossings (rows+1) x (cols+1).
class CrossingGraph {
 public:
  CrossingGraph(int rows, int cols) : rows_(rows), cols_(cols) {}
  int node(int i, int j) const { return i * (cols_ + 1) + j; }
  int nodes() const { return (rows_ + 1) * (cols_ + 1); }

  /// The two crossings a corridor segment joins.
  std::pair<int, int> ends(const CorridorSegment& s) const {
    if (s.axis == CorridorSegment::Axis::kAlongY) {
      return {node(s.row, s.col + 1), node(s.row + 1, s.col + 1)};
    }
    return {node(s.row + 1, s.col), node(s.row + 1, s.col + 1)};
  }

  bool connected(const std::vector<std::pair<int, int>>& edges) const {
    std::vector<std::vector<int>> adj(nodes());
    for (auto [a, b] : edges) {
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
    std::vector<bool> seen(nodes(), false);
    std::queue<int> q;
    q.push(0);
    seen[0] = true;
    int count = 1;
    while (!q.empty()) {
      const int u = q.front();
      q.pop();
      for (int v : adj[u]) {
        if (!seen[v]) {
          seen[v] = true;
          ++count;
          q.push(v);
        }
      }
    }
    return count == nodes();
  }

 private:
  int rows_, cols_;
};

std::vector<CorridorSegment> allSegments(int rows, int cols) {
  std::vector<CorridorSegment> out;
  for (int i = 0; i < rows; ++i) {
    for (int j = -1; j < cols; ++j) out.push_back({CorridorSegment::Axis::kAlongY, i, j});
  }
  for (int i = -1; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) out.push_back({CorridorSegment::Axis::kAlongX, i, j});
  }
  return out;
}

bool hasCell(const std::vector<std::pair<int, int>>& cells, int r, int c) {
  return std::find(cells.begin(), cells.end(), std::make_pair(r, c)) != cells.end();
}

/// Cells on either side of a corridor segment (off-grid cells mean the boundary).
std::pair<std::pair<int, int>, std::pair<int, int>> sides(const CorridorSegment& s) {
  if (s.axis == CorridorSegment::Axis::kAlongY) return {{s.row, s.col}, {s.row, s.col + 1}};
  return {{s.row, s.col}, {s.row + 1, s.col}};
}

}  // namespace

const char* toString(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kBoundary: return "boundary";
    case ObstacleKind::kPillar: return "pillar";
    case ObstacleKind::kSliver: return "sliver";
    case ObstacleKind::kMerged: return "merged";
  }
  return "?";
}

const char* toString(ClutterKind kind) {
  switch (kind) {
    case ClutterKind::kProp: return "prop";
    case ClutterKind::kCrib: return "crib";
    case ClutterKind::kRubble: return "rubble";
    case ClutterKind::kFallDebris: return "fall_debris";
  }
  return "?";
}

MineSettings applyUniform(MineSettings s) {
  if (!s.uniform) return s;
  s.variation = {0.0, 0.0, 0.0};
  s.roughness.amplitude = 0.0;
  s.roughness.corner_spall = 0.0;
  s.floor.amplitude = 0.0;
  s.roof.amplitude = 0.0;
  s.clutter.props_per_100m = 0.0;
  s.clutter.cribs_per_100m = 0.0;
  s.clutter.rubble_per_100m = 0.0;
  return s;
}

namespace {
double sinCrosscut(const MineSettings& s) { return std::sin(s.crosscut_angle_deg * kDeg); }
double crosscutGap(const MineSettings& s) { return s.entry_width / sinCrosscut(s); }
double cellX(const MineSettings& s, int col) {
  return crosscutGap(s) + 0.5 * s.pillar_width + col * (s.pillar_width + crosscutGap(s));
}
double cellY(const MineSettings& s, int row) {
  return s.entry_width + 0.5 * s.pillar_length + row * (s.pillar_length + s.entry_width);
}
}  // namespace

Vec2 Plan::cellCenter(int row, int col) const {
  return shear * Vec2(cellX(settings, col), cellY(settings, row));
}

Vec2 Plan::crossingCenter(int row, int col) const {
  const MineSettings& s = settings;
  return shear * Vec2(0.5 * crosscutGap(s) + col * (s.pillar_width + crosscutGap(s)),
                      0.5 * s.entry_width + row * (s.pillar_length + s.entry_width));
}

StressLayout drawStressLayout(const MineSettings& s, std::uint64_t seed) {
  StressLayout out;
  Rng rng(seed, "worldgen.stress");
  Rng cells = rng.fork(0), merges = rng.fork(1), falls = rng.fork(2);
  for (int i = 0; i < s.rows; ++i) {
    for (int j = 0; j < s.cols; ++j) {
      const bool missing = cells.bernoulli(s.stress.missing_pillar);
      const bool sliver = cells.bernoulli(s.stress.sliver_pillar);
      if (missing) {
        out.missing.emplace_back(i, j);
      } else if (sliver) {
        out.slivers.emplace_back(i, j);
      }
    }
  }
  auto usable = [&](int i, int j) {
    return !hasCell(out.missing, i, j) && !hasCell(out.slivers, i, j);
  };
  for (int i = 0; i < s.rows; ++i) {
    for (int j = 0; j + 1 < s.cols; ++j) {
      const bool draw = merges.bernoulli(s.stress.merged_pillars);
      const bool taken = hasCell(out.merged, i, j) || hasCell(out.merged, i, j - 1);
      if (draw && !taken && usable(i, j) && usable(i, j + 1)) out.merged.emplace_back(i, j);
    }
  }
  // Roof falls, accepted one at a time while the corridor network stays connected.
  const CrossingGraph graph(s.rows, s.cols);
  auto key = [](const CorridorSegment& c) { return std::make_tuple(c.axis, c.row, c.col); };
  std::set<std::tuple<CorridorSegment::Axis, int, int>> merged_pieces;
  for (auto [mi, mj] : out.merged) merged_pieces.insert({CorridorSegment::Axis::kAlongY, mi, mj});
  const std::vector<CorridorSegment> segments = allSegments(s.rows, s.cols);
  auto openEdges = [&](const std::vector<CorridorSegment>& blocked) {
    std::set<std::tuple<CorridorSegment::Axis, int, int>> closed = merged_pieces;
    for (const CorridorSegment& b : blocked) closed.insert(key(b));
    std::vector<std::pair<int, int>> edges;
    for (const CorridorSegment& seg : segments) {
      if (!closed.count(key(seg))) edges.push_back(graph.ends(seg));
    }
    for (auto [mi, mj] : out.missing) {  // a missing pillar joins its four crossings
      edges.emplace_back(graph.node(mi, mj), graph.node(mi + 1, mj + 1));
      edges.emplace_back(graph.node(mi + 1, mj), graph.node(mi, mj + 1));
    }
    return edges;
  };
  for (const CorridorSegment& seg : segments) {
    if (!falls.bernoulli(s.stress.roof_fall)) continue;
    const auto [a, b] = sides(seg);
    if (hasCell(out.missing, a.first, a.second) || hasCell(out.missing, b.first, b.second)) {
      continue;  // rubble would reach into the room
    }
    if (hasCell(out.slivers, a.first, a.second) || hasCell(out.slivers, b.first, b.second)) {
      continue;  // rubble reaching to a sliver's centre would poke out into the next corridor
    }
    if (seg.axis == CorridorSegment::Axis::kAlongY && hasCell(out.merged, seg.row, seg.col)) {
      continue;  // already solid
    }
    std::vector<CorridorSegment> trial = out.falls;
    trial.push_back(seg);
    if (graph.connected(openEdges(trial))) out.falls = std::move(trial);
  }
  return out;
}

FreeSpace freeSpace(const Plan& plan) {
  FreeSpace fs;
  fs.outer = plan.boundary.outline;
  for (const Obstacle& o : plan.pillars) {
    fs.holes.push_back(o.outline);
    fs.hole_is_clutter.push_back(false);
  }
  for (const ClutterItem& c : plan.clutter) {
    if (c.footprint.empty()) continue;
    fs.holes.push_back(c.footprint);
    fs.hole_is_clutter.push_back(true);
  }
  return fs;
}

namespace {

void validateNominal(const MineSettings& s) {
  auto fail = [](const std::string& msg) { throw InputError(msg); };
  if (s.entry_width < s.min_passage) {
    fail("mine.entry_width = " + fmt(s.entry_width) + " m is narrower than the vehicle needs (" +
         fmt(s.min_passage) + " m = vehicle.width + 2 x vehicle.clearance)");
  }
  if (s.pillar_width < s.entry_width || s.pillar_length < s.entry_width) {
    fail("mine.pillar_width = " + fmt(s.pillar_width) + " m and mine.pillar_length = " +
         fmt(s.pillar_length) + " m must be at least mine.entry_width = " + fmt(s.entry_width) +
         " m (a room-and-pillar layout: pillars larger than the corridors between them)");
  }
  const double thin = std::max(1.0, 4.0 * s.roughness.amplitude);
  if (s.stress.sliver_pillar > 0.0 && s.stress.sliver_width < thin) {
    fail("mine.stress.sliver_width = " + fmt(s.stress.sliver_width) + " m is below " + fmt(thin) +
         " m (1 m, or 4 x mine.roughness.amplitude): the rough ribs would cross");
  }
  if (s.stress.roof_fall > 0.0 && s.stress.fall_length < thin) {
    fail("mine.stress.fall_length = " + fmt(s.stress.fall_length) + " m is below " + fmt(thin) +
         " m (1 m, or 4 x mine.roughness.amplitude): the rough ribs would cross");
  }
  if (s.stress.sliver_pillar > 0.0 && s.stress.sliver_width >= s.pillar_width) {
    fail("mine.stress.sliver_width = " + fmt(s.stress.sliver_width) +
         " m is not thinner than mine.pillar_width = " + fmt(s.pillar_width) + " m");
  }
  if (s.stress.roof_fall > 0.0 &&
      s.stress.fall_length >= 0.8 * std::min(s.pillar_width, s.pillar_length)) {
    fail("mine.stress.fall_length = " + fmt(s.stress.fall_length) +
         " m must be shorter than 0.8 x the smaller pillar side (" +
         fmt(0.8 * std::min(s.pillar_width, s.pillar_length)) + " m)");
  }
  if (s.roughness.amplitude > 0.0 && s.roughness.amplitude > 0.1 * s.entry_width) {
    fail("mine.roughness.amplitude = " + fmt(s.roughness.amplitude) +
         " m is more than a tenth of mine.entry_width");
  }
}

struct PillarDraft {
  int row, col;
  Polygon2 polygon;  ///< coarse, after variation and spalling
};

/// The pillars before the stress solids: size, position and rotation variation and spalled
/// corners, one fork of the stream "worldgen.pillars" per cell.
std::vector<PillarDraft> drawPillars(const Plan& plan, const StressLayout& stress,
                                     std::uint64_t seed) {
  const MineSettings& s = plan.settings;
  Rng pillar_rng(seed, "worldgen.pillars");
  std::vector<PillarDraft> drafts;
  for (int i = 0; i < s.rows; ++i) {
    for (int j = 0; j < s.cols; ++j) {
      Rng r = pillar_rng.fork(static_cast<std::uint64_t>(i * s.cols + j));
      if (hasCell(stress.missing, i, j)) continue;
      double w = s.pillar_width * std::max(0.5, 1.0 + r.normal(0.0, s.variation.size_sigma));
      const double l =
          s.pillar_length * std::max(0.5, 1.0 + r.normal(0.0, s.variation.size_sigma));
      if (hasCell(stress.slivers, i, j)) w = s.stress.sliver_width;
      const Vec2 offset(r.normal(0.0, s.variation.position_sigma),
                        r.normal(0.0, s.variation.position_sigma));
      const Eigen::Matrix2d rot = rotation(r.normal(0.0, s.variation.rotation_sigma_deg) * kDeg);
      const Vec2 center = plan.cellCenter(i, j) + offset;
      Polygon2 poly;
      for (const Vec2& corner : {Vec2(-w / 2, -l / 2), Vec2(w / 2, -l / 2), Vec2(w / 2, l / 2),
                                 Vec2(-w / 2, l / 2)}) {
        poly.push_back(center + rot * (plan.shear * corner));
      }
      const double spall = std::min(s.roughness.corner_spall, 0.25 * w);
      drafts.push_back({i, j, chamferCorners(poly, r, spall)});
    }
  }
  return drafts;
}

/// Refuses a pillar that reaches into the boundary rib or leaves the vehicle no passage to it.
void checkAgainstRib(const PillarDraft& d, const Polygon2& container, const MineSettings& s) {
  for (const Vec2& p : d.polygon) {
    if (!contains(container, p)) {
      throw InputError("pillar " + cellName(d.row, d.col) +
                       " overlaps the boundary rib (mine.variation.* too large for "
                       "mine.entry_width = " + fmt(s.entry_width) + " m)");
    }
  }
  const double to_rib = outlineDistance(d.polygon, container);
  if (to_rib < s.min_passage) {
    throw InputError("pillar " + cellName(d.row, d.col) + " leaves only " + fmt(to_rib) +
                     " m to the boundary rib; the vehicle needs " + fmt(s.min_passage) +
                     " m (raise mine.entry_width or lower mine.variation.*)");
  }
}

/// Refuses two neighbouring pillars that overlap or leave a passage the vehicle cannot take.
/// Every passage but a merged pair's must let it through, even where a roof fall later closes
/// it: the stub beside a fall is still driven into.
void checkPair(const PillarDraft& pa, const PillarDraft& pb, const MineSettings& s,
               const StressLayout& stress) {
  if (std::abs(pa.row - pb.row) > 1 || std::abs(pa.col - pb.col) > 1) return;
  if (interiorsOverlap(pa.polygon, pb.polygon)) {
    throw InputError("pillars " + cellName(pa.row, pa.col) + " and " + cellName(pb.row, pb.col) +
                     " overlap (raise mine.entry_width or lower mine.variation.*)");
  }
  const bool merged_pair = pa.row == pb.row && std::abs(pa.col - pb.col) == 1 &&
                           hasCell(stress.merged, pa.row, std::min(pa.col, pb.col));
  const double gap = outlineDistance(pa.polygon, pb.polygon);
  const double need = s.min_passage + 2.0 * s.roughness.amplitude;
  if (!merged_pair && gap < need) {
    throw InputError("pillars " + cellName(pa.row, pa.col) + " and " + cellName(pb.row, pb.col) +
                     " leave a passage of " + fmt(gap) + " m; the vehicle needs " +
                     fmt(s.min_passage) +
                     " m plus twice mine.roughness.amplitude (raise mine.entry_width or "
                     "lower mine.variation.*)");
  }
}

/// The solids cut from the container, each with its label for the GVD: merged pillars share
/// one, each roof fall has its own, the container (boundary) is 0.
struct Solids {
  std::vector<Polygon2> polygons;
  std::vector<int> labels;
};

/// The GVD label of each pillar's cell: its draft's number from 1, merged pairs sharing the
/// left one's.
std::map<std::pair<int, int>, int> cellLabels(const std::vector<PillarDraft>& drafts,
                                              const StressLayout& stress) {
  std::map<std::pair<int, int>, int> cell_label;
  for (std::size_t k = 0; k < drafts.size(); ++k) {
    cell_label[{drafts[k].row, drafts[k].col}] = static_cast<int>(k) + 1;
  }
  for (auto [i, j] : stress.merged) {
    const auto a = cell_label.find({i, j}), b = cell_label.find({i, j + 1});
    if (a == cell_label.end() || b == cell_label.end()) continue;  // refused by addBridges
    const int from = b->second, to = a->second;
    for (auto& [cell, label] : cell_label) {
      if (label == from) label = to;
    }
  }
  return cell_label;
}

/// The bridges of the merged pairs. Each spans the corridor between the facing sides, inset
/// from the ends so the merged block keeps the spalled outline.
void addBridges(const Plan& plan, const std::vector<PillarDraft>& drafts,
                const StressLayout& stress, const std::map<std::pair<int, int>, int>& cell_label,
                Solids& solids) {
  const MineSettings& s = plan.settings;
  auto drafted = [&](int i, int j) {
    return std::any_of(drafts.begin(), drafts.end(),
                       [&](const PillarDraft& d) { return d.row == i && d.col == j; });
  };
  for (auto [i, j] : stress.merged) {
    if (!drafted(i, j) || !drafted(i, j + 1)) {
      throw InputError("merged pillars " + cellName(i, j) + "+" + cellName(i, j + 1) +
                       " name a missing or off-grid pillar");
    }
    Polygon2 bridge;
    const double y0 = cellY(s, i) - 0.4 * s.pillar_length, y1 = cellY(s, i) + 0.4 * s.pillar_length;
    for (const Vec2& c : {Vec2(cellX(s, j), y0), Vec2(cellX(s, j + 1), y0),
                          Vec2(cellX(s, j + 1), y1), Vec2(cellX(s, j), y1)}) {
      bridge.push_back(plan.shear * c);
    }
    solids.polygons.push_back(bridge);
    solids.labels.push_back(cell_label.at({i, j}));
  }
}

/// A roof fall across one corridor segment: its footprint, over the corridor's whole width
/// (and 5 m past the boundary rib), and its two faces with their outward directions.
RoofFall roofFall(const Plan& plan, const CorridorSegment& seg, double width, double height) {
  const MineSettings& s = plan.settings;
  const double half = 0.5 * s.stress.fall_length;
  RoofFall fall;
  fall.segment = seg;
  std::vector<Vec2> grid_poly;
  if (seg.axis == CorridorSegment::Axis::kAlongY) {
    if (seg.row < 0 || seg.row >= s.rows || seg.col < -1 || seg.col >= s.cols) {
      throw InputError("roof fall names an off-grid corridor segment");
    }
    const double x0 = seg.col >= 0 ? cellX(s, seg.col) : -5.0;
    const double x1 = seg.col + 1 < s.cols ? cellX(s, seg.col + 1) : width + 5.0;
    const double yc = cellY(s, seg.row);
    grid_poly = {{x0, yc - half}, {x1, yc - half}, {x1, yc + half}, {x0, yc + half}};
    const double xm =
        (seg.col >= 0 ? cellX(s, seg.col) + 0.5 * s.pillar_width : 0.0) + 0.5 * crosscutGap(s);
    fall.faces = {plan.shear * Vec2(xm, yc - half), plan.shear * Vec2(xm, yc + half)};
    fall.face_dirs = {(plan.shear * Vec2(0, -1)).normalized(),
                      (plan.shear * Vec2(0, 1)).normalized()};
  } else {
    if (seg.row < -1 || seg.row >= s.rows || seg.col < 0 || seg.col >= s.cols) {
      throw InputError("roof fall names an off-grid corridor segment");
    }
    const double y0 = seg.row >= 0 ? cellY(s, seg.row) : -5.0;
    const double y1 = seg.row + 1 < s.rows ? cellY(s, seg.row + 1) : height + 5.0;
    const double xc = cellX(s, seg.col);
    grid_poly = {{xc - half, y0}, {xc + half, y0}, {xc + half, y1}, {xc - half, y1}};
    const double ym =
        (seg.row >= 0 ? cellY(s, seg.row) + 0.5 * s.pillar_length : 0.0) + 0.5 * s.entry_width;
    fall.faces = {plan.shear * Vec2(xc - half, ym), plan.shear * Vec2(xc + half, ym)};
    fall.face_dirs = {(plan.shear * Vec2(-1, 0)).normalized(),
                      (plan.shear * Vec2(1, 0)).normalized()};
  }
  for (const Vec2& p : grid_poly) fall.footprint.push_back(plan.shear * p);
  return fall;
}

/// The obstacles of the free space: the boundary rib and the holes, each hole named by the
/// cells of the pillars inside it (a pillar joined to the rib by a fall is the rib's), sorted
/// by its first cell and given its kind.
void placeObstacles(Plan& plan, const FreeComponent& free, const Solids& solids,
                    const Polygon2& container, const std::vector<PillarDraft>& drafts,
                    const StressLayout& stress) {
  plan.boundary.id = 0;
  plan.boundary.kind = ObstacleKind::kBoundary;
  plan.boundary.outline = free.outer;
  plan.boundary.edge_labels = labelEdges(free.outer, solids.polygons, solids.labels, container);
  std::vector<Obstacle> holes;
  for (const Polygon2& h : free.holes) {
    Obstacle o;
    o.outline = h;
    o.edge_labels = labelEdges(h, solids.polygons, solids.labels, container);
    holes.push_back(std::move(o));
  }
  for (const PillarDraft& d : drafts) {
    // The drawn pillar's centroid, which lies inside it (a sliver or an offset pillar need
    // not cover its nominal cell centre).
    Vec2 center = Vec2::Zero();
    for (const Vec2& p : d.polygon) center += p;
    center /= static_cast<double>(d.polygon.size());
    const auto hole = std::find_if(holes.begin(), holes.end(),
                                   [&](const Obstacle& o) { return contains(o.outline, center); });
    (hole != holes.end() ? hole->cells : plan.boundary.cells).emplace_back(d.row, d.col);
  }
  std::erase_if(holes, [](const Obstacle& o) { return o.cells.empty(); });
  std::sort(holes.begin(), holes.end(),
            [](const Obstacle& a, const Obstacle& b) { return a.cells.front() < b.cells.front(); });
  for (std::size_t k = 0; k < holes.size(); ++k) {
    Obstacle& o = holes[k];
    o.id = static_cast<int>(k) + 1;
    if (o.cells.size() > 1) {
      o.kind = ObstacleKind::kMerged;
    } else if (hasCell(stress.slivers, o.cells[0].first, o.cells[0].second)) {
      o.kind = ObstacleKind::kSliver;
    } else {
      o.kind = ObstacleKind::kPillar;
    }
  }
  plan.pillars = std::move(holes);
}

}  // namespace

Plan generatePlan(const MineSettings& settings_in, const StressLayout& stress, std::uint64_t seed) {
  const MineSettings s = applyUniform(settings_in);
  validateNominal(s);
  Plan plan;
  plan.settings = s;
  const double angle = s.crosscut_angle_deg * kDeg;
  // cot(90 deg) is 6e-17 in floating point: keep a right-angled grid exactly axis-aligned.
  const double cot = s.crosscut_angle_deg == 90.0 ? 0.0 : std::cos(angle) / std::sin(angle);
  plan.shear << 1.0, cot, 0.0, 1.0;
  const double width = s.cols * s.pillar_width + (s.cols + 1) * crosscutGap(s);  // grid frame [m]
  const double height = s.rows * s.pillar_length + (s.rows + 1) * s.entry_width;
  Polygon2 container;
  for (const Vec2& c : {Vec2(0, 0), Vec2(width, 0), Vec2(width, height), Vec2(0, height)}) {
    container.push_back(plan.shear * c);
  }

  const std::vector<PillarDraft> drafts = drawPillars(plan, stress, seed);
  for (const PillarDraft& d : drafts) checkAgainstRib(d, container, s);
  for (std::size_t a = 0; a < drafts.size(); ++a) {
    for (std::size_t b = a + 1; b < drafts.size(); ++b) checkPair(drafts[a], drafts[b], s, stress);
  }

  // Stress solids (merge bridges, roof falls) cut with the pillars from the container: the
  // free space's rings are the obstacles.
  const std::map<std::pair<int, int>, int> cell_label = cellLabels(drafts, stress);
  Solids solids;
  for (const PillarDraft& d : drafts) {
    solids.polygons.push_back(d.polygon);
    solids.labels.push_back(cell_label.at({d.row, d.col}));
  }
  addBridges(plan, drafts, stress, cell_label, solids);
  for (const CorridorSegment& seg : stress.falls) {
    plan.falls.push_back(roofFall(plan, seg, width, height));
    solids.polygons.push_back(plan.falls.back().footprint);
    solids.labels.push_back(100000 + static_cast<int>(plan.falls.size()) - 1);
  }
  const std::vector<FreeComponent> components = subtractSolids(container, solids.polygons);
  if (components.size() != 1) {
    throw InputError("the mine is not connected: the free space falls into " +
                     std::to_string(components.size()) +
                     " pieces (too many mine.stress.roof_fall or merged pillars)");
  }
  placeObstacles(plan, components.front(), solids, container, drafts, stress);
  finishPlan(plan, s, seed);
  return plan;
}

namespace {

/// Every passage between distinct obstacles wide enough for the vehicle, allowing for the
/// roughness to come.
void checkPassages(const Plan& plan, const MineSettings& s) {
  {
    std::vector<const Obstacle*> all{&plan.boundary};
    for (const Obstacle& o : plan.pillars) all.push_back(&o);
    std::vector<Box> boxes;
    for (const Obstacle* o : all) boxes.push_back(boxOf(o->outline));
    const double need = s.min_passage + 2.0 * s.roughness.amplitude;
    for (std::size_t a = 0; a < all.size(); ++a) {
      for (std::size_t b = a + 1; b < all.size(); ++b) {
        if (a != 0 && !boxes[a].near(boxes[b], need)) continue;
        const double gap = outlineDistance(all[a]->outline, all[b]->outline);
        if (gap < need) {
          throw InputError("obstacles " + std::to_string(all[a]->id) + " and " +
                           std::to_string(all[b]->id) + " leave a passage of " + fmt(gap) +
                           " m; the vehicle needs " + fmt(s.min_passage) +
                           " m plus twice mine.roughness.amplitude");
        }
      }
    }
  }

}

/// Multi-scale rib roughness on every outline (stream "worldgen.ribs").
void roughenRibs(Plan& plan, const MineSettings& s, std::uint64_t seed) {
  Rng rib_rng(seed, "worldgen.ribs");
  // Streams keyed by the obstacle's first cell, so one more stress feature elsewhere does
  // not change every rib.
  plan.boundary.outline =
      roughen(plan.boundary.outline, plan.boundary.edge_labels, rib_rng.fork(0).next(), s.roughness);
  for (Obstacle& o : plan.pillars) {
    // A plan read from a file has no grid cells: its pillars are keyed by id.
    const auto cell = o.cells.empty() ? static_cast<std::uint64_t>(s.rows) * s.cols + o.id
                                      : static_cast<std::uint64_t>(o.cells.front().first * s.cols +
                                                                   o.cells.front().second);
    o.outline = roughen(o.outline, o.edge_labels, rib_rng.fork(1 + cell).next(), s.roughness);
  }

}

/// The free space of a plan as clutter sees it: the clearance to the ribs, whether a point is
/// free, and the ribs laid end to end for drawing a point along them uniformly by length.
class RibSpace {
 public:
  explicit RibSpace(const Plan& plan) {
    obstacles_.push_back(&plan.boundary);
    for (const Obstacle& o : plan.pillars) obstacles_.push_back(&o);
    for (const Obstacle* o : obstacles_) {
      boxes_.push_back(boxOf(o->outline));
      double len = 0.0;
      for (std::size_t k = 0; k < o->outline.size(); ++k) {
        len += (o->outline[(k + 1) % o->outline.size()] - o->outline[k]).norm();
      }
      perimeters_.push_back(len);
      total_rib_ += len;
    }
  }

  double totalRib() const { return total_rib_; }  ///< [m]

  /// Distance from p to the nearest rib other than obstacle `skip_id`, at most `limit` [m].
  double clearance(const Vec2& p, int skip_id, double limit) const {
    double best = limit;
    for (std::size_t k = 0; k < obstacles_.size(); ++k) {
      if (obstacles_[k]->id == skip_id) continue;
      if (k != 0 && !boxes_[k].near(p, best)) continue;
      best = std::min(best, distanceToOutline(p, obstacles_[k]->outline));
    }
    return best;
  }

  bool inFree(const Vec2& p) const {
    if (!contains(obstacles_[0]->outline, p)) return false;
    for (std::size_t k = 1; k < obstacles_.size(); ++k) {
      if (boxes_[k].near(p, 0.0) && contains(obstacles_[k]->outline, p)) return false;
    }
    return true;
  }

  /// A point on the ribs at arc length u [m] along them all.
  struct RibPoint {
    const Obstacle* obstacle;
    Vec2 point;      ///< [m]
    Vec2 dir;        ///< along the rib's ring
    Vec2 into_free;  ///< unit normal into the free space
  };
  RibPoint ribPoint(double u) const {
    std::size_t k = 0;
    while (k + 1 < obstacles_.size() && u > perimeters_[k]) u -= perimeters_[k++];
    const Polygon2& ring = obstacles_[k]->outline;
    Vec2 a, b;
    for (std::size_t e = 0;; e = (e + 1) % ring.size()) {
      a = ring[e];
      b = ring[(e + 1) % ring.size()];
      const double len = (b - a).norm();
      if (u <= len || e + 1 == ring.size()) break;
      u -= len;
    }
    const Vec2 dir = (b - a).normalized();
    // Free space is left of the boundary's ring and right of a pillar's.
    const Vec2 into_free = k == 0 ? Vec2(-dir.y(), dir.x()) : Vec2(dir.y(), -dir.x());
    return {obstacles_[k], a + dir * std::min(u, (b - a).norm()), dir, into_free};
  }

 private:
  std::vector<const Obstacle*> obstacles_;  // the boundary first
  std::vector<Box> boxes_;
  std::vector<double> perimeters_;  // [m]
  double total_rib_ = 0.0;          // [m]
};

/// A prop (an octagon of radius 9-15 cm) or a crib (a square of side 1-1.6 m), in its own
/// frame; sets the item's kind and radius.
Polygon2 clutterShape(ClutterKind kind, Rng& rng, ClutterItem& item) {
  item.kind = kind;
  if (kind == ClutterKind::kProp) {
    item.radius = rng.uniform(0.09, 0.15);
    Polygon2 shape;
    for (int v = 0; v < 8; ++v) {
      const double t = v * std::numbers::pi / 4.0;
      shape.emplace_back(item.radius * std::cos(t), item.radius * std::sin(t));
    }
    return shape;
  }
  const double half = 0.5 * rng.uniform(1.0, 1.6);
  item.radius = half * std::sqrt(2.0);
  return {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
}

/// Up to `count` items of one kind against the ribs, at points drawn uniformly by rib length
/// (8 attempts per item): each clear of its own rib, of every other rib by a passage, and of
/// the items already placed by a passage.
void placeAlongRib(Plan& plan, const RibSpace& space, const MineSettings& s, ClutterKind kind,
                   int count, Rng rng) {
  int placed = 0;
  for (int attempt = 0; attempt < 8 * count && placed < count; ++attempt) {
    const RibSpace::RibPoint at = space.ribPoint(rng.uniform(0.0, space.totalRib()));
    ClutterItem item;
    const Polygon2 shape = clutterShape(kind, rng, item);
    item.center = at.point + at.into_free * (s.clutter.rib_offset + item.radius);
    const double host_gap = space.clearance(item.center, -1, 1e9);
    const double other_gap = space.clearance(item.center, at.obstacle->id, 1e9);
    if (!space.inFree(item.center) || host_gap < item.radius + 0.05 ||
        other_gap < item.radius + s.min_passage) {
      continue;
    }
    bool crowded = false;
    for (const ClutterItem& c : plan.clutter) {
      crowded |= (c.center - item.center).norm() < c.radius + item.radius + s.min_passage;
    }
    if (crowded) continue;
    Eigen::Matrix2d frame;
    frame << at.dir.x(), at.into_free.x(), at.dir.y(), at.into_free.y();
    for (const Vec2& v : shape) item.footprint.push_back(item.center + frame * v);
    if (signedArea(item.footprint) < 0.0) std::reverse(item.footprint.begin(), item.footprint.end());
    plan.clutter.push_back(std::move(item));
    ++placed;
  }
}

/// Rubble piles on the floor, as many per 100 m of corridor (free area / entry width) as asked,
/// at points drawn uniformly in the mine's box (50 attempts per pile).
void placeRubble(Plan& plan, const RibSpace& space, const MineSettings& s, Rng rng,
                 std::vector<Mound>& mounds) {
  double free_area = signedArea(plan.boundary.outline);
  for (const Obstacle& o : plan.pillars) free_area -= signedArea(o.outline);
  const double corridor_length = free_area / s.entry_width;
  const int count = static_cast<int>(std::lround(s.clutter.rubble_per_100m * corridor_length / 100.0));
  const Box box = boxOf(plan.boundary.outline);
  int placed = 0;
  for (int attempt = 0; attempt < 50 * count && placed < count; ++attempt) {
    const Vec2 p(rng.uniform(box.lo.x(), box.hi.x()), rng.uniform(box.lo.y(), box.hi.y()));
    const double radius = rng.uniform(0.5, 1.4);
    const double mound_height = rng.uniform(0.12, 0.4);
    if (!space.inFree(p) || space.clearance(p, -1, 1e9) < 0.3) continue;
    mounds.push_back({p, radius, mound_height});
    plan.clutter.push_back({ClutterKind::kRubble, p, {}, radius, mound_height});
    ++placed;
  }
}

/// One to three pieces of debris in front of each face of each roof fall.
void placeFallDebris(Plan& plan, const RibSpace& space, const MineSettings& s, Rng rng,
                     std::vector<Mound>& mounds) {
  for (const RoofFall& fall : plan.falls) {
    for (std::size_t f = 0; f < fall.faces.size(); ++f) {
      const Vec2 dir = fall.face_dirs[f];
      const Vec2 lateral(-dir.y(), dir.x());
      const int pieces = 1 + static_cast<int>(rng.below(3));
      for (int k = 0; k < pieces; ++k) {
        const Vec2 p = fall.faces[f] + dir * rng.uniform(0.3, 1.8) +
                       lateral * rng.uniform(-0.3, 0.3) * s.entry_width;
        const double radius = rng.uniform(0.6, 1.3);
        const double mound_height = rng.uniform(0.2, 0.5);
        if (!space.inFree(p)) continue;
        mounds.push_back({p, radius, mound_height});
        plan.clutter.push_back({ClutterKind::kFallDebris, p, {}, radius, mound_height});
      }
    }
  }
}

/// Props and cribs along the ribs, rubble on the floor, debris in front of each roof fall
/// (stream "worldgen.clutter", one fork each); returns the floor mounds they make.
std::vector<Mound> placeClutter(Plan& plan, const MineSettings& s, std::uint64_t seed) {
  const RibSpace space(plan);
  const Rng clutter_rng(seed, "worldgen.clutter");
  const double rib = space.totalRib();
  placeAlongRib(plan, space, s, ClutterKind::kProp,
                static_cast<int>(std::lround(s.clutter.props_per_100m * rib / 100.0)),
                clutter_rng.fork(0));
  placeAlongRib(plan, space, s, ClutterKind::kCrib,
                static_cast<int>(std::lround(s.clutter.cribs_per_100m * rib / 100.0)),
                clutter_rng.fork(1));
  std::vector<Mound> mounds;
  placeRubble(plan, space, s, clutter_rng.fork(2), mounds);
  placeFallDebris(plan, space, s, clutter_rng.fork(3), mounds);
  return mounds;
}

/// The roughened outlines must still be simple polygons.
void checkSimple(const Plan& plan) {
  // The roughened outlines must still be simple polygons.
  const std::string hint =
      " after roughening: lower mine.roughness.amplitude or raise mine.roughness.corner_spall";
  if (!isSimple(plan.boundary.outline)) throw InputError("the boundary rib self-intersects" + hint);
  for (const Obstacle& o : plan.pillars) {
    if (!isSimple(o.outline)) {
      throw InputError("the rib of obstacle " + std::to_string(o.id) + " self-intersects" + hint);
    }
  }
}

}  // namespace

void finishPlan(Plan& plan, const MineSettings& s, std::uint64_t seed) {
  checkPassages(plan, s);
  roughenRibs(plan, s, seed);
  std::vector<Mound> mounds = placeClutter(plan, s, seed);
  plan.terrain = Terrain(Rng(seed, "worldgen.terrain").next(), s.seam_height, s.floor, s.roof,
                         std::move(mounds));

  checkSimple(plan);
}

}  // namespace mineloop::worldgen
