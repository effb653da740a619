#include "apps/report.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "apps/dataset.hpp"
#include "apps/experiment.hpp"
#include "apps/format.hpp"
#include "apps/matching.hpp"
#include "common/error.hpp"
#include "matcher/paper_matcher.hpp"
#include "results/curves.hpp"
#include "results/pair_files.hpp"
#include "results/pairs.hpp"

namespace mineloop::app {
namespace {

using matcher::PairResult;
using matcher::Stage;

nlohmann::json readJson(const std::filesystem::path& path) {
  return parseJson(readFile(path), path.string());
}

/// Calls `row` with the fields of each row of a CSV file, read line by line (a big run's
/// pairs.csv is gigabytes); the header row must be `header`.
template <class Row>
void forEachCsvRow(const std::filesystem::path& path, const std::string& header,
                   const std::string& where, Row&& row) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + path.string());
  std::string line;
  if (!std::getline(in, line) || line != header)
    throw InputError(where + ": header is not \"" + header + "\"");
  const std::size_t columns = std::count(header.begin(), header.end(), ',') + 1;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f = results::splitCsv(line);
    if (f.size() != columns)
      throw InputError(where + ": line " + std::to_string(rows + 2) + " has " +
                       std::to_string(f.size()) + " fields, not " + std::to_string(columns));
    ++rows;
    row(f);
  }
  if (in.bad()) throw InputError("cannot read " + path.string());
}

/// Every row of a small CSV file.
std::vector<std::vector<std::string>> csvRows(const std::filesystem::path& path,
                                              const std::string& header, const std::string& where) {
  std::vector<std::vector<std::string>> rows;
  forEachCsvRow(path, header, where,
                [&](std::vector<std::string>& f) { rows.push_back(std::move(f)); });
  return rows;
}

double number(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError(where + ": \"" + s + "\" is not a number");
  return v;
}

/// What the report needs of a pairs.csv, held compactly (a big run's file has millions of
/// rows): every pair's source and ranking score, and in full only the pairs that reached the
/// classifier, the only ones an overlay can pick.
struct PairsFile {
  struct Scored {
    int i = 0;           ///< source observation
    double score = 0.0;  ///< results::rankingScore
  };
  std::vector<Scored> scored;
  std::vector<bool> truth;          ///< per row
  std::vector<PairResult> reached;  ///< the rows that reached the classifier, in order
  std::vector<bool> reached_truth;
};

/// pairs.csv as `mineloop match` writes it (labelled).
PairsFile readPairs(const std::filesystem::path& path) {
  const std::string header = results::pairsCsvHeader(
      matcher::PaperMatcher(matcher::ParamValues(matcher::paperParams())).features());
  const std::string where = path.string();
  PairsFile f;
  forEachCsvRow(path, header, where, [&](const std::vector<std::string>& r) {
    const std::string at = where + ": pair " + r[0] + "," + r[1];
    PairResult p;
    p.i = static_cast<int>(number(r[0], at));
    p.j = static_cast<int>(number(r[1], at));
    if (r[2] != "0" && r[2] != "1") throw InputError(at + ": truth is not 0 or 1");
    bool known = false;
    for (const Stage s : {Stage::kDegree, Stage::kRadius, Stage::kRetrieval, Stage::kMse2d,
                          Stage::kClassifier, Stage::kAccepted})
      if (r[3] == matcher::toString(s)) p.stage = s, known = true;
    if (!known) throw InputError(at + ": unknown stage \"" + r[3] + "\"");
    for (int e = 0; e < matcher::kErrorElements; ++e) p.errors(e) = number(r[4 + e], at);
    p.xi2d = number(r[8], at);
    p.xi3d = number(r[9], at);
    p.probability = number(r[10], at);
    double v[6];
    for (int k = 0; k < 6; ++k) v[k] = number(r[13 + k], at);
    p.T_target_source = poseFromXyzRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
    f.scored.push_back({p.i, results::rankingScore(p)});
    f.truth.push_back(r[2] == "1");
    if (p.stage == Stage::kClassifier || p.stage == Stage::kAccepted) {
      f.reached.push_back(p);
      f.reached_truth.push_back(f.truth.back());
    }
  });
  return f;
}

/// The 2D pose (x, y, yaw) as an isometry.
Eigen::Isometry2d pose2(double x, double y, double yaw) {
  return Eigen::Translation2d(x, y) * Eigen::Rotation2Dd(yaw);
}

std::string funnelCsv(const nlohmann::json& summary) {
  std::ostringstream csv;
  csv << "protocol,degree,stage,incorrect,correct\n";
  const auto rows = [&](const std::string& protocol, const std::string& degree,
                        const nlohmann::json& funnel) {
    for (const auto& r : funnel)
      csv << protocol << ',' << degree << ',' << r.at("stage").get<std::string>() << ','
          << r.at("incorrect").get<int>() << ',' << r.at("correct").get<int>() << '\n';
  };
  rows("paper", "all", paperFunnel());
  for (const char* protocol : {kHeldOut, kInSample}) {
    if (!summary.contains(protocol)) continue;
    const nlohmann::json& p = summary[protocol];
    rows(protocol, "all", p.at("funnel"));
    for (const auto& [degree, funnel] : p.at("per_degree").items()) rows(protocol, degree, funnel);
  }
  return csv.str();
}

/// The true and odometry tracks in the mine frame; odometry anchored at the true start pose.
std::string trackCsv(const std::filesystem::path& path, Eigen::Isometry2d* T_world_odom) {
  const std::string header = "t,x,y,z,roll,pitch,yaw,odom_x,odom_y,odom_yaw";
  const auto rows = csvRows(path, header, path.string());
  if (rows.empty()) throw InputError(path.string() + ": no samples");
  std::ostringstream csv;
  csv << "t,true_x,true_y,odom_x,odom_y\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::string at = path.string() + ": line " + std::to_string(k + 2);
    double v[10];
    for (int c = 0; c < 10; ++c) v[c] = number(rows[k][c], at);
    if (k == 0) *T_world_odom = pose2(v[1], v[2], v[6]) * pose2(v[7], v[8], v[9]).inverse();
    const Eigen::Vector2d odom = *T_world_odom * Eigen::Vector2d(v[7], v[8]);
    csv << fixed(v[0], 3) << ',' << fixed(v[1]) << ',' << fixed(v[2]) << ',' << fixed(odom.x())
        << ',' << fixed(odom.y()) << '\n';
  }
  return csv.str();
}

/// Each detected node placed with odometry and with the true pose.
std::string nodesCsv(const nlohmann::json& observations, const Eigen::Isometry2d& T_world_odom,
                     const std::string& where) {
  std::ostringstream csv;
  csv << "id,degree,radius_m,odom_x,odom_y,true_x,true_y,truth_junction,truth_degree,"
         "position_error_m\n";
  for (const auto& o : jsonField(observations, "observations", where)) {
    const nlohmann::json& odom = jsonField(o, "odom_local", where);
    const nlohmann::json& local = jsonField(o, "node_local", where);
    const nlohmann::json& truth = jsonField(o, "truth", where);
    const nlohmann::json& world = jsonField(truth, "node_world", where);
    const Eigen::Vector2d node_odom =
        pose2(jsonNumber(odom, "x", where), jsonNumber(odom, "y", where),
              jsonNumber(odom, "yaw", where)) *
        Eigen::Vector2d(local.at(0).get<double>(), local.at(1).get<double>());
    const Eigen::Vector2d node_world = T_world_odom * node_odom;
    csv << o.at("id").get<int>() << ',' << o.at("degree").get<int>() << ','
        << fixed(jsonNumber(o, "radius_m", where)) << ',' << fixed(node_world.x()) << ','
        << fixed(node_world.y()) << ',' << fixed(world.at(0).get<double>()) << ','
        << fixed(world.at(1).get<double>()) << ',' << truth.at("junction").get<int>() << ','
        << truth.at("degree").get<int>() << ','
        << fixed(jsonNumber(truth, "position_error_m", where)) << '\n';
  }
  return csv.str();
}

/// ROC and PR curves of each protocol, over all pairs and per true degree of the source node.
void addCurves(const std::vector<std::pair<std::string, PairsFile>>& protocols,
               const std::vector<int>& true_degree, OutputSet& files) {
  std::ostringstream csv;
  csv << "protocol,degree,curve,threshold,x,y\n";
  nlohmann::json areas = nlohmann::json::object();
  for (const auto& [protocol, f] : protocols) {
    std::map<std::string, std::pair<std::vector<double>, std::vector<bool>>> groups;
    for (std::size_t k = 0; k < f.scored.size(); ++k) {
      const int i = f.scored[k].i;
      const double score = f.scored[k].score;
      for (const std::string& g :
           {std::string("all"),
            std::to_string(i >= 0 && i < static_cast<int>(true_degree.size()) ? true_degree[i]
                                                                              : 0)}) {
        groups[g].first.push_back(score);
        groups[g].second.push_back(f.truth[k]);
      }
    }
    for (const auto& [degree, data] : groups) {
      const results::RankingCurves c = results::rankingCurves(data.first, data.second);
      if (c.positives == 0 || c.negatives == 0) continue;
      for (const auto& [name, curve] : {std::pair{"roc", &c.roc}, std::pair{"pr", &c.pr}})
        for (const results::CurvePoint& q : *curve)
          csv << protocol << ',' << degree << ',' << name << ',' << fixed(q.threshold, 6) << ','
              << fixed(q.x, 6) << ',' << fixed(q.y, 6) << '\n';
      areas[protocol][degree] = {{"roc_auc", c.roc_auc},
                                 {"pr_auc", c.pr_auc},
                                 {"positives", c.positives},
                                 {"negatives", c.negatives}};
    }
  }
  files.add("report/curves.csv", csv.str());
  files.add("report/curves.json", areas.dump(2) + "\n");
}

/// Top-down overlays of the picked pairs: the target's clouds and the source's, moved into the
/// target's node frame by the pair's final transform.
void addOverlays(const std::string& protocol, const PairsFile& f, const Dataset& dataset,
                 OutputSet& files) {
  const results::PairPicks picks = results::pickPairs(f.reached, f.reached_truth);
  nlohmann::json list = nlohmann::json::array();
  constexpr std::size_t kMaxPoints = 20000;
  for (const auto& [role, k] : {std::pair{"correct_match", picks.correct_match},
                                std::pair{"hardest_false_positive", picks.hardest_false_positive},
                                std::pair{"near_miss", picks.near_miss}}) {
    if (k < 0) continue;
    const PairResult& p = f.reached[k];
    if (p.i < 0 || p.j < 0 || p.i >= static_cast<int>(dataset.nodes.size()) ||
        p.j >= static_cast<int>(dataset.nodes.size()))
      throw InputError("pairs.csv: pair " + std::to_string(p.i) + "," + std::to_string(p.j) +
                       " names an observation the data set does not have");
    const matcher::NodeRecord &source = dataset.nodes[p.i], &target = dataset.nodes[p.j];
    const std::string stem = std::string("report/overlay_") + role;
    std::ostringstream c2, c3;
    c2 << "cloud,x,y\n";
    c3 << "cloud,x,y,z\n";
    for (const auto& [name, node, T] :
         {std::tuple{"target", &target, Eigen::Isometry3d::Identity()},
          std::tuple{"source", &source, p.T_target_source}}) {
      const Eigen::Isometry3d T_target_node = T;
      for (const Eigen::Vector2d& q : node->map2d) {
        const Eigen::Vector3d v = T_target_node * (q - node->position).homogeneous().eval();
        c2 << name << ',' << fixed(v.x(), 3) << ',' << fixed(v.y(), 3) << '\n';
      }
      const std::size_t n = node->points3d.size(),
                        stride = std::max<std::size_t>(1, (n + kMaxPoints - 1) / kMaxPoints);
      for (std::size_t m = 0; m < n; m += stride) {
        const Eigen::Vector3d v = T_target_node * node->points3d[m];
        c3 << name << ',' << fixed(v.x(), 3) << ',' << fixed(v.y(), 3) << ',' << fixed(v.z(), 3)
           << '\n';
      }
    }
    files.add(stem + "_2d.csv", c2.str());
    files.add(stem + "_3d.csv", c3.str());
    nlohmann::json errors;
    const char* const columns[matcher::kErrorElements] = {"radius_diff_m", "mse2d_m2", "mse3d_m2",
                                                          "normal_angle_rad"};  // as in pairs.csv
    for (int e = 0; e < matcher::kErrorElements; ++e) errors[columns[e]] = p.errors(e);
    list.push_back({{"role", role},
                    {"protocol", protocol},
                    {"i", p.i},
                    {"j", p.j},
                    {"truth", f.reached_truth[k] ? 1 : 0},
                    {"stage", matcher::toString(p.stage)},
                    {"probability", p.probability},
                    {"errors", errors},
                    {"xi2d", p.xi2d},
                    {"xi3d", p.xi3d},
                    {"map2d", stem.substr(7) + "_2d.csv"},
                    {"scan3d", stem.substr(7) + "_3d.csv"}});
  }
  files.add("report/overlays.json", nlohmann::json{{"pairs", list}}.dump(2) + "\n");
}

/// Every matcher's grade of a run, from its scores file and the data set's truth.
std::vector<GradedMatcher> gradedMatchers(const std::filesystem::path& dir,
                                          const nlohmann::json& summary, const Dataset& ds) {
  std::vector<GradedMatcher> out;
  if (!summary.contains("matchers")) return out;
  const results::PairTruth truth = pairTruth(ds);
  // The run's first matcher first, then the others by name.
  std::vector<std::string> names = {summary.value("matcher", "paper")};
  for (const auto& [name, protocols] : summary["matchers"].items())
    if (name != names.front()) names.push_back(name);
  for (const std::string& name : names) {
    if (!summary["matchers"].contains(name)) continue;
    for (const auto& [protocol, entry] : summary["matchers"][name].items()) {
      const std::string where =
          (dir / "summary.json").string() + ": matchers." + name + "." + protocol;
      const std::filesystem::path file = dir / jsonString(entry, "scores_file", where);
      const results::ScoresFile f =
          results::parseScoresCsv(readFile(file), file.string(), truth.ids);
      out.push_back(
          {name, protocol, results::gradePairs(f.pairs, {"accepted"}, truth), f.has_accepted});
    }
  }
  return out;
}

}  // namespace

OutputSet matcherReport(const std::vector<GradedMatcher>& graded) {
  std::ostringstream table, curves;
  table << "matcher,protocol,positives,negatives,roc_auc,pr_auc,max_f1,recall_at_100_precision,"
           "precision_at_100_recall,recall_at_1,queries,tp,fp,fn,tn,precision,recall,"
           "transform_pairs,translation_median_m,translation_p95_m,rotation_median_deg,"
           "rotation_p95_deg\n";
  curves << "matcher,protocol,curve,threshold,x,y\n";
  for (const GradedMatcher& m : graded) {
    const results::Grade& g = m.grade;
    const results::OperatingPoint& o = g.operating_point;
    table << m.matcher << ',' << m.protocol << ',' << g.curves.positives << ','
          << g.curves.negatives << ',' << fixed(g.curves.roc_auc, 6) << ','
          << fixed(g.curves.pr_auc, 6) << ',' << fixed(g.max_f1, 6) << ','
          << fixed(g.recall_at_full_precision, 6) << ',' << fixed(g.precision_at_full_recall, 6)
          << ',' << fixed(g.recall_at_1, 6) << ',' << g.queries << ',';
    if (m.has_operating_point)
      table << o.tp << ',' << o.fp << ',' << o.fn << ',' << o.tn << ',' << fixed(o.precision, 6)
            << ',' << fixed(o.recall, 6) << ',';
    else
      table << ",,,,,,";
    if (g.transform)
      table << g.transform->pairs << ',' << fixed(g.transform->translation_median_m, 4) << ','
            << fixed(g.transform->translation_p95_m, 4) << ','
            << fixed(g.transform->rotation_median_deg, 3) << ','
            << fixed(g.transform->rotation_p95_deg, 3) << '\n';
    else
      table << "0,,,,\n";
    for (const auto& [name, curve] :
         {std::pair{"roc", &g.curves.roc}, std::pair{"pr", &g.curves.pr}})
      for (const results::CurvePoint& q : *curve)
        curves << m.matcher << ',' << m.protocol << ',' << name << ','
               << (std::isfinite(q.threshold) ? fixed(q.threshold, 6) : std::string("-inf")) << ','
               << fixed(q.x, 6) << ',' << fixed(q.y, 6) << '\n';
  }
  OutputSet files;
  files.add("report/matchers.csv", table.str());
  files.add("report/matcher_curves.csv", curves.str());
  return files;
}

OutputSet reportData(const std::filesystem::path& dir) {
  OutputSet files;
  const nlohmann::json summary = readJson(dir / "summary.json");
  if (!summary.contains(kHeldOut) && !summary.contains(kInSample))
    throw InputError((dir / "summary.json").string() +
                     ": no matching results (run `mineloop run` first)");
  files.add("report/funnel.csv", funnelCsv(summary));

  Eigen::Isometry2d T_world_odom = Eigen::Isometry2d::Identity();
  files.add("report/track.csv", trackCsv(dir / "dataset/trajectory.csv", &T_world_odom));
  const std::filesystem::path obs_path = dir / "dataset/observations.json";
  const nlohmann::json observations = readJson(obs_path);
  files.add("report/nodes.csv", nodesCsv(observations, T_world_odom, obs_path.string()));

  const Dataset dataset = loadDataset(dir / "dataset", true);
  // The paper's own figures (the funnel's curves per degree, the overlays) from its pairs.csv.
  const bool paper = summary.value("matcher", "paper") == "paper";
  std::vector<std::pair<std::string, PairsFile>> protocols;
  for (const char* protocol : {kHeldOut, kInSample})
    if (paper && summary.contains(protocol))
      protocols.emplace_back(
          protocol, readPairs(dir / jsonString(summary[protocol], "pairs_file",
                                               (dir / "summary.json").string() + ": " + protocol)));
  for (const auto& [name, f] : protocols)
    if (f.scored.size() != dataset.nodes.size() * (dataset.nodes.size() - 1))
      throw InputError(name + " pairs: " + std::to_string(f.scored.size()) + " rows for " +
                       std::to_string(dataset.nodes.size()) + " observations");
  if (paper) {
    addCurves(protocols, dataset.truth.degree, files);
    addOverlays(protocols.front().first, protocols.front().second, dataset, files);
  }
  // The side-by-side table (a run from before matchers were graded by name has none).
  const std::vector<GradedMatcher> graded = gradedMatchers(dir, summary, dataset);
  if (!graded.empty()) files.addAll(matcherReport(graded));
  return files;
}

std::filesystem::path resultsScriptDir() {
  if (const char* env = std::getenv("MINELOOP_RESULTS_DIR")) return env;
  return MINELOOP_RESULTS_DIR;
}

void runPlotScript(const std::string& script, const std::filesystem::path& dir) {
  const char* env = std::getenv("MINELOOP_PYTHON");
  const std::string python = env ? env : "/usr/bin/python3";
  const std::string path = (resultsScriptDir() / script).string();
  const std::string target = dir.string();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + python);
  if (pid == 0) {
    const char* argv[] = {python.c_str(), path.c_str(), target.c_str(), nullptr};
    execv(python.c_str(), const_cast<char* const*>(argv));
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw std::runtime_error("lost " + python);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  if (code == 2) throw InputError(script + " rejected " + target);
  if (code == 127)
    throw std::runtime_error("cannot run " + python +
                             " (install python3-matplotlib; "
                             "scripts/install-deps does)");
  if (code != 0)
    throw std::runtime_error(script + " failed on " + target + " (exit " + std::to_string(code) +
                             ")");
}

}  // namespace mineloop::app
