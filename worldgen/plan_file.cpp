#include "worldgen/plan_file.hpp"

#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>

#include "common/error.hpp"

namespace mineloop::worldgen {
namespace {

constexpr int kQuadSegments = 4;      ///< arc segments per quarter circle of a buffer's end
constexpr double kMinWidth = 1.0;     ///< [m] narrower centre lines mean another unit
constexpr double kMaxWidth = 25.0;    ///< [m] wider ones likewise (a plan in feet)
constexpr double kMaxExtent = 20000;  ///< [m] of a plan's box: a larger one is not in metres

/// A feature as read: where it came from (for messages) and its geometry.
struct Feature {
  std::string where;  ///< "layer 'pillars', feature 3"
  std::string layer;  ///< lower case
  std::unique_ptr<OGRGeometry> geometry;
  double width = 0.0;  ///< [file units] corridors only; 0 when none given
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// GDAL's and GEOS's messages (a self-intersection's warning, say) silenced on this thread
/// while it lives: the library prints nothing, its errors say what is wrong.
class QuietGdal {
 public:
  QuietGdal() { CPLPushErrorHandler(CPLQuietErrorHandler); }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
};

/// The file's bytes as a GDAL in-memory file for as long as this lives.
class MemoryFile {
 public:
  MemoryFile(const std::string& bytes, const std::string& name) : bytes_(bytes) {
    static std::atomic<unsigned> counter{0};
    const auto dot = name.find_last_of('.');
    path_ = "/vsimem/mineloop_plan_" + std::to_string(counter++) +
            (dot == std::string::npos ? std::string() : name.substr(dot));
    VSIFCloseL(VSIFileFromMemBuffer(path_.c_str(), reinterpret_cast<GByte*>(bytes_.data()),
                                    static_cast<vsi_l_offset>(bytes_.size()), FALSE));
  }
  ~MemoryFile() { VSIUnlink(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string bytes_, path_;
};

/// The width a corridor feature gives: its `width` field, else the last number in its
/// layer's name; 0 when neither.
double widthOf(const OGRFeature& f, const std::string& layer) {
  const int w = f.GetFieldIndex("width");
  if (w >= 0 && f.IsFieldSetAndNotNull(w)) return f.GetFieldAsDouble(w);
  static const std::regex number(R"(([0-9]+(\.[0-9]+)?)[^0-9]*$)");
  std::smatch m;
  if (std::regex_search(layer, m, number)) return std::stod(m[1].str());
  return 0.0;
}

std::vector<Feature> readFeatures(const std::string& bytes, const std::string& name) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  const MemoryFile file(bytes, name);
  GDALDatasetUniquePtr ds(GDALDataset::Open(file.path().c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY,
                                            nullptr, nullptr, nullptr));
  if (!ds) throw InputError(name + ": not a vector file GDAL can read (or corrupt)");
  std::vector<Feature> out;
  for (OGRLayer* layer : ds->GetLayers()) {
    int index = 0;
    for (const auto& f : *layer) {
      Feature x;
      const int field = f->GetFieldIndex("Layer");
      x.layer = lower(field >= 0 && f->IsFieldSetAndNotNull(field) ? f->GetFieldAsString(field)
                                                                   : layer->GetName());
      x.where = "layer '" + x.layer + "', feature " + std::to_string(index++);
      if (const OGRGeometry* g = f->GetGeometryRef()) x.geometry.reset(g->clone());
      if (x.layer.rfind("corridor", 0) == 0) x.width = widthOf(*f, x.layer);
      out.push_back(std::move(x));
    }
  }
  return out;
}

/// A closed ring in metres, counter-clockwise, without its closing point.
Polygon2 ringOf(const OGRLinearRing& ring, double scale) {
  Polygon2 out;
  for (int k = 0; k + 1 < ring.getNumPoints(); ++k)
    out.emplace_back(ring.getX(k) * scale, ring.getY(k) * scale);
  if (signedArea(out) < 0.0) std::reverse(out.begin(), out.end());
  return out;
}

/// A closed outline from a polygon, or from a closed polyline (DXF), in metres.
Polygon2 ringOf(const Feature& f, const std::string& name, double scale) {
  const OGRGeometry* g = f.geometry.get();
  const OGRLineString* ring = nullptr;
  const auto type = g ? wkbFlatten(g->getGeometryType()) : wkbUnknown;
  if (type == wkbPolygon) {
    const auto* p = g->toPolygon();
    if (p->getNumInteriorRings() > 0)
      throw InputError(name + ": " + f.where + " has holes: an outline needs one ring");
    ring = p->getExteriorRing();
  } else if (type == wkbLineString) {
    ring = g->toLineString();
    if (!ring->get_IsClosed())
      throw InputError(name + ": " + f.where +
                       " is an open polyline: a pillar or boundary needs a closed outline");
  } else {
    throw InputError(name + ": " + f.where + " is not a polygon or closed polyline");
  }
  if (ring == nullptr || ring->getNumPoints() < 4)
    throw InputError(name + ": " + f.where + " has fewer than three corners");
  OGRLinearRing lr;
  for (int k = 0; k < ring->getNumPoints(); ++k) lr.addPoint(ring->getX(k), ring->getY(k));
  OGRPolygon check;
  check.addRing(&lr);
  if (!check.IsValid()) throw InputError(name + ": " + f.where + " self-intersects");
  return ringOf(lr, scale);
}

std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// The area an outline encloses: a polygon as it is, a closed polyline made one.
std::unique_ptr<OGRGeometry> areaOf(const OGRGeometry& outline) {
  return std::unique_ptr<OGRGeometry>(wkbFlatten(outline.getGeometryType()) == wkbPolygon
                                          ? outline.clone()
                                          : OGRGeometryFactory::forceToPolygon(outline.clone()));
}

/// The pillars form: one boundary, pillars inside it apart from each other.
void pillarsForm(const std::vector<const Feature*>& boundary,
                 const std::vector<const Feature*>& pillars, const std::string& name,
                 double scale, PlanOutline& out) {
  if (boundary.size() != 1)
    throw InputError(name + ": the pillars form needs one outline on a 'boundary' layer, found " +
                     std::to_string(boundary.size()));
  out.form = "pillars";
  out.boundary = ringOf(*boundary[0], name, scale);
  std::vector<std::unique_ptr<OGRGeometry>> shapes;
  const OGRGeometry* outer = boundary[0]->geometry.get();
  const std::unique_ptr<OGRGeometry> outer_area = areaOf(*outer);
  for (const Feature* p : pillars) {
    out.pillars.push_back(ringOf(*p, name, scale));
    std::unique_ptr<OGRGeometry> shape = areaOf(*p->geometry);
    if (!shape->Within(outer_area.get()))
      throw InputError(name + ": " + p->where + " is not inside the boundary");
    for (std::size_t k = 0; k < shapes.size(); ++k)
      if (shape->Intersects(shapes[k].get()))
        throw InputError(name + ": " + p->where + " overlaps or touches " + pillars[k]->where);
    shapes.push_back(std::move(shape));
  }
}

/// The corridors form: the union of the centre lines' buffers, in one piece.
void corridorsForm(const std::vector<const Feature*>& lines, const std::string& name,
                   double scale, double default_width, PlanOutline& out) {
  out.form = "corridors";
  std::unique_ptr<OGRGeometry> free;
  std::vector<std::unique_ptr<OGRGeometry>> buffers;
  for (const Feature* f : lines) {
    const auto type = f->geometry ? wkbFlatten(f->geometry->getGeometryType()) : wkbUnknown;
    if (type != wkbLineString && type != wkbMultiLineString)
      throw InputError(name + ": " + f->where + " is not a centre line (a polyline)");
    const double width = (f->width > 0.0 ? f->width * scale : default_width);
    if (!(width > 0.0))
      throw InputError(name + ": " + f->where + " has " +
                       (f->width < 0.0 ? "a negative" : "no or a zero") +
                       " width: give a numeric 'width' field, a layer name ending in the width, "
                       "or mine.plan.corridor_width");
    if (width < kMinWidth || width > kMaxWidth)
      throw InputError(name + ": " + f->where + " is " + numberText(width) +
                       " m wide: outside 1 to 25 m, so the plan is likely in another unit "
                       "(mine.plan.units: m or ft)");
    if (!f->geometry->IsSimple())
      throw InputError(name + ": " + f->where + " self-intersects");
    buffers.emplace_back(f->geometry->Buffer(0.5 * width / scale, kQuadSegments));
    free.reset(free ? free->Union(buffers.back().get()) : buffers.back()->clone());
  }
  const auto type = wkbFlatten(free->getGeometryType());
  if (type == wkbMultiPolygon) {
    const auto* pieces = free->toMultiPolygon();
    std::string which;
    for (int p = 0; p < pieces->getNumGeometries(); ++p) {
      which += "\n  piece " + std::to_string(p + 1) + ":";
      for (std::size_t k = 0; k < lines.size(); ++k)
        if (buffers[k]->Intersects(pieces->getGeometryRef(p))) which += " " + lines[k]->where + ";";
    }
    throw InputError(name + ": the corridor network is in " +
                     std::to_string(pieces->getNumGeometries()) + " pieces:" + which);
  }
  const OGRPolygon* area = free->toPolygon();
  out.boundary = ringOf(*area->getExteriorRing(), scale);
  for (int k = 0; k < area->getNumInteriorRings(); ++k)
    out.pillars.push_back(ringOf(*area->getInteriorRing(k), scale));
}

Vec2 centroid(const Polygon2& p) {
  Vec2 c = Vec2::Zero();
  for (const Vec2& v : p) c += v;
  return c / static_cast<double>(p.size());
}

}  // namespace

PlanOutline readPlanOutline(const std::string& bytes, const std::string& name,
                            const PlanFileSettings& settings) {
  const QuietGdal quiet;
  const std::vector<Feature> features = readFeatures(bytes, name);
  std::vector<const Feature*> boundary, pillars, corridors;
  for (const Feature& f : features) {
    if (f.layer.rfind("boundary", 0) == 0) boundary.push_back(&f);
    if (f.layer.rfind("pillar", 0) == 0) pillars.push_back(&f);
    if (f.layer.rfind("corridor", 0) == 0) corridors.push_back(&f);
  }
  if (boundary.empty() && pillars.empty() && corridors.empty())
    throw InputError(name + ": nothing on a 'boundary', 'pillars' or 'corridors' layer (" +
                     std::to_string(features.size()) + " features elsewhere)");
  if (!corridors.empty() && !(boundary.empty() && pillars.empty()))
    throw InputError(name + ": both corridor centre lines and boundary/pillar outlines: a plan "
                     "is one form or the other");
  const double scale = settings.metres_per_unit;
  PlanOutline out;
  out.source = name;
  out.features = features.size();
  if (corridors.empty())
    pillarsForm(boundary, pillars, name, scale, out);
  else
    corridorsForm(corridors, name, scale, settings.default_width, out);
  // The local origin: the lower-left corner of the boundary's box.
  Vec2 lo = out.boundary.front(), hi = lo;
  for (const Vec2& v : out.boundary) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  if ((hi - lo).maxCoeff() > kMaxExtent)
    throw InputError(name + ": the plan is " + numberText((hi - lo).maxCoeff()) +
                     " m across: more than 20 km, so it is likely not in metres "
                     "(mine.plan.units: m or ft)");
  out.origin = lo;
  for (Vec2& v : out.boundary) v -= lo;
  for (Polygon2& p : out.pillars)
    for (Vec2& v : p) v -= lo;
  std::sort(out.pillars.begin(), out.pillars.end(), [](const Polygon2& a, const Polygon2& b) {
    const Vec2 ca = centroid(a), cb = centroid(b);
    return ca.x() != cb.x() ? ca.x() < cb.x() : ca.y() < cb.y();
  });
  return out;
}

Plan planFromOutline(const PlanOutline& outline, const MineSettings& settings, std::uint64_t seed) {
  Plan plan;
  plan.settings = settings;
  plan.source = outline.source;
  plan.source_origin = outline.origin;
  plan.boundary.id = 0;
  plan.boundary.kind = ObstacleKind::kBoundary;
  plan.boundary.outline = outline.boundary;
  plan.boundary.edge_labels.assign(outline.boundary.size(), 0);
  for (std::size_t k = 0; k < outline.pillars.size(); ++k) {
    Obstacle o;
    o.id = static_cast<int>(k) + 1;
    o.kind = ObstacleKind::kPillar;
    o.outline = outline.pillars[k];
    o.edge_labels.assign(o.outline.size(), o.id);
    plan.pillars.push_back(std::move(o));
  }
  finishPlan(plan, settings, seed);
  return plan;
}

}  // namespace mineloop::worldgen
