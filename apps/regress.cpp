#include "apps/regress.hpp"

#include "apps/format.hpp"
#include "apps/output.hpp"
#include "common/error.hpp"

namespace mineloop::app {

results::RunRecord runRecord(const nlohmann::json& summary, const std::string& where) {
  results::RunRecord r;
  r.observations = static_cast<int>(jsonNumber(summary, "observations", where));
  r.correct_pairs = static_cast<int>(jsonNumber(summary, "correct_pairs", where));
  r.degree_accuracy =
      jsonNumber(jsonField(summary, "detection", where), "degree_accuracy", where + ": detection");
  for (const char* protocol : {"held_out", "in_sample"}) {
    if (!summary.contains(protocol)) continue;
    const std::string at = where + ": " + protocol;
    const nlohmann::json& funnel = jsonField(summary[protocol], "funnel", at);
    if (!funnel.is_array()) throw InputError(at + ": \"funnel\" is not a list");
    for (const nlohmann::json& row : funnel)
      r.protocols[protocol].push_back({jsonString(row, "stage", at),
                                       static_cast<int>(jsonNumber(row, "incorrect", at)),
                                       static_cast<int>(jsonNumber(row, "correct", at))});
  }
  if (r.protocols.empty()) throw InputError(where + ": no held_out or in_sample funnel");
  return r;
}

nlohmann::json referenceJson(const nlohmann::json& summary, const std::string& where) {
  runRecord(summary, where);  // validates
  nlohmann::json ref;
  ref["format"] = "mineloop.reference/1";
  ref["name"] = summary.value("name", "");
  ref["seed"] = summary.value("seed", 0);
  for (const char* key : {"observations", "pairs", "correct_pairs", "detection"})
    if (summary.contains(key)) ref[key] = summary[key];
  for (const char* protocol : {"held_out", "in_sample"})
    if (summary.contains(protocol))
      ref[protocol] = {{"funnel", summary[protocol]["funnel"]},
                       {"per_degree", summary[protocol].value("per_degree", nlohmann::json())}};
  return ref;
}

nlohmann::json readSummary(const std::filesystem::path& dir_or_file) {
  const std::filesystem::path path =
      std::filesystem::is_directory(dir_or_file) ? dir_or_file / "summary.json" : dir_or_file;
  return parseJson(readFile(path), path.string());
}

}  // namespace mineloop::app
