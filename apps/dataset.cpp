#include "apps/dataset.hpp"

#include <limits>
#include <map>
#include <sstream>

#include "apps/format.hpp"
#include "common/error.hpp"
#include "common/pcd.hpp"

namespace mineloop::app {
namespace {

/// Column `name` of a decoded PCD, or InputError.
const std::vector<float>& column(const CloudColumns& c, const std::string& name,
                                 const std::string& where) {
  for (std::size_t k = 0; k < c.names.size(); ++k)
    if (c.names[k] == name) return c.columns[k];
  throw InputError(where + ": no field \"" + name + "\"");
}

/// A pose as poseJson writes it ({x, y, z, roll, pitch, yaw}, ZYX: R = Rz(yaw) Ry(pitch)
/// Rx(roll)), or InputError.
Eigen::Isometry3d poseFromJson(const nlohmann::json& j, const std::string& where) {
  return poseFromXyzRpy(jsonNumber(j, "x", where), jsonNumber(j, "y", where),
                        jsonNumber(j, "z", where), jsonNumber(j, "roll", where),
                        jsonNumber(j, "pitch", where), jsonNumber(j, "yaw", where));
}

}  // namespace

std::size_t correctPairs(const DatasetTruth& truth) {
  std::size_t c = 0;
  for (const auto& row : truth.correct)
    for (const char v : row) c += v != 0;
  return c;
}

Dataset parseDataset(const FileReader& read, const std::string& source, bool labels) {
  Dataset ds;
  ds.source = source;
  const std::string obs_name = source + "/observations.json";
  const nlohmann::json doc = parseJson(read("observations.json"), obs_name);
  const std::string format = jsonString(doc, "format", obs_name);
  if (format != "mineloop.observations/1")
    throw InputError(obs_name + ": unknown format \"" + format + "\"");
  const nlohmann::json& list = jsonField(doc, "observations", obs_name);
  if (!list.is_array()) throw InputError(obs_name + ": \"observations\" is not a list");
  std::map<int, std::size_t> index_of;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const nlohmann::json& o = list[k];
    const std::string where = obs_name + ": observation " + std::to_string(k);
    matcher::NodeRecord n;
    // Sensed fields only; "truth" is read below, for grading.
    n.id = static_cast<int>(jsonNumber(o, "id", where));
    n.degree = static_cast<int>(jsonNumber(o, "degree", where));
    n.radius = jsonNumber(o, "radius_m", where);
    const nlohmann::json& pos = jsonField(o, "node_local", where);
    if (!pos.is_array() || pos.size() != 2 || !pos[0].is_number() || !pos[1].is_number())
      throw InputError(where + ": \"node_local\" is not [x, y]");
    n.position = Eigen::Vector2d(pos[0].get<double>(), pos[1].get<double>());
    const std::string map_name = jsonString(o, "map2d", where),
                      scan_name = jsonString(o, "scan3d", where);
    const CloudColumns map = decodePcd(read(map_name));
    const std::vector<float>&mx = column(map, "x", source + "/" + map_name),
          &my = column(map, "y", source + "/" + map_name);
    for (std::size_t p = 0; p < mx.size(); ++p) n.map2d.emplace_back(mx[p], my[p]);
    const CloudColumns scan = decodePcd(read(scan_name));
    const std::string sw = source + "/" + scan_name;
    const std::vector<float>* c[6] = {&column(scan, "x", sw),        &column(scan, "y", sw),
                                      &column(scan, "z", sw),        &column(scan, "normal_x", sw),
                                      &column(scan, "normal_y", sw), &column(scan, "normal_z", sw)};
    for (std::size_t p = 0; p < c[0]->size(); ++p) {
      n.points3d.emplace_back((*c[0])[p], (*c[1])[p], (*c[2])[p]);
      n.normals3d.emplace_back((*c[3])[p], (*c[4])[p], (*c[5])[p]);
    }
    if (!index_of.emplace(n.id, ds.nodes.size()).second)
      throw InputError(where + ": id " + std::to_string(n.id) + " appears twice");
    const Eigen::Vector2d node_local = n.position;
    ds.nodes.push_back(std::move(n));
    Eigen::Vector3d odom = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (o.contains("odom_local")) {
      const std::string wo = where + ": odom_local";
      const nlohmann::json& od = o["odom_local"];
      odom = {jsonNumber(od, "x", wo), jsonNumber(od, "y", wo), jsonNumber(od, "yaw", wo)};
    }
    ds.odom_local.push_back(odom);
    // Truth, for grading only.
    const nlohmann::json no_truth = nlohmann::json::object();
    const nlohmann::json& t = o.contains("truth") ? o["truth"] : no_truth;
    auto truthInt = [&](const char* key, int unknown) {
      return t.is_object() && t.contains(key) && t[key].is_number() ? t[key].get<int>() : unknown;
    };
    ds.truth.degree.push_back(truthInt("degree", 0));
    ds.truth.junction.push_back(truthInt("junction", -1));
    if (t.is_object() && t.contains("T_world_vehicle")) {
      const Eigen::Isometry3d T_world_vehicle =
          poseFromJson(t["T_world_vehicle"], where + ": truth.T_world_vehicle");
      ds.truth.T_world_vehicle.push_back(T_world_vehicle);
      ds.truth.T_world_node.push_back(T_world_vehicle *
                                      Eigen::Translation3d(node_local.x(), node_local.y(), 0.0));
    }
  }
  ds.truth.poses = ds.truth.T_world_vehicle.size() == ds.nodes.size();
  if (!ds.truth.poses) {
    ds.truth.T_world_vehicle.clear();
    ds.truth.T_world_node.clear();
  }
  ds.provenance = {{"source", source}, {"observations", ds.nodes.size()}};
  if (!labels) return ds;
  // pairs_truth.csv: i,j,match,same_degree for every ordered pair.
  const std::size_t n = ds.nodes.size();
  ds.truth.correct.assign(n, std::vector<char>(n, 0));
  std::istringstream csv(read("pairs_truth.csv"));
  std::string line;
  std::getline(csv, line);
  if (line.rfind("i,j,match", 0) != 0)
    throw InputError(source + "/pairs_truth.csv: expected the header i,j,match,...");
  int row = 1;
  while (std::getline(csv, line)) {
    ++row;
    if (line.empty()) continue;
    int i = 0, j = 0, match = 0;
    if (std::sscanf(line.c_str(), "%d,%d,%d", &i, &j, &match) != 3 || !index_of.count(i) ||
        !index_of.count(j) || (match != 0 && match != 1)) {
      throw InputError(source + "/pairs_truth.csv: line " + std::to_string(row) +
                       " is not i,j,0|1 of known ids");
    }
    ds.truth.correct[index_of[i]][index_of[j]] = static_cast<char>(match);
  }
  ds.truth.labelled = true;
  return ds;
}

Dataset loadDataset(const std::filesystem::path& dir_in, bool require_labels) {
  std::filesystem::path dir = dir_in;
  if (std::filesystem::exists(dir / "dataset" / "observations.json")) dir /= "dataset";
  if (!std::filesystem::exists(dir / "observations.json"))
    throw InputError(dir_in.string() + ": no observations.json (not a data set)");
  const bool labels = require_labels || std::filesystem::exists(dir / "pairs_truth.csv");
  Dataset ds = parseDataset([&](const std::string& name) { return readFile(dir / name); },
                            dir.string(), labels);
  // Provenance from the run's summary beside the data set, when there is one.
  const std::filesystem::path summary = dir.parent_path() / "summary.json";
  if (std::filesystem::exists(summary)) {
    try {
      const nlohmann::json s = nlohmann::json::parse(readFile(summary));
      if (s.contains("name")) ds.provenance["scenario"] = s["name"];
      if (s.contains("seed")) ds.provenance["seed"] = s["seed"];
    } catch (const nlohmann::json::exception&) {
      // Provenance is informative only.
    }
  }
  return ds;
}

Dataset datasetFromFiles(const OutputSet& files, const std::string& prefix,
                         const std::string& source) {
  return parseDataset(
      [&](const std::string& name) -> std::string {
        for (const auto& [path, bytes] : files.files())
          if (path == prefix + name) return bytes;
        throw InputError(source + ": no " + name);
      },
      source, true);
}

}  // namespace mineloop::app
