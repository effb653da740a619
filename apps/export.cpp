#include "apps/export.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <sstream>

#include "apps/experiment.hpp"
#include "apps/format.hpp"
#include "apps/matching.hpp"
#include "apps/output.hpp"
#include "matcher/paper_matcher.hpp"
#include "matcher/paper_model.hpp"
#include "common/error.hpp"
#include "common/stopwatch.hpp"

namespace mineloop::app {
namespace {

constexpr const char* kFormat = "mineloop.export/1";

/// The innermost message of HDF5's error stack (e.g. "unable to open file: ... Permission
/// denied"), or "".
std::string hdf5Message() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &message);
  return message;
}

/// HDF5 prints its error stack to stderr by default; errors are reported as exceptions here.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// An open HDF5 object, closed when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  /// Closes now; false when HDF5 reports an error (for the file: data not written out).
  bool close() {
    const herr_t status = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return status >= 0;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

template <class T>
struct Types;
template <>
struct Types<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct Types<float> {
  static hid_t memory() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};
template <>
struct Types<std::int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct Types<std::int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
};
template <>
struct Types<std::int8_t> {
  static hid_t memory() { return H5T_NATIVE_INT8; }
  static hid_t file() { return H5T_STD_I8LE; }
};

/// Writes groups, arrays and attributes into one file; any HDF5 failure is an InputError
/// naming the file and the object.
class Writer {
 public:
  /// No modification times in the object headers: the same input gives the same bytes.
  explicit Writer(std::string file)
      : file_(std::move(file)),
        group_plist_(check(H5Pcreate(H5P_GROUP_CREATE), "group creation list"), H5Pclose),
        dataset_plist_(check(H5Pcreate(H5P_DATASET_CREATE), "dataset creation list"), H5Pclose) {
    checkStatus(H5Pset_obj_track_times(group_plist_.get(), 0), "group creation list");
    checkStatus(H5Pset_obj_track_times(dataset_plist_.get(), 0), "dataset creation list");
  }

  [[noreturn]] void fail(const std::string& what) const {
    const std::string detail = hdf5Message();
    throw InputError("cannot write " + file_ + ": " + what + (detail.empty() ? "" : ": " + detail));
  }
  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) fail(what);
    return id;
  }
  void checkStatus(herr_t status, const std::string& what) const {
    if (status < 0) fail(what);
  }

  Handle group(hid_t parent, const std::string& name) const {
    return Handle(
        check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, group_plist_.get(), H5P_DEFAULT),
              "group " + name),
        H5Gclose);
  }

  /// A row-major array of shape `dims` (the product of `dims` values).
  template <class T>
  void array(hid_t parent, const std::string& name, const std::vector<T>& values,
             const std::vector<hsize_t>& dims, const char* units = nullptr) const {
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    if (count != values.size()) throw std::logic_error("export: " + name + " has the wrong size");
    Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       "dataspace of " + name),
                 H5Sclose);
    Handle set(check(H5Dcreate2(parent, name.c_str(), Types<T>::file(), space.get(), H5P_DEFAULT,
                                dataset_plist_.get(), H5P_DEFAULT),
                     "dataset " + name),
               H5Dclose);
    if (count > 0) {
      checkStatus(
          H5Dwrite(set.get(), Types<T>::memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "dataset " + name);
    }
    if (units) attribute(set.get(), "units", units);
  }

  /// 4x4 homogeneous matrices, row major: shape [n, 4, 4].
  void transforms(hid_t parent, const std::string& name,
                  const std::vector<Eigen::Isometry3d>& T) const {
    std::vector<double> v;
    v.reserve(16 * T.size());
    for (const Eigen::Isometry3d& t : T)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) v.push_back(t.matrix()(r, c));
    array(parent, name, v, {T.size(), 4, 4}, "m");
  }

  void attribute(hid_t object, const std::string& name, const std::string& value) const {
    Handle type(stringType(), H5Tclose);
    Handle space(check(H5Screate(H5S_SCALAR), "attribute " + name), H5Sclose);
    Handle attr(
        check(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              "attribute " + name),
        H5Aclose);
    const char* text = value.c_str();
    checkStatus(H5Awrite(attr.get(), type.get(), &text), "attribute " + name);
  }

  void attribute(hid_t object, const std::string& name,
                 const std::vector<std::string>& values) const {
    Handle type(stringType(), H5Tclose);
    const hsize_t n = values.size();
    Handle space(check(H5Screate_simple(1, &n, nullptr), "attribute " + name), H5Sclose);
    Handle attr(
        check(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              "attribute " + name),
        H5Aclose);
    std::vector<const char*> text;
    for (const std::string& v : values) text.push_back(v.c_str());
    checkStatus(H5Awrite(attr.get(), type.get(), text.data()), "attribute " + name);
  }

  void attribute(hid_t object, const std::string& name, std::int64_t value) const {
    Handle space(check(H5Screate(H5S_SCALAR), "attribute " + name), H5Sclose);
    Handle attr(check(H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT,
                                 H5P_DEFAULT),
                      "attribute " + name),
                H5Aclose);
    checkStatus(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), "attribute " + name);
  }

 private:
  /// Variable-length UTF-8 strings: h5py reads them as str.
  hid_t stringType() const {
    const hid_t t = check(H5Tcopy(H5T_C_S1), "string type");
    if (H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
      H5Tclose(t);
      fail("string type");
    }
    return t;
  }

  std::string file_;
  Handle group_plist_, dataset_plist_;
};

std::vector<std::int64_t> offsetsOf(const std::vector<std::size_t>& counts) {
  std::vector<std::int64_t> off{0};
  for (std::size_t c : counts) off.push_back(off.back() + static_cast<std::int64_t>(c));
  return off;
}

void writeObservations(const Writer& w, hid_t parent, const Dataset& ds) {
  const std::size_t n = ds.nodes.size();
  {
    Handle g = w.group(parent, "observations");
    std::vector<std::int32_t> id, degree;
    std::vector<double> radius, node_local, odom;
    for (std::size_t k = 0; k < n; ++k) {
      const matcher::NodeRecord& r = ds.nodes[k];
      id.push_back(r.id);
      degree.push_back(r.degree);
      radius.push_back(r.radius);
      node_local.insert(node_local.end(), {r.position.x(), r.position.y()});
      const Eigen::Vector3d& o = ds.odom_local[k];
      odom.insert(odom.end(), {o.x(), o.y(), o.z()});
    }
    w.array(g.get(), "id", id, {n});
    w.array(g.get(), "degree", degree, {n});
    w.array(g.get(), "radius_m", radius, {n}, "m");
    w.array(g.get(), "node_local", node_local, {n, 2}, "m");
    w.array(g.get(), "odom_local", odom, {n, 3}, "m, m, rad");
    w.attribute(g.get(), "odom_local_columns", std::vector<std::string>{"x", "y", "yaw"});
  }
  {
    Handle g = w.group(parent, "map2d");
    std::vector<float> points;
    std::vector<std::size_t> counts;
    for (const matcher::NodeRecord& r : ds.nodes) {
      counts.push_back(r.map2d.size());
      for (const Eigen::Vector2d& p : r.map2d)
        points.insert(points.end(), {static_cast<float>(p.x()), static_cast<float>(p.y())});
    }
    w.array(g.get(), "points", points, {points.size() / 2, 2}, "m");
    w.array(g.get(), "offsets", offsetsOf(counts), {n + 1});
  }
  {
    Handle g = w.group(parent, "scan3d");
    std::vector<float> points, normals;
    std::vector<std::size_t> counts;
    for (const matcher::NodeRecord& r : ds.nodes) {
      counts.push_back(r.points3d.size());
      for (std::size_t k = 0; k < r.points3d.size(); ++k) {
        for (int d = 0; d < 3; ++d) {
          points.push_back(static_cast<float>(r.points3d[k][d]));
          normals.push_back(static_cast<float>(r.normals3d[k][d]));
        }
      }
    }
    w.array(g.get(), "points", points, {points.size() / 3, 3}, "m");
    w.array(g.get(), "normals", normals, {normals.size() / 3, 3});
    w.array(g.get(), "offsets", offsetsOf(counts), {n + 1});
  }
  {
    Handle g = w.group(parent, "truth");
    std::vector<std::int32_t> degree(ds.truth.degree.begin(), ds.truth.degree.end()),
        junction(ds.truth.junction.begin(), ds.truth.junction.end());
    w.array(g.get(), "degree", degree, {n});
    w.array(g.get(), "junction", junction, {n});
    w.transforms(g.get(), "T_world_vehicle", ds.truth.T_world_vehicle);
    w.transforms(g.get(), "T_world_node", ds.truth.T_world_node);
  }
}

/// The paper's stages as its matcher lists them, then "accepted".
std::vector<std::string> stageNames(bool retrieval) {
  std::vector<std::string> names;
  for (const matcher::Stage s : matcher::paperStages(retrieval)) names.push_back(matcher::toString(s));
  names.push_back(matcher::toString(matcher::Stage::kAccepted));
  return names;
}

std::vector<std::string> statusNames() {
  std::vector<std::string> names;
  for (int s = 0; s <= static_cast<int>(matcher::IcpStatus::kNonFinite); ++s)
    names.push_back(matcher::toString(static_cast<matcher::IcpStatus>(s)));
  return names;
}

void writePairs(const Writer& w, hid_t parent, const Dataset& ds,
                const std::vector<matcher::PairResult>& results, bool retrieval) {
  const std::size_t n = ds.nodes.size();
  const std::size_t p = n > 0 ? n * (n - 1) : 0;
  if (results.size() != p) throw std::logic_error("export: pair results do not match the nodes");
  std::vector<std::int32_t> pi, pj;
  std::vector<std::int8_t> truth, stage, status2d, status3d, has2d, has3d;
  std::vector<double> errors, xi2d, xi3d, probability;
  std::vector<Eigen::Isometry3d> T_truth, T_matcher;
  T_truth.reserve(p);
  T_matcher.reserve(p);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const matcher::PairResult& r = results[k++];
      if (r.i != ds.nodes[i].id || r.j != ds.nodes[j].id)
        throw std::logic_error("export: pair results are not in i major, j minor order");
      pi.push_back(static_cast<std::int32_t>(i));
      pj.push_back(static_cast<std::int32_t>(j));
      truth.push_back(ds.truth.correct[i][j] ? 1 : 0);
      T_truth.push_back(truthTransform(ds.truth, i, j));
      stage.push_back(static_cast<std::int8_t>(matcher::paperStageIndex(r.stage, retrieval)));
      // The TrICP status of every alignment that ran (the 2D one from the mse2d stage on, the
      // 3D one from the classifier on), failed ones included; -1: not run.
      status2d.push_back(r.stage >= matcher::Stage::kMse2d ? static_cast<std::int8_t>(r.status2d)
                                                           : -1);
      status3d.push_back(
          r.stage >= matcher::Stage::kClassifier ? static_cast<std::int8_t>(r.status3d) : -1);
      has2d.push_back(r.has2d ? 1 : 0);
      has3d.push_back(r.has3d ? 1 : 0);
      for (int e = 0; e < matcher::kErrorElements; ++e) errors.push_back(r.errors(e));
      xi2d.push_back(r.xi2d);
      xi3d.push_back(r.xi3d);
      probability.push_back(r.probability);
      T_matcher.push_back(r.T_target_source);
    }
  }
  Handle g = w.group(parent, "pairs");
  w.array(g.get(), "i", pi, {p});
  w.array(g.get(), "j", pj, {p});
  w.array(g.get(), "truth", truth, {p});
  w.transforms(g.get(), "T_target_source_truth", T_truth);
  w.array(g.get(), "stage", stage, {p});
  {
    Handle s(w.check(H5Dopen2(g.get(), "stage", H5P_DEFAULT), "dataset stage"), H5Dclose);
    w.attribute(s.get(), "names", stageNames(retrieval));
  }
  w.array(g.get(), "has2d", has2d, {p});
  w.array(g.get(), "has3d", has3d, {p});
  w.array(g.get(), "status2d", status2d, {p});
  w.array(g.get(), "status3d", status3d, {p});
  for (const char* name : {"status2d", "status3d"}) {
    Handle s(w.check(H5Dopen2(g.get(), name, H5P_DEFAULT), std::string("dataset ") + name),
             H5Dclose);
    w.attribute(s.get(), "names", statusNames());
  }
  w.array(g.get(), "errors", errors, {p, static_cast<hsize_t>(matcher::kErrorElements)});
  {
    Handle s(w.check(H5Dopen2(g.get(), "errors", H5P_DEFAULT), "dataset errors"), H5Dclose);
    w.attribute(
        s.get(), "columns",
        std::vector<std::string>{"radius_diff_m", "mse2d_m2", "mse3d_m2", "normal_angle_rad"});
  }
  w.array(g.get(), "xi2d", xi2d, {p});
  w.array(g.get(), "xi3d", xi3d, {p});
  w.array(g.get(), "probability", probability, {p});
  w.transforms(g.get(), "T_target_source", T_matcher);
}

/// Fails early, before the matching, when `file` cannot be written: it is a directory, or
/// its nearest existing ancestor is not a writable directory.
void checkWritable(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError("cannot write " + file.string() + ": it is a directory");
  std::filesystem::path dir = std::filesystem::absolute(file, ec).parent_path();
  while (!std::filesystem::exists(dir, ec) && dir.has_relative_path()) dir = dir.parent_path();
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError("cannot write " + file.string() + ": " + dir.string() + " is not a directory");
  if (access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError("cannot write " + file.string() + ": " + dir.string() + " is not writable");
}

std::string exportImage(const std::vector<ExportedSet>& sets, const ExportModel& model,
                        const std::string& file) {
  for (const ExportedSet& s : sets) {
    if (!s.dataset->truth.labelled || !s.dataset->truth.poses)
      throw std::logic_error("export: " + s.dataset->source + " has no labels or truth poses");
  }
  const QuietErrors quiet;
  const Writer w(file);
  // In memory (the core driver without a backing store): HDF5 never writes to the disk, so a
  // full disk is an ordinary write error of the image below. (Closing a file whose write
  // failed leaves it open inside HDF5 1.10, which then crashes at exit.)
  Handle fapl(w.check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
  w.checkStatus(H5Pset_fapl_core(fapl.get(), 16 << 20, 0), "file access list");
  Handle f(w.check(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "the file"),
           H5Fclose);
  w.attribute(f.get(), "format", kFormat);
  w.attribute(f.get(), "model_protocol", model.protocol);
  w.attribute(f.get(), "model_file", model.file);
  w.attribute(f.get(), "model", model.model.dump());
  w.attribute(f.get(), "datasets", static_cast<std::int64_t>(sets.size()));
  {
    Handle all = w.group(f.get(), "datasets");
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const Dataset& ds = *sets[k].dataset;
      Handle g = w.group(all.get(), std::to_string(k));
      w.attribute(g.get(), "source", ds.source);
      w.attribute(g.get(), "provenance", ds.provenance.dump());
      w.attribute(g.get(), "observations", static_cast<std::int64_t>(ds.nodes.size()));
      writeObservations(w, g.get(), ds);
      writePairs(w, g.get(), ds, *sets[k].pairs, sets[k].retrieval);
    }
  }
  // H5Fget_file_image does not flush the metadata cache first (1.10.8): flushed here.
  w.checkStatus(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), "flushing the file");
  const ssize_t size = H5Fget_file_image(f.get(), nullptr, 0);
  if (size < 0) w.fail("the file image");
  std::string image(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(f.get(), image.data(), image.size()) != size) w.fail("the file image");
  if (!f.close()) w.fail("closing the file");
  return image;
}

}  // namespace

Eigen::Isometry3d truthTransform(const DatasetTruth& truth, std::size_t i, std::size_t j) {
  return truth.T_world_node.at(j).inverse(Eigen::Isometry) * truth.T_world_node.at(i);
}

void writeExportFile(const std::filesystem::path& file, const std::vector<ExportedSet>& sets,
                     const ExportModel& model) {
  OutputSet out;
  out.add(file.filename().string(), exportImage(sets, model, file.string()));
  try {
    // DIR/.NAME.tmp, then renamed into place; removed on failure.
    out.commit(file.has_parent_path() ? file.parent_path() : std::filesystem::path("."));
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

void runExportCommand(const std::vector<std::string>& paths, const std::string& out_file,
                      const std::string& model_file, const std::vector<std::string>& overrides,
                      std::string* report) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!model_file.empty() && !overrides.empty())
    throw InputError("--set applies to the in-sample training only; " + model_file +
                     " carries its own settings");
  ExportModel info;
  matcher::PaperModel model;
  const std::string model_text = model_file.empty() ? "" : readFile(model_file);
  if (!model_file.empty()) {
    const nlohmann::json j = parseJson(model_text, model_file);
    if (j.value("matcher", "paper") != "paper")
      throw InputError(model_file + ": a model of \"" + j.value("matcher", "") +
                       "\"; the export holds the paper matcher's values");
    model = matcher::paperModelFromJson(j, model_file);
  }
  const matcher::ParamValues params = matcherParamsFromOverrides("paper", overrides);
  std::vector<Dataset> sets;
  for (const std::string& p : paths) {
    Dataset ds = loadDataset(p, false);
    if (!ds.truth.labelled)
      throw InputError(p + ": no pairs_truth.csv (the export needs a labelled data set)");
    if (!ds.truth.poses)
      throw InputError(ds.source +
                       "/observations.json: not every observation has "
                       "truth.T_world_vehicle (the export needs the truth poses)");
    sets.push_back(std::move(ds));
  }
  checkWritable(out_file);
  const double load_seconds = secondsSince(t0);
  double train_seconds = 0.0;
  std::vector<const Dataset*> ptrs;
  for (const Dataset& d : sets) ptrs.push_back(&d);
  if (model_file.empty()) {
    const TrainedMatcher tr = trainMatcher("paper", params, ptrs);
    // Matched with the model as written, as `mineloop run` does.
    model = matcher::paperModelFromJson(tr.model, "the in-sample model");
    info = {kInSample, "", tr.model};
    train_seconds = tr.seconds;
  } else {
    info = {"given", model_file, parseJson(model_text, model_file)};
  }
  auto t1 = std::chrono::steady_clock::now();
  std::vector<std::vector<matcher::PairResult>> runs;
  const bool retrieval = model.config.retrieval.k > 0;
  for (const Dataset& d : sets) {
    std::optional<matcher::RetrievalSet> kept;
    if (retrieval) kept = matcher::retrieveNodes(d.nodes, model.config.retrieval);
    runs.push_back(matcher::matchAll(matcher::prepareNodes(d.nodes, model.config.prepare),
                                     model.model, model.config.match, nullptr,
                                     kept ? &*kept : nullptr));
  }
  const double match_seconds = secondsSince(t1);
  std::vector<ExportedSet> exported;
  for (std::size_t k = 0; k < sets.size(); ++k)
    exported.push_back({&sets[k], &runs[k], retrieval});
  t1 = std::chrono::steady_clock::now();
  writeExportFile(out_file, exported, info);
  const double write_seconds = secondsSince(t1);
  if (report) {
    std::size_t observations = 0, pairs = 0, correct = 0;
    for (std::size_t k = 0; k < sets.size(); ++k) {
      observations += sets[k].nodes.size();
      pairs += runs[k].size();
      correct += correctPairs(sets[k].truth);
    }
    std::ostringstream r;
    r << "exported " << sets.size() << " data set(s): " << observations << " observations, "
      << pairs << " ordered pairs (" << correct << " correct), model " << info.protocol
      << (model_file.empty() ? "" : " (" + model_file + ")") << ", in "
      << fixed(secondsSince(t0), 1) << " s (load " << fixed(load_seconds, 1) << ", train "
      << fixed(train_seconds, 1) << ", match " << fixed(match_seconds, 1) << ", write "
      << fixed(write_seconds, 1) << ")";
    *report = r.str();
  }
}

}  // namespace mineloop::app
