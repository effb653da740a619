#include "apps/localization.hpp"

#include <algorithm>
#include <map>
#include <sstream>
#include <unordered_map>

#include "apps/output.hpp"
#include "apps/scenario.hpp"
#include "common/error.hpp"
#include "common/json_fields.hpp"
#include "mapper/evidence.hpp"
#include "mapper/mapper.hpp"
#include "matcher/registry.hpp"
#include "results/degree_confusion.hpp"
#include "results/localization_files.hpp"
#include "results/pair_files.hpp"

namespace mineloop::app {
namespace {

std::size_t column(const std::vector<std::string>& header, const std::string& name,
                   const std::string& source) {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return k;
  throw InputError(source + ": line 1: no column \"" + name + "\"");
}

}  // namespace

std::vector<mapper::OdometrySample> parseOdometryCsv(const std::string& text,
                                                     const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(source + ": empty");
  const std::vector<std::string> header = results::splitCsv(line);
  const std::size_t ct = column(header, "t", source), cx = column(header, "odom_x", source),
                    cy = column(header, "odom_y", source), cw = column(header, "odom_yaw", source);
  std::vector<mapper::OdometrySample> out;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = results::splitCsv(line);
    const std::string where = source + ": line " + std::to_string(row);
    if (cells.size() != header.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " fields, the header has " +
                       std::to_string(header.size()));
    mapper::OdometrySample s;
    s.t = results::numberField(cells[ct], where);
    s.pose = {results::numberField(cells[cx], where), results::numberField(cells[cy], where), results::numberField(cells[cw], where)};
    if (!out.empty() && s.t < out.back().t) throw InputError(where + ": time goes backwards");
    out.push_back(s);
  }
  return out;
}

void readPairStages(const std::string& text, const std::string& source,
                    const std::vector<std::string>& stages,
                    std::vector<matcher::PairScore>& pairs) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(source + ": empty");
  const std::vector<std::string> header = results::splitCsv(line);
  const std::size_t ci = column(header, "i", source), cj = column(header, "j", source),
                    cs = column(header, "stage", source);
  std::map<std::string, int> index;
  for (int k = 0; k <= static_cast<int>(stages.size()); ++k)
    index[matcher::stageName(stages, k)] = k;
  std::map<std::pair<int, int>, int> stage_of;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = results::splitCsv(line);
    const std::string where = source + ": line " + std::to_string(row);
    if (cells.size() <= std::max({ci, cj, cs})) throw InputError(where + ": too few fields");
    const auto st = index.find(cells[cs]);
    if (st == index.end()) throw InputError(where + ": unknown stage \"" + cells[cs] + "\"");
    stage_of[{static_cast<int>(results::numberField(cells[ci], where)),
              static_cast<int>(results::numberField(cells[cj], where))}] = st->second;
  }
  for (matcher::PairScore& p : pairs) {
    const auto it = stage_of.find({p.i, p.j});
    if (it == stage_of.end())
      throw InputError(source + ": no row for the pair " + std::to_string(p.i) + "," +
                       std::to_string(p.j));
    p.stage = it->second;
  }
}

namespace {

/// The data set's arrivals in time order (ids need not be), and the truth of each.
std::vector<mapper::Arrival> timeOrderedArrivals(const Dataset& ds,
                                                 const std::vector<mapper::OdometrySample>& odometry,
                                                 double departure_distance,
                                                 std::vector<int>& junction) {
  std::vector<std::size_t> order(ds.stops.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return ds.stops[a].time < ds.stops[b].time;
  });
  std::vector<mapper::SensedStop> stops;
  junction.clear();
  for (const std::size_t k : order) {
    stops.push_back(ds.stops[k]);
    junction.push_back(k < ds.truth.junction.size() ? ds.truth.junction[k] : -1);
  }
  try {
    return mapper::arrivalsFromOdometry(stops, odometry, departure_distance);
  } catch (const std::invalid_argument& e) {
    throw InputError(ds.source + ": " + e.what());
  }
}

/// The shortest loop a drift is learnt from [m]: a junction seen again right away says
/// nothing of the odometry.
constexpr double kMinLoopPath = 10.0;

}  // namespace

void addTrainingMine(const Dataset& mine, const std::vector<mapper::OdometrySample>& odometry,
                     double departure_distance, MapperTraining& out) {
  for (std::size_t k = 0; k < mine.nodes.size() && k < mine.truth.degree.size(); ++k)
    out.degrees.emplace_back(mine.truth.degree[k], mine.nodes[k].degree);
  if (mine.stops.size() != mine.nodes.size() || mine.nodes.empty()) return;
  std::vector<int> junction;
  const std::vector<mapper::Arrival> arrivals =
      timeOrderedArrivals(mine, odometry, departure_distance, junction);
  for (const mapper::LoopSample& l : mapper::loopSamples(arrivals, junction))
    out.loops.push_back(l);
}

mapper::MapperSettings calibratedMapperSettings(mapper::MapperSettings settings,
                                                const MapperTraining& training) {
  const mapper::SensingModel learnt =
      mapper::calibrateSensing(training.degrees, settings.sensing.max_errors);
  mapper::SensingModel& s = settings.sensing;
  if (s.hidden_exit_rate < 0.0) s.hidden_exit_rate = learnt.hidden_exit_rate;
  if (s.phantom_exit_rate < 0.0) s.phantom_exit_rate = learnt.phantom_exit_rate;
  if (settings.loop_sigma_rel < 0.0)
    settings.loop_sigma_rel = mapper::calibrateLoopDrift(training.loops, kMinLoopPath);
  return settings;
}

nlohmann::json mapperModelJson(const mapper::MapperSettings& declared,
                               const mapper::MapperSettings& calibrated,
                               const MapperTraining& training) {
  const auto from = [](double declared_rate) {
    return declared_rate < 0.0 ? "training mines" : "scenario";
  };
  int loops = 0;
  for (const mapper::LoopSample& l : training.loops) loops += l.path >= kMinLoopPath;
  return {{"format", "mineloop.mapper_model/1"},
          {"hidden_exit_rate", calibrated.sensing.hidden_exit_rate},
          {"hidden_exit_rate_from", from(declared.sensing.hidden_exit_rate)},
          {"phantom_exit_rate", calibrated.sensing.phantom_exit_rate},
          {"phantom_exit_rate_from", from(declared.sensing.phantom_exit_rate)},
          {"max_sensing_errors", calibrated.sensing.max_errors},
          {"loop_sigma_rel", calibrated.loop_sigma_rel},
          {"loop_sigma_rel_from", from(declared.loop_sigma_rel)},
          {"training_observations", training.degrees.size()},
          {"training_loops", loops},
          {"training_degree_confusion", results::degreeConfusionJson(training.degrees)}};
}

mapper::MapperSettings settingsFromMapperModel(mapper::MapperSettings settings,
                                               const nlohmann::json& model,
                                               const std::string& source) {
  const auto fill = [&](double& rate, const char* key) {
    if (rate >= 0.0 || !model.contains(key)) return;
    rate = jsonNumber(model, key, source);
    if (!(rate >= 0.0 && rate <= 1.0))
      throw InputError(source + ": \"" + key + "\" must be in [0, 1]");
  };
  fill(settings.sensing.hidden_exit_rate, "hidden_exit_rate");
  fill(settings.sensing.phantom_exit_rate, "phantom_exit_rate");
  fill(settings.loop_sigma_rel, "loop_sigma_rel");
  return settings;
}

Localization localizeDataset(const Dataset& ds, const std::vector<mapper::OdometrySample>& odometry,
                             const matcher::PairScores& pairs,
                             const matcher::Calibration& calibration,
                             const mapper::MapperSettings& settings) {
  if (ds.stops.size() != ds.nodes.size() || ds.nodes.empty())
    throw InputError(ds.source +
                     ": the mapper needs time_s, branch_headings_rad (one per "
                     "corridor), arrival_heading_rad and odom_local in every observation");
  if (ds.truth.junction.size() != ds.nodes.size())
    throw InputError(ds.source + ": no truth.junction to grade the map against");
  std::vector<int> junction;
  const std::vector<mapper::Arrival> arrivals =
      timeOrderedArrivals(ds, odometry, settings.departure_distance, junction);
  std::unordered_map<int, int> degree_of;
  for (const mapper::Arrival& a : arrivals) degree_of[a.id] = a.degree;
  Localization out;
  out.input.evidence =
      mapper::evidenceFromScores(pairs, calibration, degree_of, settings.max_log_lr);
  out.input.arrivals = arrivals;
  out.input.junction = junction;
  mapper::Mapper m(settings, out.input.evidence);
  out.grade = results::localizeAndGrade(m, arrivals, junction, &out.seconds);
  out.grade.truth_contradicted_at =
      results::truthContradictedAt(m.arrivals(), junction, out.input.evidence, settings);
  out.csv = results::localizationCsv(out.grade);
  out.summary = results::localizationJson(out.grade);
  out.summary["max_hypotheses"] = settings.max_hypotheses;
  out.summary["prune_ratio"] = settings.prune_ratio;
  out.summary["hidden_exit_rate"] = settings.sensing.hidden_exit_rate;
  out.summary["phantom_exit_rate"] = settings.sensing.phantom_exit_rate;
  out.summary["loop_sigma_rel"] = settings.loop_sigma_rel;
  out.timing = results::localizationTimingJson(out.seconds);
  return out;
}

namespace {

/// The held-out pairs (with their stages) and calibration of a run's matcher `name`.
void readMatcherPairs(const std::filesystem::path& run_dir, const nlohmann::json& summary,
                      const std::string& name, const Dataset& ds,
                      std::vector<matcher::PairScore>& pairs, matcher::Calibration& calibration) {
  const std::string file = (run_dir / "summary.json").string();
  const std::string where = file + ": matchers." + name + ".held_out";
  const nlohmann::json& matchers = jsonField(summary, "matchers", file);
  if (!matchers.contains(name))
    throw InputError(file + ": the run graded no matcher \"" + name + "\"");
  const nlohmann::json& entry = jsonField(matchers[name], "held_out", where);
  const std::filesystem::path model_path = run_dir / jsonString(entry, "model", where);
  const nlohmann::json model = parseJson(readFile(model_path), model_path.string());
  const std::unique_ptr<matcher::Matcher> m = matcher::matcherFromModel(model, model_path.string());
  calibration = m->calibration();
  if (calibration.degrees.empty())
    throw InputError(model_path.string() + ": no calibration in the model (train it again)");
  std::vector<int> ids;
  for (const matcher::NodeRecord& n : ds.nodes) ids.push_back(n.id);
  const std::filesystem::path scores_path = run_dir / jsonString(entry, "scores_file", where);
  const std::filesystem::path pairs_path = run_dir / jsonString(entry, "pairs_file", where);
  pairs = results::parseScoresCsv(readFile(scores_path), scores_path.string(), ids).pairs;
  readPairStages(readFile(pairs_path), pairs_path.string(), m->stages(), pairs);
}

bool uncalibrated(const mapper::MapperSettings& s) {
  return s.sensing.hidden_exit_rate < 0.0 || s.sensing.phantom_exit_rate < 0.0 ||
         s.loop_sigma_rel < 0.0;
}

/// The rates a run's mapper ran with: its mapper_model.json, and for a rate it lacks (a run
/// made before that rate was learnt) the run's training mines (training/*/dataset) again.
mapper::MapperSettings runMapperSettings(const std::filesystem::path& run_dir,
                                         mapper::MapperSettings settings) {
  if (!uncalibrated(settings)) return settings;
  const std::filesystem::path model_path = run_dir / "mapper_model.json";
  if (std::filesystem::exists(model_path))
    settings = settingsFromMapperModel(
        settings, parseJson(readFile(model_path), model_path.string()), model_path.string());
  if (!uncalibrated(settings) || !std::filesystem::is_directory(run_dir / "training"))
    return settings;
  std::vector<std::filesystem::path> mines;
  for (const auto& e : std::filesystem::directory_iterator(run_dir / "training"))
    if (e.is_directory()) mines.push_back(e.path());
  std::sort(mines.begin(), mines.end());
  MapperTraining training;
  for (const std::filesystem::path& mine : mines) {
    const Dataset ds = loadDataset(mine / "dataset", false, true);
    const std::filesystem::path traj = mine / "dataset" / "trajectory.csv";
    addTrainingMine(ds, parseOdometryCsv(readFile(traj), traj.string()),
                    settings.departure_distance, training);
  }
  return calibratedMapperSettings(settings, training);
}

}  // namespace

namespace {

/// The training score files: each named file, and the mine_*.csv of each directory, sorted.
std::vector<std::filesystem::path> trainingScoreFiles(const std::vector<std::string>& given) {
  std::vector<std::filesystem::path> out;
  for (const std::string& g : given) {
    if (!std::filesystem::is_directory(g)) {
      out.emplace_back(g);
      continue;
    }
    std::vector<std::filesystem::path> inside;
    for (const auto& e : std::filesystem::directory_iterator(g))
      if (e.path().extension() == ".csv" && e.path().stem().string().rfind("mine_", 0) == 0)
        inside.push_back(e.path());
    if (inside.empty()) throw InputError(g + ": no mine_K.csv in the directory");
    std::sort(inside.begin(), inside.end());
    out.insert(out.end(), inside.begin(), inside.end());
  }
  return out;
}

}  // namespace

OutsideLocalization localizeOutsideScores(const std::filesystem::path& run_dir, const Dataset& test,
                                          const std::vector<matcher::PairScore>& scores,
                                          const std::vector<std::string>& training_scores) {
  const std::filesystem::path resolved = run_dir / "scenario.resolved.yaml";
  const std::filesystem::path traj = run_dir / "dataset" / "trajectory.csv";
  if (!std::filesystem::exists(resolved) || !std::filesystem::exists(traj))
    throw InputError(run_dir.string() +
                     ": --training-scores needs a run directory (scenario.resolved.yaml, "
                     "dataset/trajectory.csv, training/)");
  OutsideLocalization out;
  std::vector<std::pair<double, bool>> labelled;  // (score, correct) of the training pairs
  for (const std::filesystem::path& file : trainingScoreFiles(training_scores)) {
    const std::filesystem::path mine = run_dir / "training" / file.stem() / "dataset";
    if (!std::filesystem::is_directory(mine))
      throw InputError(file.string() + ": \"" + file.stem().string() +
                       "\" is no training mine of " + run_dir.string() + " (training/" +
                       file.stem().string() + "/dataset)");
    const Dataset ds = loadDataset(mine, true, true);
    const results::PairTruth truth = pairTruth(ds);
    const results::ScoresFile f = results::parseScoresCsv(readFile(file), file.string(), truth.ids);
    std::map<int, std::size_t> position;
    for (std::size_t k = 0; k < truth.ids.size(); ++k) position[truth.ids[k]] = k;
    for (const matcher::PairScore& p : f.pairs)
      labelled.emplace_back(p.score, truth.correct[position.at(p.i)][position.at(p.j)] != 0);
  }
  out.training_pairs = labelled.size();
  const matcher::Calibration calibration = matcher::outsideCalibration(labelled);
  out.calibration = matcher::calibrationJson(calibration);
  std::vector<matcher::PairScore> pairs = scores;
  for (matcher::PairScore& p : pairs) p.stage = std::isfinite(p.score) ? 1 : 0;
  const Scenario sc = parseScenario(readFile(resolved), resolved.string(), {});
  out.result = localizeDataset(test, parseOdometryCsv(readFile(traj), traj.string()), pairs,
                               calibration,
                               runMapperSettings(run_dir, mapper::mapperSettings(sc.mapper)));
  return out;
}

LocalizeCommand runLocalizeCommand(const std::filesystem::path& run_dir, const std::string& name,
                                   const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides)
    if (o.rfind("mapper.", 0) != 0)
      throw InputError("--set " + o + ": only mapper.* keys apply to localize");
  const std::filesystem::path summary_path = run_dir / "summary.json";
  const nlohmann::json summary = parseJson(readFile(summary_path), summary_path.string());
  LocalizeCommand out;
  out.matcher = name.empty() ? jsonString(summary, "matcher", summary_path.string()) : name;
  const Scenario sc = parseScenario(readFile(run_dir / "scenario.resolved.yaml"),
                                    (run_dir / "scenario.resolved.yaml").string(), overrides);
  const Dataset ds = loadDataset(run_dir, true);
  std::vector<matcher::PairScore> pairs;
  matcher::Calibration calibration;
  if (out.matcher != kNoMatcher) readMatcherPairs(run_dir, summary, out.matcher, ds, pairs, calibration);
  const std::filesystem::path traj = run_dir / "dataset" / "trajectory.csv";
  const mapper::MapperSettings settings =
      runMapperSettings(run_dir, mapper::mapperSettings(sc.mapper));
  out.result = localizeDataset(ds, parseOdometryCsv(readFile(traj), traj.string()), pairs,
                               calibration, settings);
  return out;
}

}  // namespace mineloop::app
