#include "apps/match_shards.hpp"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "apps/dataset.hpp"
#include "apps/format.hpp"
#include "apps/matching.hpp"
#include "common/error.hpp"
#include "common/rng.hpp"

namespace mineloop::app {
namespace {

std::string partName(MatchShard s, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "shards/part_%d_of_%d.%s", s.part, s.parts, ext);
  return buf;
}

/// What a part was made from: the model's bytes and the data set's observations, by hash.
nlohmann::json provenance(const std::string& dataset, const std::string& model_file,
                          const std::string& model_bytes) {
  std::filesystem::path dir = dataset;
  if (std::filesystem::exists(dir / "dataset" / "observations.json")) dir /= "dataset";
  return {{"model_fnv1a", hashName(model_bytes)},
          {"observations_fnv1a", hashName(readFile(dir / "observations.json"))},
          {"dataset", dataset},
          {"model", model_file}};
}

std::unique_ptr<matcher::Matcher> modelMatcher(const std::string& model_file,
                                               const std::string& bytes, const std::string& kind) {
  std::unique_ptr<matcher::Matcher> m =
      matcher::matcherFromModel(parseJson(bytes, model_file), model_file);
  if (!kind.empty() && kind != m->name())
    throw InputError(model_file + ": a model of \"" + m->name() + "\", not of --matcher " + kind);
  return m;
}

}  // namespace

MatchShard parseMatchShard(const std::string& text) {
  MatchShard s;
  char slash = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &s.part, &slash, &s.parts, &rest) != 3 ||
      slash != '/' || s.parts < 1 || s.part < 0 || s.part >= s.parts)
    throw InputError("--shard \"" + text + "\": expected i/N with 0 <= i < N");
  return s;
}

matcher::SourceRange shardSources(std::size_t n, MatchShard s) {
  const auto at = [&](int k) { return n * static_cast<std::size_t>(k) / s.parts; };
  return {at(s.part), at(s.part + 1)};
}

OutputSet runMatchShard(const std::string& dataset, const std::string& model_file,
                        const std::string& kind, MatchShard shard, std::string* report) {
  const std::string model_bytes = readFile(model_file);
  const std::unique_ptr<matcher::Matcher> m = modelMatcher(model_file, model_bytes, kind);
  const Dataset ds = loadDataset(dataset, false, true);
  const matcher::SourceRange sources = shardSources(ds.nodes.size(), shard);
  const auto t0 = std::chrono::steady_clock::now();
  const matcher::ScoreRun run = m->scoreSources(*nodeSource(ds), sources);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j = provenance(dataset, model_file, model_bytes);
  j["format"] = "mineloop.match_part/1";
  j["part"] = shard.part;
  j["parts"] = shard.parts;
  j["sources"] = {sources.first, sources.last};
  j["pairs"] = run.pairs.size();
  j["timing_s"] = {{"total", seconds}};
  for (const auto& [step, s] : run.timing) j["timing_s"][step] = s;
  OutputSet files;
  files.add(partName(shard, "bin"), run.pairs.encode());
  files.add(partName(shard, "json"), j.dump(1) + "\n");
  if (report)
    *report = "scored " + std::to_string(run.pairs.size()) + " ordered pairs (sources " +
              std::to_string(sources.first) + " to " + std::to_string(sources.last) +
              ") as part " + std::to_string(shard.part) + "/" + std::to_string(shard.parts) +
              " in " + fixed(seconds, 1) + " s";
  return files;
}

std::optional<OutputSet> mergeMatchShards(const std::filesystem::path& dir,
                                          const std::string& dataset,
                                          const std::string& model_file, int parts,
                                          std::string* report,
                                          const std::filesystem::path& spool) {
  for (int p = 0; p < parts; ++p)
    if (!std::filesystem::exists(dir / partName({p, parts}, "bin")) ||
        !std::filesystem::exists(dir / partName({p, parts}, "json")))
      return std::nullopt;
  const std::string model_bytes = readFile(model_file);
  const std::unique_ptr<matcher::Matcher> m = modelMatcher(model_file, model_bytes, "");
  const nlohmann::json made_from = provenance(dataset, model_file, model_bytes);
  const Dataset ds = loadDataset(dataset, false, true);
  matcher::ScoreRun all;
  double seconds = 0.0;
  for (int p = 0; p < parts; ++p) {
    const std::filesystem::path file = dir / partName({p, parts}, "json");
    const nlohmann::json j = parseJson(readFile(file), file.string());
    for (const char* key : {"model_fnv1a", "observations_fnv1a"})
      if (j.value(key, std::uint64_t{0}) != made_from[key].get<std::uint64_t>())
        throw InputError(file.string() + ": made from another " +
                         (std::string(key) == "model_fnv1a" ? "model" : "data set") + " (" +
                         j.value("model", std::string("?")) + ", " +
                         j.value("dataset", std::string("?")) + ")");
    seconds += j.at("timing_s").value("total", 0.0);
    const std::filesystem::path bin = dir / partName({p, parts}, "bin");
    try {
      all.pairs.append(matcher::PairScores::decode(readFile(bin)));
    } catch (const std::invalid_argument& e) {
      throw InputError(bin.string() + ": " + e.what());
    }
  }
  all.timing = {{"parts_total", seconds}};
  // gradeScores checks that the parts hold every ordered pair, in order.
  return matchFiles(gradeScores(*m, ds, std::move(all), seconds), ds, model_file, report, spool);
}

}  // namespace mineloop::app
