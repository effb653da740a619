#include "apps/plan_json.hpp"

#include <cmath>
#include <map>
#include <numbers>

namespace mineloop::app {
namespace {

using nlohmann::json;

double round4(double v) { return std::round(v * 1e4) / 1e4; }

json point(const Vec2& p) { return json::array({round4(p.x()), round4(p.y())}); }

json ring(const Polygon2& polygon) {
  json out = json::array();
  for (const Vec2& p : polygon) out.push_back(point(p));
  return out;
}

json cells(const std::vector<std::pair<int, int>>& cs) {
  json out = json::array();
  for (auto [r, c] : cs) out.push_back(json::array({r, c}));
  return out;
}

const char* axisName(worldgen::CorridorSegment::Axis a) {
  return a == worldgen::CorridorSegment::Axis::kAlongX ? "along_x" : "along_y";
}

}  // namespace

json planJson(const Scenario& scenario, const worldgen::Mine& mine) {
  const worldgen::Plan& plan = mine.plan;
  json j;
  j["format"] = "mineloop.plan/1";
  j["name"] = scenario.name;
  j["seed"] = scenario.seed;
  j["frame"] = "mine frame: x along the entries, y across, z up; metres";
  if (plan.source.empty()) {
    j["grid"] = {{"rows", plan.settings.rows}, {"cols", plan.settings.cols}};
  } else {
    j["source"] = {{"file", plan.source}, {"origin", point(plan.source_origin)}};
  }
  j["boundary"] = {{"id", plan.boundary.id}, {"outline", ring(plan.boundary.outline)},
                   {"cells_joined", cells(plan.boundary.cells)}};
  json pillars = json::array();
  for (const worldgen::Obstacle& o : plan.pillars) {
    pillars.push_back({{"id", o.id},
                       {"kind", worldgen::toString(o.kind)},
                       {"cells", cells(o.cells)},
                       {"area_m2", round4(signedArea(o.outline))},
                       {"outline", ring(o.outline)}});
  }
  j["pillars"] = pillars;
  json clutter = json::array();
  for (const worldgen::ClutterItem& c : plan.clutter) {
    json item = {{"kind", worldgen::toString(c.kind)},
                 {"center", point(c.center)},
                 {"radius", round4(c.radius)}};
    if (c.height > 0.0) item["height"] = round4(c.height);
    if (!c.footprint.empty()) item["footprint"] = ring(c.footprint);
    clutter.push_back(item);
  }
  j["clutter"] = clutter;
  json falls = json::array();
  for (const worldgen::RoofFall& f : plan.falls) {
    json faces = json::array();
    for (const Vec2& p : f.faces) faces.push_back(point(p));
    falls.push_back({{"segment",
                      {{"axis", axisName(f.segment.axis)},
                       {"row", f.segment.row},
                       {"col", f.segment.col}}},
                     {"footprint", ring(f.footprint)},
                     {"faces", faces}});
  }
  j["roof_falls"] = falls;

  const worldgen::Topology& t = mine.topology;
  json truth;
  json junctions = json::array();
  for (const worldgen::Junction& jn : t.junctions) {
    json headings = json::array();
    for (double h : jn.headings) headings.push_back(round4(h * 180.0 / std::numbers::pi));
    junctions.push_back({{"id", jn.id},
                         {"position", point(jn.position)},
                         {"radius", round4(jn.radius)},
                         {"degree", jn.degree},
                         {"headings_deg", headings},
                         {"corridors", jn.corridors},
                         {"gvd_vertices", ring(jn.vertices)}});
  }
  truth["junctions"] = junctions;
  json corridors = json::array();
  for (const worldgen::Corridor& c : t.corridors) {
    json line = json::array();
    // Decimate the GVD chain to about one point per 0.5 m for the file.
    Vec2 last = c.polyline.front();
    line.push_back(point(last));
    for (std::size_t k = 1; k + 1 < c.polyline.size(); ++k) {
      if ((c.polyline[k] - last).norm() >= 0.5) {
        last = c.polyline[k];
        line.push_back(point(last));
      }
    }
    line.push_back(point(c.polyline.back()));
    corridors.push_back({{"id", c.id},
                         {"from", c.from},
                         {"to", c.to},
                         {"length", round4(c.length)},
                         {"min_clearance", round4(c.min_clearance)},
                         {"polyline", line}});
  }
  truth["corridors"] = corridors;
  json bends = json::array();
  for (const worldgen::Bend& b : t.bends) {
    bends.push_back({{"position", point(b.position)},
                     {"turn_deg", round4(b.turn * 180.0 / std::numbers::pi)},
                     {"corridor", b.corridor}});
  }
  truth["bends"] = bends;
  json dead = json::array();
  for (const worldgen::DeadEnd& d : t.dead_ends) {
    dead.push_back({{"id", d.id},
                    {"position", point(d.position)},
                    {"direction", point(d.direction)},
                    {"junction", d.junction},
                    {"stub_length", round4(d.stub_length)}});
  }
  truth["dead_ends"] = dead;
  truth["cycles"] = t.cycles;
  j["truth"] = truth;
  return j;
}

json generationSummary(const worldgen::Mine& mine) {
  const worldgen::Topology& t = mine.topology;
  std::map<std::string, int> by_degree;
  for (const worldgen::Junction& jn : t.junctions) by_degree[std::to_string(jn.degree)]++;
  const worldgen::MeshReport& m = mine.mesh_report;
  std::map<std::string, int> clutter;
  for (const worldgen::ClutterItem& c : mine.plan.clutter) clutter[worldgen::toString(c.kind)]++;
  return {
      {"truth",
       {{"junctions", t.junctions.size()},
        {"junctions_by_degree", by_degree},
        {"corridors", t.corridors.size()},
        {"bends", t.bends.size()},
        {"dead_ends", t.dead_ends.size()},
        {"cycles", t.cycles}}},
      {"plan",
       {{"pillars", mine.plan.pillars.size()},
        {"roof_falls", mine.plan.falls.size()},
        {"missing_pillars", mine.stress.missing.size()},
        {"merged_pillars", mine.stress.merged.size()},
        {"sliver_pillars", mine.stress.slivers.size()},
        {"clutter", clutter}}},
      {"mesh",
       {{"vertices", m.vertices},
        {"triangles", m.triangles},
        {"manifold", m.polygon_mesh},
        {"closed", m.closed},
        {"outward_oriented", m.outward_oriented},
        {"volume_m3", round4(m.volume)},
        {"area_m2", round4(m.area)}}},
  };
}

}  // namespace mineloop::app
