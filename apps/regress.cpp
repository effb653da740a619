#include "apps/regress.hpp"

#include "apps/experiment.hpp"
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
  // The first matcher's protocols under their plain names (the keys summary.json has always
  // had), every graded matcher's as "NAME/protocol".
  const auto add = [&](const std::string& name, const nlohmann::json& block, const std::string& at) {
    const nlohmann::json& funnel = jsonField(block, "funnel", at);
    if (!funnel.is_array()) throw InputError(at + ": \"funnel\" is not a list");
    for (const nlohmann::json& row : funnel)
      r.protocols[name].push_back({jsonString(row, "stage", at),
                                   static_cast<int>(jsonNumber(row, "incorrect", at)),
                                   static_cast<int>(jsonNumber(row, "correct", at))});
  };
  for (const char* protocol : {kHeldOut, kInSample})
    if (summary.contains(protocol)) add(protocol, summary[protocol], where + ": " + protocol);
  if (summary.contains("matchers") && summary["matchers"].is_object())
    for (const auto& [name, protocols] : summary["matchers"].items())
      for (const char* protocol : {kHeldOut, kInSample})
        if (protocols.contains(protocol))
          add(name + "/" + protocol, protocols[protocol],
              where + ": matchers." + name + "." + protocol);
  if (r.protocols.empty()) throw InputError(where + ": no held_out or in_sample funnel");
  if (summary.contains("matchers") && summary["matchers"].is_object())
    for (const auto& [name, protocols] : summary["matchers"].items()) {
      if (!protocols.contains(kHeldOut) || !protocols[kHeldOut].contains("localization")) continue;
      const nlohmann::json& l = protocols[kHeldOut]["localization"];
      const std::string at = where + ": matchers." + name + ".held_out.localization";
      const nlohmann::json& top = jsonField(l, "truth_on_top", at);
      if (!top.is_boolean()) throw InputError(at + ": \"truth_on_top\" is not true/false");
      r.maps[name] = {top.get<bool>(), static_cast<int>(jsonNumber(l, "false_merges", at)),
                      static_cast<int>(jsonNumber(l, "missed_merges", at)),
                      static_cast<int>(jsonNumber(l, "closures_settled", at))};
    }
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
  const auto funnels = [](const nlohmann::json& block) {
    return nlohmann::json{{"funnel", block["funnel"]},
                          {"per_degree", block.value("per_degree", nlohmann::json())}};
  };
  for (const char* protocol : {kHeldOut, kInSample})
    if (summary.contains(protocol)) ref[protocol] = funnels(summary[protocol]);
  if (summary.contains("matchers"))
    for (const auto& [name, protocols] : summary["matchers"].items())
      for (const char* protocol : {kHeldOut, kInSample})
        if (protocols.contains(protocol))
          ref["matchers"][name][protocol] = funnels(protocols[protocol]);
  // The mapper's figures the check reads (runRecord), per matcher.
  for (const auto& [name, m] : runRecord(summary, where).maps)
    ref["matchers"][name][kHeldOut]["localization"] = {{"truth_on_top", m.truth_on_top},
                                                       {"false_merges", m.false_merges},
                                                       {"missed_merges", m.missed_merges},
                                                       {"closures_settled", m.closures_settled}};
  return ref;
}

nlohmann::json readSummary(const std::filesystem::path& dir_or_file) {
  const std::filesystem::path path =
      std::filesystem::is_directory(dir_or_file) ? dir_or_file / "summary.json" : dir_or_file;
  return parseJson(readFile(path), path.string());
}

}  // namespace mineloop::app
