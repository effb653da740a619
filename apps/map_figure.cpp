#include "apps/map_figure.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace mineloop::app {
namespace {

constexpr Rgb kRock{70, 66, 62};
constexpr Rgb kFree{236, 232, 222};
constexpr Rgb kPillar{120, 114, 106};
constexpr Rgb kRib{40, 38, 36};
constexpr Rgb kClutter{150, 96, 40};
constexpr Rgb kRubble{205, 180, 140};
constexpr Rgb kFall{190, 40, 30};
constexpr Rgb kGvd{40, 100, 220};
constexpr Rgb kJunction{215, 30, 60};
constexpr Rgb kBend{240, 140, 0};
constexpr Rgb kDeadEnd{140, 40, 160};
constexpr Rgb kText{20, 20, 20};

}  // namespace

MapCanvas drawMap(const worldgen::Mine& mine, const std::string& title) {
  const worldgen::Plan& plan = mine.plan;
  Vec2 lo = plan.boundary.outline.front(), hi = lo;
  for (const Vec2& p : plan.boundary.outline) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double margin_m = 4.0;
  const Vec2 extent = hi - lo + Vec2(2 * margin_m, 2 * margin_m);
  const double scale = std::clamp(1600.0 / std::max(extent.x(), extent.y()), 1.0, 24.0);  // px/m
  const int header = 48;
  const int w = static_cast<int>(std::ceil(extent.x() * scale));
  const int h = static_cast<int>(std::ceil(extent.y() * scale)) + header;
  MapCanvas canvas;
  canvas.image = Image(w, h, kRock);
  canvas.origin = lo - Vec2(margin_m, margin_m);
  canvas.scale = scale;
  Image& img = canvas.image;
  // Mine frame (y up) to pixels (y down).
  auto px = [&](const Vec2& p) { return canvas.toPixel(p); };
  auto pxRing = [&](const Polygon2& ring) {
    Polygon2 out;
    for (const Vec2& p : ring) out.push_back(px(p));
    return out;
  };

  fillPolygon(img, pxRing(plan.boundary.outline), kFree);
  drawPolyline(img, pxRing(plan.boundary.outline), kRib, 1.5, true);
  for (const worldgen::ClutterItem& c : plan.clutter) {
    if (c.footprint.empty()) fillCircle(img, px(c.center), c.radius * scale, kRubble);
  }
  for (const worldgen::Obstacle& o : plan.pillars) {
    fillPolygon(img, pxRing(o.outline), kPillar);
    drawPolyline(img, pxRing(o.outline), kRib, 1.5, true);
  }
  for (const worldgen::RoofFall& f : plan.falls) {
    for (std::size_t k = 0; k < f.faces.size(); ++k) {
      const Vec2 across(-f.face_dirs[k].y(), f.face_dirs[k].x());
      const double half = 0.5 * plan.settings.entry_width;
      drawLine(img, px(f.faces[k] - across * half), px(f.faces[k] + across * half), kFall, 4.0);
    }
  }
  for (const worldgen::ClutterItem& c : plan.clutter) {
    if (!c.footprint.empty()) {
      Polygon2 ring = pxRing(c.footprint);
      fillPolygon(img, ring, kClutter);
      if (c.radius * scale < 1.5) fillCircle(img, px(c.center), 1.5, kClutter);
    }
  }
  const worldgen::Topology& t = mine.topology;
  for (const worldgen::GvdSegment& s : t.gvd) drawLine(img, px(s.a), px(s.b), kGvd, 1.5);
  for (const worldgen::Bend& b : t.bends) {
    const Vec2 c = px(b.position);
    const double r = 5.0;
    drawPolyline(img, {c + Vec2(0, -r), c + Vec2(r, 0), c + Vec2(0, r), c + Vec2(-r, 0)}, kBend,
                 2.0, true);
  }
  for (const worldgen::DeadEnd& d : t.dead_ends) {
    const Vec2 c = px(d.position);
    drawLine(img, c + Vec2(-6, -6), c + Vec2(6, 6), kDeadEnd, 2.5);
    drawLine(img, c + Vec2(-6, 6), c + Vec2(6, -6), kDeadEnd, 2.5);
  }
  const int text_scale = scale >= 8.0 ? 2 : 1;
  for (const worldgen::Junction& j : t.junctions) {
    const Vec2 c = px(j.position);
    drawCircle(img, c, j.radius * scale, kJunction, 1.5);
    fillCircle(img, c, 3.5, kJunction);
    for (double heading : j.headings) {
      const Vec2 dir(std::cos(heading), -std::sin(heading));
      drawLine(img, c, c + dir * (j.radius * scale), kJunction, 2.0);
    }
    const std::string label = "J" + std::to_string(j.id) + " D" + std::to_string(j.degree);
    drawText(img, c + Vec2(5, 4), label, kText, text_scale);
  }

  // Header: title, legend, scale bar.
  for (int y = 0; y < header; ++y) {
    for (int x = 0; x < w; ++x) img.set(x, y, Rgb{250, 250, 250});
  }
  std::map<int, int> by_degree;
  for (const worldgen::Junction& j : t.junctions) by_degree[j.degree]++;
  std::ostringstream line;
  line << title << "  JUNCTIONS " << t.junctions.size();
  for (auto [d, n] : by_degree) line << "  D" << d << ": " << n;
  line << "  BENDS " << t.bends.size() << "  DEAD ENDS " << t.dead_ends.size() << "  CYCLES "
       << t.cycles;
  drawText(img, Vec2(8, 6), line.str(), kText, 2);
  double x = 8;
  auto legend = [&](Rgb c, const std::string& name) {
    fillCircle(img, Vec2(x + 5, 36), 5, c);
    drawText(img, Vec2(x + 14, 32), name, kText, 1);
    x += 24 + textWidth(name, 1);
  };
  legend(kPillar, "PILLAR");
  legend(kGvd, "GVD");
  legend(kJunction, "JUNCTION (ID, DEGREE, VORONOI RADIUS)");
  legend(kBend, "BEND");
  legend(kDeadEnd, "DEAD END");
  legend(kFall, "ROOF FALL");
  legend(kClutter, "PROP/CRIB");
  legend(kRubble, "RUBBLE");
  const double bar_m = extent.x() > 120 ? 50.0 : 10.0;
  const double bx = w - bar_m * scale - 16;
  drawLine(img, Vec2(bx, 38), Vec2(bx + bar_m * scale, 38), kText, 3.0);
  drawText(img, Vec2(bx, 24), std::to_string(static_cast<int>(bar_m)) + " M", kText, 1);
  return canvas;
}

}  // namespace mineloop::app
