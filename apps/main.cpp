// mineloop: the command-line front end. Parses options, runs stages, writes files, and turns
// bad input into a message and exit code 2.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <functional>
#include <optional>

#include <unistd.h>

#include <chrono>

#include "apps/commands.hpp"
#include "apps/experiment.hpp"
#include "apps/export.hpp"
#include "apps/format.hpp"
#include "apps/localization.hpp"
#include "apps/matching.hpp"
#include "apps/match_shards.hpp"
#include "apps/mpi.hpp"
#include "apps/regress.hpp"
#include "apps/report.hpp"
#include "apps/scenario.hpp"
#include "apps/staging.hpp"
#include "apps/survey_files.hpp"
#include "sensors/spinning_lidar.hpp"
#include "apps/sweep.hpp"
#include "common/error.hpp"

namespace {

struct Common {
  std::string scenario;
  std::string out_dir;
  std::optional<std::string> seed;  ///< text: CLI11 would clamp an out-of-range number
  std::optional<std::uint64_t> checkedSeed() const {
    if (!seed) return std::nullopt;
    std::int64_t v = 0;
    const auto r = std::from_chars(seed->data(), seed->data() + seed->size(), v);
    if (r.ec == std::errc() && r.ptr == seed->data() + seed->size() && v >= 0)
      return static_cast<std::uint64_t>(v);
    throw mineloop::InputError("--seed " + *seed + ": expected an integer in [0, " +
                               std::to_string(INT64_MAX) + "]");
  }
  std::vector<std::string> sets;
  bool no_report = false;             ///< `run` only
  std::vector<std::string> matchers;  ///< `run` only
};

void addCommon(CLI::App* cmd, Common& c) {
  cmd->add_option("scenario", c.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", c.out_dir, "Output directory")->required();
  cmd->add_option("--seed", c.seed, "Override the scenario's seed");
  cmd->add_option("--set", c.sets, "Override a scenario key: --set key.path=value (repeatable)")
      ->allow_extra_args(false);
}

int generate(const Common& c) {
  using namespace mineloop::app;
  const Scenario scenario = loadScenarioFile(c.scenario, c.sets, c.checkedSeed());
  GenerateResult r = runGenerate(scenario);
  r.files.add("summary.json", r.summary.dump(2) + "\n");
  r.files.commit(c.out_dir);
  const auto& t = r.mine.topology;
  std::map<int, int> by_degree;
  for (const auto& j : t.junctions) by_degree[j.degree]++;
  std::cout << "generated '" << scenario.name << "' (seed " << scenario.seed
            << "): " << r.mine.plan.pillars.size() << " pillars, " << t.junctions.size()
            << " junctions (";
  bool first = true;
  for (auto [d, n] : by_degree) {
    std::cout << (first ? "" : ", ") << n << " of degree " << d;
    first = false;
  }
  std::cout << "), " << t.bends.size() << " bends, " << t.dead_ends.size() << " dead ends, "
            << t.cycles << " cycles; mesh " << r.mine.mesh.triangles.size() << " triangles\n";
  std::cout << "timing [s]: " << r.timing.dump() << "\n";
  std::cout << "wrote " << c.out_dir << "/{scenario.resolved.yaml, plan.json, mine.ply, map.png, "
            << "summary.json}\n";
  return 0;
}

int scan(const Common& c, const std::string& pose_text, const mineloop::app::LidarRequest& lidar) {
  using namespace mineloop::app;
  double x = 0, y = 0, yaw = 0;
  char extra = 0;
  if (std::sscanf(pose_text.c_str(), "%lf,%lf,%lf%c", &x, &y, &yaw, &extra) != 3) {
    throw mineloop::InputError("--pose '" + pose_text +
                               "': expected x,y,yaw (metres, metres, degrees)");
  }
  if (!(lidar.speed >= 0.0 && lidar.speed <= 10.0))
    throw mineloop::InputError("--speed " + std::to_string(lidar.speed) +
                               ": expected 0 to 10 m/s");
  if (!lidar.model.empty()) mineloop::sensors::spinningLidarPreset(lidar.model);  // known?
  const Scenario scenario = loadScenarioFile(c.scenario, c.sets, c.checkedSeed());
  const bool listed = std::any_of(scenario.sensor.mounted.begin(), scenario.sensor.mounted.end(),
                                  [](const MountedSensor& m) { return !m.isLaser(); });
  if (lidar.speed > 0.0 && lidar.model.empty() && !listed)
    throw mineloop::InputError(
        "--speed drives a spinning lidar: give --sensor, or a lidar in the scenario's sensors");
  ScanResult r = runScan(scenario, x, y, yaw, lidar);
  r.files.commit(c.out_dir);
  auto count = [](const mineloop::sensors::LaserScan& s) {
    std::size_t n = 0;
    for (const auto& ret : s.returns) n += ret.valid();
    return n;
  };
  std::cout << "scanned at (" << x << ", " << y << ", " << yaw << " deg):";
  for (std::size_t k = 0; k < r.scan2d.size(); ++k)
    std::cout << " laser " << k << " 2D " << count(r.scan2d[k]) << ", 3D " << count(r.scan3d[k])
              << " returns;";
  std::cout << "\n";
  std::string names;
  for (const std::string& n : r.files.names()) names += (names.empty() ? "" : ", ") + n;
  std::cout << "wrote " << c.out_dir << "/{" << names << "}\n";
  return 0;
}

/// Progress on a terminal (stage, percent, ETA); nothing when stderr is not a terminal.
mineloop::robot::SurveyProgress terminalProgress(const std::string& stage) {
  if (!isatty(STDERR_FILENO)) return {};
  const auto start = std::chrono::steady_clock::now();
  return [stage, start](double done) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = done > 0.0 ? elapsed * (1.0 - done) / done : 0.0;
    std::fprintf(stderr, "\r%s %3.0f%%  ETA %4.0f s ", stage.c_str(), 100.0 * done, eta);
    if (done >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

/// One line per leg of summary.json's survey.undrivable_legs (or training_undrivable_legs):
/// where the vehicle gave up and what the survey did next.
void printUndrivable(const nlohmann::json& legs) {
  for (const nlohmann::json& u : legs) {
    std::cout << "undrivable: " << (u.contains("mine") ? u["mine"].get<std::string>() + ", " : "")
              << "corridor " << u["corridor"] << " towards junction " << u["to_junction"];
    if (u["attempted"].get<bool>())
      std::cout << ", the vehicle gave up at ("
                << mineloop::fixed(u["position"][0].get<double>(), 2) << ", "
                << mineloop::fixed(u["position"][1].get<double>(), 2) << "), "
                << mineloop::fixed(u["remaining_m"].get<double>(), 1)
                << " m before the end, after " << u["recoveries"] << " recoveries";
    std::cout << "; " << u["outcome"].get<std::string>() << "\n";
  }
}

/// `survey` (survey only) and `run` (generation, then the survey, into one directory).
int survey(const Common& c, bool with_generation) {
  using namespace mineloop::app;
  const Scenario scenario = loadScenarioFile(c.scenario, c.sets, c.checkedSeed());
  SurveyRun run = runSurveyCommand(scenario, with_generation, terminalProgress("survey"));
  run.files.commit(c.out_dir);
  const SurveyStage& stage = run.stage;
  const auto& d = stage.summary["detection"];
  const auto& sv = stage.summary["survey"];
  std::cout << "surveyed '" << scenario.name << "' (seed " << scenario.seed
            << "): " << sv["observations"] << " observations, " << sv["ordered_pairs"]
            << " ordered pairs, " << sv["correct_pairs"] << " correct; degree accuracy "
            << d["degree_accuracy"] << ", node position error median "
            << d["position_error_median_m"] << " m, radius error median "
            << d["radius_error_median_m"] << " m; " << stage.survey.sim_time << " s simulated in "
            << stage.wall_time << " s (real-time factor "
            << stage.summary["sim"]["real_time_factor"] << ")\n";
  printUndrivable(sv.value("undrivable_legs", nlohmann::json::array()));
  std::cout << "wrote " << c.out_dir << "/{dataset/, survey.png, summary.json"
            << (with_generation ? ", plan.json, mine.ply, map.png" : "")
            << ", scenario.resolved.yaml}\n";
  return 0;
}

/// `report`: DIR/report/ (the figures' data), then DIR/figures/ and DIR/report.md.
int report(const std::string& dir) {
  using namespace mineloop::app;
  reportData(dir).commit(dir);
  runPlotScript("plot_report.py", dir);
  std::cout << "wrote " << dir << "/report.md (figures in " << dir << "/figures/)\n";
  return 0;
}

struct RegressOptions {
  std::string run, reference;
  bool update = false;
  mineloop::results::RegressionTolerance tolerance;
};

/// `regress`: exit 0 when the run is within the tolerances of the reference, 1 when not.
int regress(const RegressOptions& o) {
  using namespace mineloop::app;
  const nlohmann::json summary = readSummary(o.run);
  if (o.update) {
    OutputSet files;
    const std::filesystem::path ref(o.reference);
    files.add(ref.filename().string(), referenceJson(summary, o.run).dump(2) + "\n");
    files.commit(ref.has_parent_path() ? ref.parent_path() : std::filesystem::path("."));
    std::cout << "wrote " << o.reference << "\n";
    return 0;
  }
  const auto report = mineloop::results::compareRuns(
      runRecord(readSummary(o.reference), o.reference), runRecord(summary, o.run), o.tolerance);
  std::cout << report.table() << "\n"
            << (report.passed ? "regression: within the tolerances of "
                              : "regression: FAILED against ")
            << o.reference << "\n";
  return report.passed ? 0 : 1;
}

struct SweepOptions {
  std::string file, out_dir, shard;
  int jobs = 0;
  bool dry_run = false;
};

/// One rank's exit code for `work` (2: bad input, 1: an internal error), its message printed:
/// every rank then reaches the collective call that combines them.
int rankExitCode(const std::string& who, const std::function<void()>& work) {
  try {
    work();
  } catch (const mineloop::InputError& e) {
    std::cerr << "mineloop: error: " << who << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mineloop: internal error: " << who << e.what() << "\n";
    return 1;
  }
  return 0;
}

/// `match --shard i/N` or under mpirun: this process's part, then the merge by the process
/// that completes the set (rank 0 under mpirun, after every rank has written its part).
int matchShard(const mineloop::app::MpiWorld& mpi, const std::string& dataset,
               const std::string& model, const std::string& kind, const std::string& shard_text,
               const std::string& out_dir) {
  using namespace mineloop::app;
  if (mpi.size() > 1 && !shard_text.empty())
    throw mineloop::InputError("--shard and mpirun split the sources twice; use one of them");
  const MatchShard shard =
      mpi.size() > 1 ? MatchShard{mpi.rank(), mpi.size()} : parseMatchShard(shard_text);
  const std::string who =
      "[" + std::to_string(shard.part) + "/" + std::to_string(shard.parts) + "] ";
  int code = rankExitCode(who, [&] {
    std::string report;
    runMatchShard(dataset, model, kind, shard, &report).commit(out_dir);
    std::cout << who << report << std::endl;
  });
  code = mpi.maxOver(code);  // every rank has written its part here
  if (code != 0 || mpi.rank() != 0) return code;
  std::string report;
  const std::optional<OutputSet> merged =
      mergeMatchShards(out_dir, dataset, model, shard.parts, &report,
                       stagingDir(out_dir));
  if (!merged) {
    std::cout << who << "parts missing; the part that completes the set merges them\n";
    return 0;
  }
  merged->commit(out_dir);
  std::cout << report << "\nmerged " << shard.parts << " parts; wrote " << out_dir
            << "/{pairs.csv, scores.csv, summary.json, table1.md}\n";
  return 0;
}

/// `sweep`: this process's share of the items (an MPI rank's, a --shard's, or all of them),
/// then, once every item is finished, the merged sweep.csv and its figure.
int sweep(const SweepOptions& o) {
  using namespace mineloop::app;
  const MpiWorld mpi;
  const SweepSpec spec = parseSweep(readFile(o.file), o.file);
  const std::vector<SweepItem> items = sweepItems(spec);
  if (o.dry_run) {
    std::cout << "sweep '" << spec.name << "': " << items.size() << " items (" << spec.seeds
              << " seed(s) per point), every scenario valid\n";
    return 0;
  }
  if (mpi.size() > 1 && !o.shard.empty())
    throw mineloop::InputError("--shard and mpirun split the items twice; use one of them");
  const SweepSplit split = mpi.size() > 1    ? SweepSplit{mpi.rank(), mpi.size()}
                           : o.shard.empty() ? SweepSplit{}
                                             : parseShard(o.shard);
  const std::string who =
      split.parts > 1 ? "[" + std::to_string(split.part) + "/" + std::to_string(split.parts) + "] "
                      : "";
  SweepProgress progress;
  int finished = 0;
  progress.item_done = [&](const SweepItem& item, double seconds, const std::string& status) {
    std::cout << who << "item " << item.index << " (point " << item.point << ", seed "
              << item.seed_index << "): " << status << " in " << mineloop::app::fixed(seconds, 1)
              << " s [" << ++finished << "/" << progress.to_run << "]" << std::endl;
  };
  int code =
      rankExitCode(who, [&] { runSweepItems(spec, items, o.out_dir, split, o.jobs, progress); });
  code = mpi.maxOver(code);  // every rank has finished its share here
  if (code != 0) return code;
  if (mpi.rank() != 0) return 0;
  const std::vector<int> missing = mergeSweep(spec, items, o.out_dir);
  std::cout << who << "sweep '" << spec.name << "': " << items.size() << " items, "
            << progress.to_run << " run here, " << progress.already_done << " already finished\n";
  if (!missing.empty()) {
    std::cout << missing.size()
              << " item(s) not finished yet (other shards); run the sweep "
                 "again without --shard to finish and merge\n";
    return 0;
  }
  runPlotScript("plot_sweep.py", o.out_dir);
  std::cout << "wrote " << o.out_dir << "/{sweep.csv, sweep.json, sweep.png, sweep.md, "
            << "sweep_timing.csv}\n";
  return 0;
}

/// `run`: every stage on a scenario (generation, survey of the test and training mines,
/// training, matching under both protocols).
int runAll(const Common& c) {
  using namespace mineloop::app;
  const Scenario scenario = loadScenarioFile(c.scenario, c.sets, c.checkedSeed());
  RunAll run = runAllCommand(scenario, c.matchers, terminalProgress,
                             stagingDir(c.out_dir));
  run.files.commit(c.out_dir);
  const auto& s = run.summary;
  std::cout << "ran '" << scenario.name << "' (seed " << scenario.seed << "): " << s["observations"]
            << " observations, " << s["pairs"] << " ordered pairs, " << s["correct_pairs"]
            << " correct; degree accuracy " << s["detection"]["degree_accuracy"] << "\n";
  printUndrivable(s["survey"].value("undrivable_legs", nlohmann::json::array()));
  printUndrivable(s.value("training_undrivable_legs", nlohmann::json::array()));
  for (const MatcherResult& m : run.matchers) {
    for (const ProtocolRun& p : m.protocols) {
      std::cout << "  " << m.matcher << " " << p.protocol << ":";
      for (const auto& row : p.run.summary["funnel"])
        std::cout << " " << row["stage"].get<std::string>() << " " << row["incorrect"] << "/"
                  << row["correct"];
      std::cout << " (incorrect/correct remaining)";
      if (p.run.grade)
        std::cout << "; PR AUC " << fixed(p.run.grade->curves.pr_auc, 3) << ", Recall@1 "
                  << fixed(p.run.grade->recall_at_1, 3);
      std::cout << "\n";
    }
  }
  std::cout << "wrote " << c.out_dir
            << "/{summary.json, table1.md, pairs.csv, model.json, dataset/, training/, ...}\n";
  return c.no_report ? 0 : report(c.out_dir);
}

}  // namespace

int main(int argc, char** argv) {
  mineloop::app::removeStagingOnSignals();  // first: before any thread starts
  CLI::App app{
      "mineloop: synthetic room-and-pillar mines with exact loop closures, for "
      "testing topological global localization"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mineloop 0.1.0");

  Common gen, run, survey_opts;
  CLI::App* cmd_generate = app.add_subcommand(
      "generate", "Generate a mine: plan, truth topology (GVD), mesh and map picture");
  addCommon(cmd_generate, gen);
  CLI::App* cmd_run = app.add_subcommand(
      "run", "Run every stage on a scenario: generation, surveys, training, matching");
  addCommon(cmd_run, run);
  cmd_run->add_flag("--no-report", run.no_report, "Skip report.md and its figures");
  cmd_run
      ->add_option("--matchers", run.matchers,
                   "Matchers to grade side by side on the same surveys, comma separated (the "
                   "first one's files at the top level; default: the scenario's matcher.kind)")
      ->delimiter(',');
  CLI::App* cmd_survey = app.add_subcommand(
      "survey", "Drive the robot through the mine: data set of node observations, OctoMap, tracks");
  addCommon(cmd_survey, survey_opts);
  Common scan_opts;
  std::string pose;
  CLI::App* cmd_scan = app.add_subcommand(
      "scan", "Scan with every sensor of the scenario at one pose: the LMS-200s' 2D scans, 3D "
              "tilt sweeps and picture; one rotation of each spinning lidar");
  addCommon(cmd_scan, scan_opts);
  mineloop::app::LidarRequest lidar;
  cmd_scan->add_option("--sensor", lidar.model,
                       "Also a spinning lidar, 1 m above the vehicle: vlp16 or os1_64 "
                       "(lidar_MODEL.pcd: x, y, z, ring, time, range; and de-skewed)");
  cmd_scan->add_option("--speed", lidar.speed,
                       "Drive straight ahead at this speed during the lidar's rotation [m/s]");
  cmd_scan->add_option("--pose", pose, "Vehicle pose in the mine frame: x,y,yaw [m, m, deg]")
      ->required();
  std::vector<std::string> train_sets;
  std::string train_out;
  CLI::App* cmd_train = app.add_subcommand(
      "train", "Learn per-degree thresholds and classifiers from labelled data sets");
  cmd_train->add_option("datasets", train_sets, "Data set directories (DIR or DIR/dataset)")
      ->required();
  cmd_train->add_option("-o,--out", train_out, "Model file to write (model.json)")->required();
  std::vector<std::string> train_sets_overrides;
  std::string train_matcher = "paper";
  cmd_train->add_option("--matcher", train_matcher, "Matcher to train (registry name)")
      ->capture_default_str();
  cmd_train
      ->add_option("--set", train_sets_overrides,
                   "Matcher setting: --set matcher.key=value (repeatable)")
      ->allow_extra_args(false);
  std::string match_set, match_model, match_out, match_shard;
  CLI::App* cmd_match =
      app.add_subcommand("match", "Match every ordered pair of a data set with a trained model");
  cmd_match->add_option("dataset", match_set, "Data set directory (DIR or DIR/dataset)")
      ->required();
  cmd_match->add_option("--model", match_model, "Model file from `mineloop train`")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_match->add_option("-o,--out", match_out, "Output directory")->required();
  std::string match_matcher;
  cmd_match->add_option("--matcher", match_matcher,
                        "Matcher the model must be of (default: whichever the model file says)");
  cmd_match->add_option("--shard", match_shard,
                        "Score only part i/N of the sources (under OUT/shards/); the part that "
                        "completes the set merges them (mpirun -np N splits the same way)");
  SweepOptions sweep_opts;
  CLI::App* cmd_sweep = app.add_subcommand(
      "sweep", "Run a scenario over a grid of parameter values and seeds (MPI: mpirun -np N)");
  cmd_sweep->add_option("sweep", sweep_opts.file, "Sweep YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_sweep->add_option("-o,--out", sweep_opts.out_dir, "Output directory");
  cmd_sweep->add_flag("--dry-run", sweep_opts.dry_run,
                      "Check the sweep file and every item's scenario, run nothing");
  cmd_sweep->add_option("--shard", sweep_opts.shard,
                        "Run only the items i, i+N, ... of shard i/N (batch job arrays)");
  cmd_sweep->add_option("-j,--jobs", sweep_opts.jobs, "Items run at once (0: all cores)")
      ->check(CLI::Range(0, 1024));
  RegressOptions regress_opts;
  CLI::App* cmd_regress = app.add_subcommand(
      "regress", "Compare a run's funnels with a reference; exit 1 beyond the tolerances");
  cmd_regress
      ->add_option("run", regress_opts.run,
                   "Output directory of `mineloop run` (or its summary.json)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd_regress->add_option("--reference", regress_opts.reference, "Reference file")->required();
  cmd_regress->add_flag("--update", regress_opts.update,
                        "Write the reference from the run instead");
  cmd_regress
      ->add_option("--recall-drop", regress_opts.tolerance.recall_drop,
                   "Largest allowed drop of recall at any stage")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd_regress
      ->add_option("--fp-rise", regress_opts.tolerance.fp_rise,
                   "Incorrect pairs may rise by this many at any stage ...")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd_regress
      ->add_option("--fp-rise-fraction", regress_opts.tolerance.fp_rise_fraction,
                   "... or by this fraction of the reference, if larger")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  std::string report_dir;
  CLI::App* cmd_report = app.add_subcommand(
      "report", "Write DIR/report.md and its figures from the output of `mineloop run`");
  cmd_report->add_option("dir", report_dir, "Output directory of `mineloop run`")->required();
  std::vector<std::string> export_sets, export_overrides;
  std::string export_out, export_model;
  CLI::App* cmd_export = app.add_subcommand(
      "export",
      "Write every observation and labelled pair, with the matcher's values, to HDF5 "
      "(docs/export.md)");
  cmd_export
      ->add_option("datasets", export_sets, "Labelled data set directories (DIR or DIR/dataset)")
      ->required();
  cmd_export->add_option("-o,--out", export_out, "HDF5 file to write (FILE.h5)")->required();
  cmd_export
      ->add_option("--model", export_model,
                   "Model file from `mineloop train` (default: train on the exported data sets, "
                   "in sample)")
      ->check(CLI::ExistingFile);
  cmd_export
      ->add_option(
          "--set", export_overrides,
          "Matcher setting of the in-sample training: --set matcher.key=value (repeatable)")
      ->allow_extra_args(false);
  std::string grade_set, grade_scores, grade_out, grade_name = "external";
  CLI::App* cmd_grade = app.add_subcommand(
      "grade", "Grade an outside program's scores (i,j,score[,accepted][,x..yaw]) like a matcher's");
  cmd_grade->add_option("dataset", grade_set, "Labelled data set directory (DIR or DIR/dataset)")
      ->required();
  cmd_grade->add_option("--scores", grade_scores, "CSV of every ordered pair's score")
      ->required();
  cmd_grade->add_option("--name", grade_name, "The matcher's name in the summary")
      ->capture_default_str();
  cmd_grade->add_option("-o,--out", grade_out, "Output directory")->required();
  std::vector<std::string> grade_training;
  cmd_grade->add_option("--training-scores", grade_training,
                        "The same program's scores of the run's training mines (mine_K.csv "
                        "files or directories of them): calibrate them and run the mapper "
                        "(DATASET is then a run directory)");
  std::string loc_dir, loc_matcher, loc_out;
  std::vector<std::string> loc_overrides;
  CLI::App* cmd_localize = app.add_subcommand(
      "localize",
      "Run the multi-hypothesis topological mapper on a finished run with one matcher's "
      "held-out pairs, graded against the true map");
  cmd_localize->add_option("run_dir", loc_dir, "Output directory of `mineloop run`")->required();
  cmd_localize->add_option("--matcher", loc_matcher,
                           "A matcher the run graded (default: its first); none: no matcher, "
                           "odometry and the prior alone");
  cmd_localize
      ->add_option("--set", loc_overrides, "Mapper setting: --set mapper.key=value (repeatable)")
      ->allow_extra_args(false);
  cmd_localize->add_option("-o,--out", loc_out, "Output directory")->required();
  CLI::App* cmd_schema =
      app.add_subcommand("schema", "Print every scenario key with type, unit, default and range");
  bool markdown = false;
  cmd_schema->add_flag("--markdown", markdown, "As the Markdown table of scenarios/README.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*cmd_generate) return generate(gen);
    if (*cmd_run) return runAll(run);
    if (*cmd_train) {
      std::string report;
      const mineloop::app::OutputSet files =
          mineloop::app::runTrainCommand(train_sets, train_out, train_matcher,
                                         train_sets_overrides, &report);
      const std::filesystem::path out(train_out);
      files.commit(out.has_parent_path() ? out.parent_path() : std::filesystem::path("."));
      std::cout << report << "\nwrote " << train_out << "\n";
      return 0;
    }
    if (*cmd_match) {
      std::string report;
      const mineloop::app::MpiWorld mpi;
      if (mpi.size() == 1 && match_shard.empty()) {
        const mineloop::app::OutputSet files =
            mineloop::app::runMatchCommand(match_set, match_model, match_matcher, &report,
                                           mineloop::app::stagingDir(match_out));
        files.commit(match_out);
        std::cout << report << "\nwrote " << match_out << "/{pairs.csv, summary.json, table1.md}\n";
        return 0;
      }
      return matchShard(mpi, match_set, match_model, match_matcher, match_shard, match_out);
    }
    if (*cmd_report) return report(report_dir);
    if (*cmd_grade) {
      std::string report_text;
      const mineloop::app::OutputSet files =
          mineloop::app::runGradeCommand(grade_set, grade_scores, grade_name, &report_text,
                                         grade_training);
      files.commit(grade_out);
      mineloop::app::runPlotScript("plot_report.py", grade_out);
      std::cout << report_text << "\nwrote " << grade_out << "/{summary.json, scores.csv, "
                << (grade_training.empty() ? "" : "localization.csv, ") << "report.md, figures/}\n";
      return 0;
    }
    if (*cmd_localize) {
      const mineloop::app::LocalizeCommand r =
          mineloop::app::runLocalizeCommand(loc_dir, loc_matcher, loc_overrides);
      mineloop::app::OutputSet files;
      files.add("localization.csv", r.result.csv);
      files.add("mapper_input.json", mineloop::mapper::mapperInputJson(r.result.input).dump() + "\n");
      nlohmann::json summary = {{"matcher", r.matcher}, {"run", loc_dir},
                                {"localization", r.result.summary},
                                {"timing_s", {{"localization", {{r.matcher, r.result.timing}}}}}};
      files.add("summary.json", summary.dump(2) + "\n");
      files.commit(loc_out);
      const nlohmann::json& l = r.result.summary;
      std::cout << r.matcher << ": true map " << (l["truth_on_top"].get<bool>() ? "on top" : "not on top")
                << " (rank " << l["truth_rank"] << ", posterior " << l["truth_posterior"] << "), "
                << l["false_merges"] << " false and " << l["missed_merges"]
                << " missed merges, " << l["closures_settled"] << " of " << l["closures"]
                << " loop closures settled\nwrote " << loc_out
                << "/{localization.csv, mapper_input.json, summary.json}\n";
      return 0;
    }
    if (*cmd_sweep) {
      if (sweep_opts.out_dir.empty() && !sweep_opts.dry_run)
        throw mineloop::InputError("sweep: -o,--out is required");
      return sweep(sweep_opts);
    }
    if (*cmd_regress) return regress(regress_opts);
    if (*cmd_export) {
      std::string report;
      mineloop::app::runExportCommand(export_sets, export_out, export_model, export_overrides,
                                      &report);
      std::cout << report << "\nwrote " << export_out << "\n";
      return 0;
    }
    if (*cmd_survey) return survey(survey_opts, false);
    if (*cmd_scan) return scan(scan_opts, pose, lidar);
    if (*cmd_schema) {
      if (markdown) {
        std::cout << mineloop::app::schemaMarkdown();
      } else {
        for (const auto& p : mineloop::app::scenarioSchema()) {
          std::cout << p.key << " (" << p.type << (p.unit.empty() ? "" : ", " + p.unit)
                    << ") default " << p.default_value << ", allowed " << p.range << ": "
                    << p.description << "\n";
        }
      }
      return 0;
    }
  } catch (const mineloop::InputError& e) {
    std::cerr << "mineloop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mineloop: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
