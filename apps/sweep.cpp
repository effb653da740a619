#include "apps/sweep.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/format.hpp"
#include "apps/experiment.hpp"
#include "apps/output.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"
#include "common/stopwatch.hpp"

namespace mineloop::app {
namespace {

const char* const kProtocols[] = {kHeldOut, kInSample};
const char* const kStages[] = {"original", "degree", "radius", "mse2d", "classifier"};

std::string itemName(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "items/item_%04d.json", index);
  return buf;
}

/// The mapper's figures of summary.json's "localization" that sweep.csv carries, each as
/// column localization_NAME.
constexpr const char* kLocalizationColumns[] = {"truth_on_top",  "truth_posterior",
                                               "false_merges",  "missed_merges",
                                               "closures",      "closures_settled"};

std::vector<std::string> header(const SweepSpec& spec) {
  std::vector<std::string> h{"item", "point", "seed_index", "seed"};
  for (const SweepParameter& p : spec.parameters) h.push_back(p.key);
  for (const char* c : {"status", "observations", "pairs", "correct_pairs", "degree_accuracy",
                        "position_error_median_m", "radius_error_median_m"})
    h.emplace_back(c);
  for (const char* p : kProtocols)
    for (const char* s : kStages) {
      h.push_back(std::string(p) + "_" + s + "_correct");
      h.push_back(std::string(p) + "_" + s + "_incorrect");
    }
  for (const char* p : kProtocols) {
    h.push_back(std::string(p) + "_recall");
    h.push_back(std::string(p) + "_false_positives");
  }
  for (const char* c : kLocalizationColumns) h.push_back(std::string("localization_") + c);
  return h;
}

/// The sweep.csv row of a finished item; `summary` is null when the pipeline failed (every
/// result cell is then empty).
std::vector<std::string> row(const SweepItem& item, const nlohmann::json& summary,
                             const std::string& status) {
  std::vector<std::string> r{std::to_string(item.index), std::to_string(item.point),
                             std::to_string(item.seed_index), std::to_string(item.seed)};
  r.insert(r.end(), item.values.begin(), item.values.end());
  r.push_back(status);
  constexpr std::size_t kResultColumns =  // after status, as in header()
      6 + 2 * 5 * 2 + 2 * 2 + std::size(kLocalizationColumns);
  if (!summary.is_object()) {
    r.resize(r.size() + kResultColumns);
    return r;
  }
  const auto count = [](const nlohmann::json& j, const char* key) {
    return std::to_string(j.at(key).get<int>());
  };
  const nlohmann::json& det = summary.at("detection");
  r.push_back(count(summary, "observations"));
  r.push_back(count(summary, "pairs"));
  r.push_back(count(summary, "correct_pairs"));
  for (const char* key : {"degree_accuracy", "position_error_median_m", "radius_error_median_m"})
    r.push_back(det.contains(key) && det[key].is_number() ? fixed(det[key].get<double>(), 4)
                                                          : std::string());
  const int correct_pairs = summary.at("correct_pairs").get<int>();
  std::vector<std::string> after_classifier;  // recall and false positives per protocol
  for (const char* p : kProtocols) {
    if (!summary.contains(p)) {
      r.resize(r.size() + 2 * 5);
      after_classifier.resize(after_classifier.size() + 2);
      continue;
    }
    // Table 1's rows by name (a retrieval row, when the stage was on, is not a column).
    const nlohmann::json& funnel = summary[p].at("funnel");
    const auto stage = [&](const char* name) -> const nlohmann::json& {
      for (const nlohmann::json& f : funnel)
        if (f.at("stage") == name) return f;
      throw std::logic_error(std::string("summary.json: no funnel row ") + name);
    };
    for (const char* s : kStages) {
      r.push_back(count(stage(s), "correct"));
      r.push_back(count(stage(s), "incorrect"));
    }
    const nlohmann::json& last = stage("classifier");
    after_classifier.push_back(correct_pairs == 0
                                   ? std::string()
                                   : fixed(last.at("correct").get<double>() / correct_pairs, 4));
    after_classifier.push_back(count(last, "incorrect"));
  }
  r.insert(r.end(), after_classifier.begin(), after_classifier.end());
  // The mapper fed by the run's matcher, held out (empty when the run had none).
  const nlohmann::json loc = summary.value("localization", nlohmann::json::object());
  for (const char* c : kLocalizationColumns) {
    if (!loc.contains(c)) {
      r.emplace_back();
    } else if (loc[c].is_boolean()) {
      r.push_back(loc[c].get<bool>() ? "1" : "0");
    } else if (loc[c].is_number_integer()) {
      r.push_back(std::to_string(loc[c].get<long long>()));
    } else {
      r.push_back(fixed(loc[c].get<double>(), 6));
    }
  }
  return r;
}

std::string joinCsv(const std::vector<std::string>& fields) {
  std::string s;
  for (std::size_t k = 0; k < fields.size(); ++k) s += (k ? "," : "") + fields[k];
  return s + "\n";
}

/// The finished item's file, checked against what this sweep would run; null when absent.
nlohmann::json readItem(const SweepItem& item, const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / itemName(item.index);
  if (!std::filesystem::exists(path)) return nullptr;
  const nlohmann::json j = parseJson(readFile(path), path.string());
  if (!j.is_object() || j.value("format", "") != "mineloop.sweep_item/1" ||
      !j.contains("scenario") || !j.contains("row") || !j["row"].is_array())
    throw InputError(path.string() + ": not a sweep item file");
  if (j["scenario"] != resolvedYaml(item.scenario))
    throw InputError(path.string() +
                     ": finished by a different sweep (its scenario differs); use a new output "
                     "directory or remove the old items");
  return j;
}

}  // namespace

SweepSpec parseSweep(const std::string& yaml_text, const std::filesystem::path& source) {
  const std::string where = source.string();
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": malformed YAML (" + e.what() + ")");
  }
  if (!root.IsMap()) throw InputError(where + ": not a mapping");
  SweepSpec spec;
  const std::set<std::string> known{"name", "base", "seed", "seeds", "set", "parameters", "zip"};
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key))
      throw InputError(where + ": unknown key \"" + key +
                       "\" (known: name, base, seed, seeds, set, parameters, zip)");
  }
  const auto scalar = [&](const char* key) -> std::string {
    const YAML::Node n = root[key];
    if (!n) throw InputError(where + ": missing \"" + key + "\"");
    if (!n.IsScalar()) throw InputError(where + ": \"" + key + "\" is not a scalar");
    return n.Scalar();
  };
  const auto integer = [&](const char* key, long long lo) {
    const std::string text = scalar(key);
    try {
      std::size_t used = 0;
      const long long v = std::stoll(text, &used);
      if (used == text.size() && v >= lo) return v;
    } catch (const std::exception&) {
    }
    throw InputError(where + ": \"" + key + "\" must be an integer >= " + std::to_string(lo) +
                     ", not \"" + text + "\"");
  };
  spec.name = scalar("name");
  spec.base = scalar("base");
  if (spec.base.is_relative()) spec.base = source.parent_path() / spec.base;
  spec.seed = root["seed"] ? static_cast<std::uint64_t>(integer("seed", 0)) : 1;
  spec.seeds = root["seeds"] ? static_cast<int>(integer("seeds", 1)) : 1;
  if (spec.seeds > 1000) throw InputError(where + ": \"seeds\" above 1000");
  if (root["zip"]) {
    const std::string z = scalar("zip");
    if (z != "true" && z != "false") throw InputError(where + ": \"zip\" must be true or false");
    spec.zip = z == "true";
  }
  if (const YAML::Node sets = root["set"]) {
    if (!sets.IsMap()) throw InputError(where + ": \"set\" is not a mapping of key: value");
    for (const auto& kv : sets) {
      if (!kv.second.IsScalar())
        throw InputError(where + ": set." + kv.first.as<std::string>() + " is not a scalar");
      spec.sets.push_back(kv.first.as<std::string>() + "=" + kv.second.Scalar());
    }
  }
  const YAML::Node params = root["parameters"];
  if (!params || !params.IsSequence() || params.size() == 0)
    throw InputError(where + ": \"parameters\" must be a non-empty list of {key, values}");
  for (std::size_t k = 0; k < params.size(); ++k) {
    const YAML::Node p = params[k];
    const std::string at = where + ": parameters[" + std::to_string(k) + "]";
    if (!p.IsMap()) throw InputError(at + " is not a mapping");
    for (const auto& kv : p) {
      const std::string key = kv.first.as<std::string>();
      if (key != "key" && key != "values")
        throw InputError(at + ": unknown key \"" + key + "\" (known: key, values)");
    }
    if (!p["key"] || !p["key"].IsScalar()) throw InputError(at + ": missing \"key\"");
    SweepParameter sp;
    sp.key = p["key"].Scalar();
    const YAML::Node values = p["values"];
    if (!values || !values.IsSequence() || values.size() == 0)
      throw InputError(at + ": \"values\" must be a non-empty list");
    for (const auto& v : values) {
      if (!v.IsScalar()) throw InputError(at + ": a value of " + sp.key + " is not a scalar");
      sp.values.push_back(v.Scalar());
    }
    for (const SweepParameter& other : spec.parameters)
      if (other.key == sp.key) throw InputError(at + ": " + sp.key + " is swept twice");
    if (spec.zip && !spec.parameters.empty() &&
        sp.values.size() != spec.parameters.front().values.size())
      throw InputError(at + ": with zip, every parameter needs as many values as the first (" +
                       std::to_string(spec.parameters.front().values.size()) + ")");
    spec.parameters.push_back(std::move(sp));
  }
  return spec;
}

std::vector<SweepItem> sweepItems(const SweepSpec& spec) {
  const std::string base_text = readFile(spec.base);
  int points = 1;
  for (const SweepParameter& p : spec.parameters) {
    if (points > 100000 / static_cast<int>(p.values.size()))
      throw InputError(spec.name + ": more than 100000 points");
    points *= static_cast<int>(p.values.size());
  }
  if (spec.zip) points = static_cast<int>(spec.parameters.front().values.size());
  Rng seeds_stream(spec.seed, "sweep.seed");
  std::vector<std::uint64_t> seeds;
  for (int s = 0; s < spec.seeds; ++s) seeds.push_back(seeds_stream.fork(s).next() >> 1);
  std::vector<SweepItem> items;
  for (int point = 0; point < points; ++point) {
    std::vector<std::string> values(spec.parameters.size());
    int rest = point;
    for (int p = static_cast<int>(spec.parameters.size()) - 1; p >= 0; --p) {
      const auto& v = spec.parameters[p].values;
      values[p] = spec.zip ? v[point] : v[rest % v.size()];
      rest /= static_cast<int>(v.size());
    }
    std::vector<std::string> overrides = spec.sets;
    for (std::size_t p = 0; p < values.size(); ++p)
      overrides.push_back(spec.parameters[p].key + "=" + values[p]);
    for (int s = 0; s < spec.seeds; ++s) {
      SweepItem item;
      item.index = point * spec.seeds + s;
      item.point = point;
      item.seed_index = s;
      item.seed = seeds[s];
      item.values = values;
      item.scenario = parseScenario(base_text, spec.base.string(), overrides, item.seed);
      items.push_back(std::move(item));
    }
  }
  return items;
}

SweepSplit parseShard(const std::string& text) {
  SweepSplit s;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.part, &s.parts, &extra) != 2 || s.parts < 1 ||
      s.part < 0 || s.part >= s.parts)
    throw InputError("--shard \"" + text + "\": expected i/N with 0 <= i < N");
  return s;
}

void runSweepItems(const SweepSpec& spec, const std::vector<SweepItem>& items,
                   const std::filesystem::path& dir, SweepSplit split, int jobs,
                   SweepProgress& progress) {
  std::vector<const SweepItem*> todo;
  for (const SweepItem& item : items) {
    if (item.index % split.parts != split.part) continue;
    if (readItem(item, dir).is_null())
      todo.push_back(&item);
    else
      ++progress.already_done;
  }
  progress.to_run = static_cast<int>(todo.size());
  std::mutex report;
  // `jobs` bounds the items in flight, not the threads each one uses: an item's own parallel
  // stages (the sensor model, the matcher) run in an arena of every core.
  tbb::task_arena arena(jobs > 0 ? jobs : tbb::task_arena::automatic);
  tbb::task_arena every_core;
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, todo.size(), std::size_t{1}, [&](std::size_t k) {
      const SweepItem& item = *todo[k];
      const auto t0 = std::chrono::steady_clock::now();
      nlohmann::json summary;
      std::string status = "ok";
      try {
        // The item's scans are staged on disk beside its file, not in memory, and go with it.
        const std::filesystem::path file = dir / itemName(item.index);
        const std::filesystem::path spool =
            file.parent_path() / ("." + file.filename().string() + ".staging");
        every_core.execute([&] {
          summary = runAllCommand(
                        item.scenario, {},
                        [](const std::string&) { return robot::SurveyProgress{}; }, spool)
                        .summary;
        });
      } catch (const std::exception& e) {
        // A pipeline that breaks is a result of the sweep; the message is deterministic.
        status = std::string("failed: ") + e.what();
        for (char& c : status)
          if (c == ',' || c == '\n') c = ';';
      }
      const double seconds = secondsSince(t0);
      nlohmann::json j;
      j["format"] = "mineloop.sweep_item/1";
      j["sweep"] = spec.name;
      j["item"] = item.index;
      j["scenario"] = resolvedYaml(item.scenario);
      j["row"] = row(item, summary, status);
      j["timing_s"] = summary.is_object() && summary.contains("timing_s")
                          ? summary["timing_s"]
                          : nlohmann::json::object();
      j["wall_s"] = seconds;
      if (summary.is_object()) {
        // What a scaling figure needs beyond the row: the mine's size and the whole funnels
        // (with the retrieval stage, which sweep.csv has no column for).
        j["junctions"] = summary.at("generation").at("truth").at("junctions");
        j["observations"] = summary.at("observations");
        if (summary.contains("localization")) j["localization"] = summary["localization"];
        for (const char* p : kProtocols)
          if (summary.contains(p)) j["funnels"][p] = summary[p].at("funnel");
      }
      OutputSet out;
      out.add(itemName(item.index), j.dump(1) + "\n");
      out.commit(dir);
      if (progress.item_done) {
        std::lock_guard<std::mutex> lock(report);
        progress.item_done(item, seconds, status);
      }
    });
  });
}

std::vector<int> mergeSweep(const SweepSpec& spec, const std::vector<SweepItem>& items,
                            const std::filesystem::path& dir) {
  const std::vector<std::string> columns = header(spec);
  std::string csv = joinCsv(columns);
  std::string timing = "item,wall_s\n";
  std::vector<int> missing;
  for (const SweepItem& item : items) {
    const nlohmann::json j = readItem(item, dir);
    if (j.is_null()) {
      missing.push_back(item.index);
      continue;
    }
    const auto cells = j["row"].get<std::vector<std::string>>();
    if (cells.size() != columns.size())
      throw InputError((dir / itemName(item.index)).string() + ": a row of " +
                       std::to_string(cells.size()) + " cells, not " +
                       std::to_string(columns.size()));
    csv += joinCsv(cells);
    timing += std::to_string(item.index) + "," + fixed(j.value("wall_s", 0.0), 2) + "\n";
  }
  nlohmann::json params = nlohmann::json::array();
  for (const SweepParameter& p : spec.parameters)
    params.push_back({{"key", p.key}, {"values", p.values}});
  nlohmann::json doc = {{"format", "mineloop.sweep/1"},
                              {"name", spec.name},
                              {"base", spec.base.filename().string()},
                              {"seed", spec.seed},
                              {"seeds", spec.seeds},
                              {"set", spec.sets},
                              {"parameters", params},
                              {"items", items.size()}};
  if (spec.zip) doc["zip"] = true;  // absent otherwise: the files of grid sweeps are unchanged
  OutputSet out;
  out.add("sweep.csv", csv);
  out.add("sweep.json", doc.dump(2) + "\n");
  out.add("sweep_timing.csv", timing);
  if (missing.empty()) out.commit(dir);
  return missing;
}

}  // namespace mineloop::app
