// Plans from mine-map files (worldgen/plan_file.hpp): the example panel's truth topology, the
// same mine from GeoJSON and from the DXF GDAL converts it to, feet, the local origin, and a
// clear error for each kind of bad plan.
#include <cpl_vsi.h>
#include <gdal_utils.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "common/error.hpp"
#include "worldgen/mine.hpp"
#include "worldgen/plan_file.hpp"

namespace mineloop::worldgen {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string examplePanel() { return slurp(MINELOOP_SOURCE_DIR "/scenarios/plans/example_panel.geojson"); }

/// The degree of each junction, counted, plus bends, dead ends and cycles.
std::map<std::string, int> topologyOf(const PlanOutline& outline, std::uint64_t seed = 7) {
  MineSettings s;
  s.min_passage = 1.6;
  const Mine mine = buildMine(planFromOutline(outline, s, seed));
  std::map<std::string, int> t;
  for (const Junction& j : mine.topology.junctions) {
    ++t["degree " + std::to_string(j.degree)];
    ++t["openings " + std::to_string(openings(mine.topology, j))];
  }
  t["bends"] = static_cast<int>(mine.topology.bends.size());
  t["dead ends"] = static_cast<int>(mine.topology.dead_ends.size());
  t["pillars"] = static_cast<int>(mine.plan.pillars.size());
  return t;
}

/// `text` (GeoJSON) converted by GDAL into `format` ("DXF", "GPKG"), as bytes.
std::string convert(const std::string& text, const char* format, const char* extension) {
  const std::string in = "/vsimem/test_in.geojson", out = std::string("/vsimem/test_out") + extension;
  VSIFCloseL(VSIFileFromMemBuffer(in.c_str(), reinterpret_cast<GByte*>(const_cast<char*>(text.data())),
                                  text.size(), FALSE));
  GDALAllRegister();
  GDALDatasetH src = GDALOpenEx(in.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
  EXPECT_NE(src, nullptr);
  const char* args[] = {"-f", format, nullptr};
  GDALVectorTranslateOptions* options =
      GDALVectorTranslateOptionsNew(const_cast<char**>(args), nullptr);
  int failed = 0;
  GDALDatasetH dst = GDALVectorTranslate(out.c_str(), nullptr, 1, &src, options, &failed);
  GDALVectorTranslateOptionsFree(options);
  EXPECT_EQ(failed, 0);
  GDALClose(dst);
  GDALClose(src);
  vsi_l_offset size = 0;
  GByte* data = VSIGetMemFileBuffer(out.c_str(), &size, FALSE);
  std::string bytes(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size));
  VSIUnlink(out.c_str());
  VSIUnlink(in.c_str());
  return bytes;
}

TEST(PlanFile, ExamplePanelHasItsGridTopologyAtALocalOrigin) {
  const PlanOutline o = readPlanOutline(examplePanel(), "example_panel.geojson", {});
  EXPECT_EQ(o.form, "corridors");
  EXPECT_EQ(o.features, 8u);
  EXPECT_NEAR(o.origin.x(), 585000.0 - 3.0, 1e-6);  // the outer rib, half a width out
  EXPECT_NEAR(o.origin.y(), 4470000.0 - 3.0, 1e-6);
  const auto t = topologyOf(o);
  // 3 entries x 4 crosscuts: 6 pillars, the 4 outer corners bends, 6 T and 2 X crossings;
  // the butt entry off the east crosscut a dead end (a stub: it adds no degree, as a roof
  // fall's does not), though its two ribs are one rib.
  EXPECT_EQ(t.at("pillars"), 6);
  EXPECT_EQ(t.at("degree 3"), 6);
  EXPECT_EQ(t.at("degree 4"), 2);
  EXPECT_EQ(t.at("bends"), 4);
  EXPECT_EQ(t.at("dead ends"), 1);
}

/// The truth of a traced NIOSH course as its scenario makes it: 5 m corridors, seed 2019 (the
/// ribs' roughness moves bends).
std::map<std::string, int> nioshCourse(const std::string& name) {
  PlanFileSettings s;
  s.default_width = 5.0;
  const std::string file = name + ".geojson";
  return topologyOf(readPlanOutline(slurp(MINELOOP_SOURCE_DIR "/scenarios/plans/" + file), file, s),
                    2019);
}

TEST(PlanFile, TheTracedNioshSrCourseKeepsItsTopology) {
  // scenarios/plans/README.md compares these with DARPA's graph of the course. Run after the
  // example panel's mine, this also checks that the truth does not depend on what the process
  // made before (it did, by an edge, when the same-rib test read one end of a Voronoi edge:
  // which end CGAL reports follows the faces' places in memory).
  const auto t = nioshCourse("niosh_sr");
  EXPECT_EQ(t.at("degree 3"), 28);
  EXPECT_EQ(t.at("degree 4"), 7);
  EXPECT_EQ(t.at("dead ends"), 14);
  EXPECT_EQ(t.at("bends"), 11);
  // Six of the 3-way junctions have a dead-end entry as a fourth way out (stubs of 4.8 to
  // 20.5 m, each longer than its junction's radius): a robot in them sees four openings, as
  // DARPA's graph counts them. The other eight stubs leave a corridor, not a junction.
  EXPECT_EQ(t.at("openings 3"), 22);
  EXPECT_EQ(t.at("openings 4"), 13);
}

TEST(PlanFile, TheTracedNioshExCourseKeepsItsTopology) {
  // scenarios/plans/README.md, "How the EX course was traced": one piece, 16 junctions.
  const auto t = nioshCourse("niosh_ex");
  EXPECT_EQ(t.at("degree 3"), 16);
  EXPECT_EQ(t.count("degree 4"), 0u);
  EXPECT_EQ(t.at("pillars"), 9);
  EXPECT_EQ(t.at("dead ends"), 6);
  EXPECT_EQ(t.at("bends"), 15);
  EXPECT_EQ(t.at("openings 4"), 2);  // two dead-end entries of 8.2 and 18.6 m
}

TEST(PlanFile, DxfAndGeoPackageConvertedByGdalGiveTheSameMine) {
  const std::string geojson = examplePanel();
  const auto want = topologyOf(readPlanOutline(geojson, "example_panel.geojson", {}));
  for (const auto& [format, extension] : {std::pair{"DXF", ".dxf"}, std::pair{"GPKG", ".gpkg"}}) {
    const PlanOutline o = readPlanOutline(convert(geojson, format, extension),
                                          std::string("example_panel") + extension, {});
    EXPECT_EQ(topologyOf(o), want) << format;
    EXPECT_EQ(o.pillars.size(), 6u) << format;
  }
}

TEST(PlanFile, APlanInFeetIsScaledAndCaughtWhenNotSaidSo) {
  // The panel with 60-unit corridors: 60 m is no corridor (the unit check), 60 ft is 18.3 m.
  std::string feet = examplePanel();
  for (const auto& [from, to] : {std::pair{"corridors_6", "corridor_60"}, {"corridors_5", "corridor_50"}})
    for (std::size_t at = feet.find(from); at != std::string::npos; at = feet.find(from, at + 1))
      feet.replace(at, 11, to);
  EXPECT_THROW(readPlanOutline(feet, "feet.geojson", {}), InputError);
  PlanFileSettings ft;
  ft.metres_per_unit = 0.3048;
  const PlanOutline o = readPlanOutline(feet, "feet.geojson", ft);
  Vec2 hi = o.boundary.front();
  for (const Vec2& v : o.boundary) hi = hi.cwiseMax(v);
  // From 30 ft below the first entry to 30 ft above the third, at 60 ft: the straight ribs.
  EXPECT_NEAR(hi.y(), (30.0 + 60.0 + 30.0) * 0.3048, 1e-6);
}

/// readPlanOutline of a GeoJSON feature collection made of `features`, expected to throw an
/// InputError whose message holds `says`.
void expectBadPlan(const std::string& features, const std::string& says) {
  const std::string text = R"({"type":"FeatureCollection","features":[)" + features + "]}";
  try {
    readPlanOutline(text, "bad.geojson", {});
    ADD_FAILURE() << "no error for " << features;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.geojson"), std::string::npos) << e.what();
  }
}

std::string line(const std::string& layer, const std::string& coords, const std::string& more = "") {
  return R"({"type":"Feature","properties":{"Layer":")" + layer + "\"" + more +
         R"(},"geometry":{"type":"LineString","coordinates":)" + coords + "}}";
}
std::string polygon(const std::string& layer, const std::string& ring) {
  return R"({"type":"Feature","properties":{"Layer":")" + layer +
         R"("},"geometry":{"type":"Polygon","coordinates":[)" + ring + "]}}";
}

TEST(PlanFile, BadPlansSayWhatIsWrongAndWhere) {
  const std::string box = "[[0,0],[100,0],[100,60],[0,60],[0,0]]";
  expectBadPlan(line("roads", "[[0,0],[10,0]]", R"(,"width":6)"), "nothing on a 'boundary'");
  expectBadPlan(polygon("boundary", box) + "," + line("pillars", "[[10,10],[20,10],[20,20]]"),
                "open polyline");
  expectBadPlan(polygon("boundary", box) + "," +
                    polygon("pillars", "[[10,10],[30,30],[30,10],[10,30],[10,10]]"),
                "self-intersects");
  expectBadPlan(polygon("boundary", box) + "," +
                    polygon("pillars", "[[90,10],[120,10],[120,20],[90,20],[90,10]]"),
                "not inside the boundary");
  expectBadPlan(polygon("boundary", box) + "," +
                    polygon("pillars", "[[10,10],[30,10],[30,30],[10,30],[10,10]]") + "," +
                    polygon("pillars", "[[20,20],[40,20],[40,40],[20,40],[20,20]]"),
                "overlaps");
  expectBadPlan(line("corridors", "[[0,0],[50,0]]", R"(,"width":0)"), "zero width");
  expectBadPlan(line("corridors", "[[0,0],[50,0]]"), "zero width");
  expectBadPlan(line("corridors_6", "[[0,0],[50,0]]") + "," + line("corridors_6", "[[0,30],[50,30]]"),
                "in 2 pieces");
  expectBadPlan(line("corridors_6", "[[0,0],[50,0]]") + "," + polygon("boundary", box),
                "one form or the other");
  expectBadPlan(line("corridors", "[[0,0],[50,0]]", R"(,"width":40)"), "another unit");
  expectBadPlan(line("corridors_6", "[[0,0],[50,0],[50,20],[20,-20]]"), "self-intersects");
  try {
    readPlanOutline("this is not a plan", "corrupt.geojson", {});
    ADD_FAILURE() << "a corrupt file read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.geojson"), std::string::npos);
  }
}

TEST(PlanFile, PillarsFormKeepsItsOutlines) {
  const std::string text =
      R"({"type":"FeatureCollection","features":[)" +
      polygon("boundary", "[[0,0],[70,0],[70,40],[0,40],[0,0]]") + "," +
      polygon("pillars", "[[6,6],[32,6],[32,34],[6,34],[6,6]]") + "," +
      polygon("pillars", "[[38,6],[64,6],[64,34],[38,34],[38,6]]") + "]}";
  const PlanOutline o = readPlanOutline(text, "two.geojson", {});
  EXPECT_EQ(o.form, "pillars");
  ASSERT_EQ(o.pillars.size(), 2u);
  EXPECT_NEAR(signedArea(o.pillars[0]), 26.0 * 28.0, 1e-9);
  EXPECT_LT(o.pillars[0].front().x(), o.pillars[1].front().x());  // by centroid x
  const auto t = topologyOf(o);
  EXPECT_EQ(t.at("degree 3"), 2);  // the crosscut between the two pillars, at both entries
  EXPECT_EQ(t.at("bends"), 4);
}

}  // namespace
}  // namespace mineloop::worldgen
