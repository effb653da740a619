#include "apps/dataset.hpp"

#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "apps/format.hpp"
#include "apps/pcd_file.hpp"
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

/// The 2D map (columns x, y of `map`, local frame [m]) and the 3D scan (x, y, z and
/// normal_x, normal_y, normal_z of `scan`, node frame [m]) of node `n`. Points with a
/// non-finite coordinate are dropped (PCL's is_dense = false convention); a non-finite normal
/// becomes (0, 0, 0), the survey's "no normal".
void addClouds(const CloudColumns& map, const std::string& map_where, const CloudColumns& scan,
               const std::string& scan_where, matcher::NodeRecord& n) {
  const std::vector<float>&mx = column(map, "x", map_where), &my = column(map, "y", map_where);
  for (std::size_t p = 0; p < mx.size(); ++p) {
    const Eigen::Vector2d q(mx[p], my[p]);
    if (q.allFinite()) n.map2d.push_back(q);
  }
  const std::vector<float>* c[6] = {
      &column(scan, "x", scan_where),        &column(scan, "y", scan_where),
      &column(scan, "z", scan_where),        &column(scan, "normal_x", scan_where),
      &column(scan, "normal_y", scan_where), &column(scan, "normal_z", scan_where)};
  for (std::size_t p = 0; p < c[0]->size(); ++p) {
    const Eigen::Vector3d q((*c[0])[p], (*c[1])[p], (*c[2])[p]);
    if (!q.allFinite()) continue;
    const Eigen::Vector3d normal((*c[3])[p], (*c[4])[p], (*c[5])[p]);
    n.points3d.push_back(q);
    n.normals3d.push_back(normal.allFinite() ? normal : Eigen::Vector3d::Zero());
  }
}

/// The clouds of one observation, read in this order (the first bad file is named).
void readClouds(const std::string& map_name, const std::string& scan_name,
                const CloudReader& clouds, const std::string& source, matcher::NodeRecord& n) {
  const CloudColumns map = clouds(map_name);
  const CloudColumns scan = clouds(scan_name);
  addClouds(map, source + "/" + map_name, scan, source + "/" + scan_name, n);
}

/// The sensed fields of observation `o`: what the matcher gets.
matcher::NodeRecord readNode(const nlohmann::json& o, const std::string& where,
                             const CloudReader& clouds, const std::string& source) {
  matcher::NodeRecord n;
  n.id = static_cast<int>(jsonNumber(o, "id", where));
  n.degree = static_cast<int>(jsonNumber(o, "degree", where));
  n.radius = jsonNumber(o, "radius_m", where);
  const nlohmann::json& pos = jsonField(o, "node_local", where);
  if (!pos.is_array() || pos.size() != 2 || !pos[0].is_number() || !pos[1].is_number())
    throw InputError(where + ": \"node_local\" is not [x, y]");
  n.position = Eigen::Vector2d(pos[0].get<double>(), pos[1].get<double>());
  readClouds(jsonString(o, "map2d", where), jsonString(o, "scan3d", where), clouds, source, n);
  return n;
}

/// A data set's records read again, one at a time, from the files parseDataset checked.
class LazyNodes final : public matcher::NodeSource {
 public:
  LazyNodes(std::vector<matcher::NodeRecord> meta,
            std::vector<std::pair<std::string, std::string>> files, CloudReader clouds,
            std::string source)
      : meta_(std::move(meta)), files_(std::move(files)), clouds_(std::move(clouds)),
        source_(std::move(source)) {}
  std::size_t size() const override { return meta_.size(); }
  matcher::NodeRecord load(std::size_t k) const override {
    matcher::NodeRecord n = meta_.at(k);
    readClouds(files_[k].first, files_[k].second, clouds_, source_, n);
    return n;
  }

 private:
  std::vector<matcher::NodeRecord> meta_;
  std::vector<std::pair<std::string, std::string>> files_;  ///< (map2d, scan3d) names
  CloudReader clouds_;
  std::string source_;
};

/// Observation `o`'s truth, when it has one (grading only): true degree, junction and pose.
void readTruth(const nlohmann::json& o, const std::string& where, const Eigen::Vector2d& node_local,
               DatasetTruth& truth) {
  const nlohmann::json no_truth = nlohmann::json::object();
  const nlohmann::json& t = o.contains("truth") ? o["truth"] : no_truth;
  auto truthInt = [&](const char* key, int unknown) {
    return t.is_object() && t.contains(key) && t[key].is_number() ? t[key].get<int>() : unknown;
  };
  truth.degree.push_back(truthInt("degree", 0));
  truth.junction.push_back(truthInt("junction", -1));
  if (t.is_object() && t.contains("T_world_vehicle")) {
    const Eigen::Isometry3d T_world_vehicle =
        poseFromJson(t["T_world_vehicle"], where + ": truth.T_world_vehicle");
    truth.T_world_vehicle.push_back(T_world_vehicle);
    truth.T_world_node.push_back(T_world_vehicle *
                                 Eigen::Translation3d(node_local.x(), node_local.y(), 0.0));
  }
}

/// pairs_truth.csv: i,j,match,same_degree for every ordered pair.
void readLabels(const std::string& csv_text, const std::string& source,
                const std::map<int, std::size_t>& index_of, DatasetTruth& truth) {
  const std::size_t n = index_of.size();
  truth.correct.assign(n, std::vector<char>(n, 0));
  std::istringstream csv(csv_text);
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
    truth.correct[index_of.at(i)][index_of.at(j)] = static_cast<char>(match);
  }
  truth.labelled = true;
}

/// The mapper's fields of one observation, when it has them all (docs/dataset.md).
std::optional<mapper::SensedStop> readStop(const nlohmann::json& o, const std::string& where,
                                           const matcher::NodeRecord& n,
                                           const Eigen::Vector3d& odom) {
  if (!o.contains("time_s") || !o.contains("branch_headings_rad") ||
      !o.contains("arrival_heading_rad") || !odom.allFinite())
    return std::nullopt;
  mapper::SensedStop s;
  s.id = n.id;
  s.degree = n.degree;
  s.time = jsonNumber(o, "time_s", where);
  s.arrival_heading = jsonNumber(o, "arrival_heading_rad", where);
  s.odom_local = odom;
  s.node_local = n.position;
  const nlohmann::json& h = o["branch_headings_rad"];
  if (!h.is_array()) throw InputError(where + ": \"branch_headings_rad\" is not a list");
  for (const nlohmann::json& v : h) {
    if (!v.is_number()) throw InputError(where + ": \"branch_headings_rad\" has a non-number");
    s.headings_local.push_back(v.get<double>());
  }
  // Not the mapper's: `localize` says which observation (the matcher does not need them).
  if (static_cast<int>(s.headings_local.size()) != s.degree) return std::nullopt;
  return s;
}

}  // namespace

std::size_t correctPairs(const DatasetTruth& truth) {
  std::size_t c = 0;
  for (const auto& row : truth.correct)
    for (const char v : row) c += v != 0;
  return c;
}

Dataset parseDataset(const FileReader& read, const CloudReader& clouds, const std::string& source,
                     bool labels, bool lazy) {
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
  std::vector<std::pair<std::string, std::string>> cloud_files;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const nlohmann::json& o = list[k];
    const std::string where = obs_name + ": observation " + std::to_string(k);
    // Sensed fields only; "truth" is read apart, for grading.
    matcher::NodeRecord n = readNode(o, where, clouds, source);
    if (lazy) {
      cloud_files.emplace_back(o["map2d"].get<std::string>(), o["scan3d"].get<std::string>());
      // Moved-from empty vectors: their memory goes back now (assigning {} would keep it).
      n.map2d = std::vector<Eigen::Vector2d>();
      n.points3d = std::vector<Eigen::Vector3d>();
      n.normals3d = std::vector<Eigen::Vector3d>();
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
    if (const std::optional<mapper::SensedStop> stop = readStop(o, where, ds.nodes.back(), odom))
      ds.stops.push_back(*stop);
    readTruth(o, where, node_local, ds.truth);
  }
  if (ds.stops.size() != ds.nodes.size()) ds.stops.clear();
  ds.truth.poses = ds.truth.T_world_vehicle.size() == ds.nodes.size();
  if (!ds.truth.poses) {
    ds.truth.T_world_vehicle.clear();
    ds.truth.T_world_node.clear();
  }
  ds.provenance = {{"source", source}, {"observations", ds.nodes.size()}};
  if (labels) readLabels(read("pairs_truth.csv"), source, index_of, ds.truth);
  if (lazy) ds.lazy = std::make_shared<LazyNodes>(ds.nodes, std::move(cloud_files), clouds, source);
  return ds;
}

std::shared_ptr<const matcher::NodeSource> nodeSource(const Dataset& ds) {
  if (ds.lazy) return ds.lazy;
  return std::make_shared<matcher::NodeVector>(ds.nodes);
}

Dataset parseDataset(const FileReader& read, const std::string& source, bool labels) {
  return parseDataset(
      read,
      [&](const std::string& name) {
        const std::string bytes = read(name);
        try {
          return decodePcd(bytes);
        } catch (const InputError& e) {
          throw InputError(source + "/" + name + ": " + e.what());
        }
      },
      source, labels);
}

Dataset loadDataset(const std::filesystem::path& dir_in, bool require_labels, bool lazy) {
  std::filesystem::path dir = dir_in;
  if (std::filesystem::exists(dir / "dataset" / "observations.json")) dir /= "dataset";
  if (!std::filesystem::exists(dir / "observations.json"))
    throw InputError(dir_in.string() + ": no observations.json (not a data set)");
  const bool labels = require_labels || std::filesystem::exists(dir / "pairs_truth.csv");
  Dataset ds = parseDataset([&](const std::string& name) { return readFile(dir / name); },
                            [dir](const std::string& name) { return readPcdFile(dir / name); },
                            dir.string(), labels, lazy);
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
                         const std::string& source, bool lazy) {
  // Lazy: the loader keeps a copy of the set (its spooled files are paths); otherwise the
  // set itself, not owned, for the time of the call.
  const std::shared_ptr<const OutputSet> from =
      lazy ? std::make_shared<const OutputSet>(files)
           : std::shared_ptr<const OutputSet>(std::shared_ptr<const OutputSet>{}, &files);
  const FileReader read = [from, prefix, source](const std::string& name) -> std::string {
    if (!from->contains(prefix + name)) throw InputError(source + ": no " + name);
    return from->read(prefix + name);
  };
  const CloudReader clouds = [read, source](const std::string& name) {
    const std::string bytes = read(name);
    try {
      return decodePcd(bytes);
    } catch (const InputError& e) {
      throw InputError(source + "/" + name + ": " + e.what());
    }
  };
  return parseDataset(read, clouds, source, true, lazy);
}

}  // namespace mineloop::app
