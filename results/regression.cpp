#include "results/regression.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mineloop::results {
namespace {

std::string num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

template <typename Add>
void compareMaps(const RunRecord& reference, const RunRecord& current,
                 const RegressionTolerance& tol, const Add& add) {
  for (const auto& [name, ref] : reference.maps) {
    const auto it = current.maps.find(name);
    if (it == current.maps.end()) {
      add({name + " localization", "present", "missing", "present", false});
      continue;
    }
    const MapRecord& cur = it->second;
    const auto yes = [](bool b) { return std::string(b ? "yes" : "no"); };
    add({name + " localization: true map on top", yes(ref.truth_on_top), yes(cur.truth_on_top),
         ref.truth_on_top ? "yes" : "any", !ref.truth_on_top || cur.truth_on_top});
    const auto most = [&](const char* what, int r, int c) {
      add({name + " localization: " + what, std::to_string(r), std::to_string(c),
           "<= " + std::to_string(r + tol.merge_rise), c <= r + tol.merge_rise});
    };
    most("false merges", ref.false_merges, cur.false_merges);
    most("missed merges", ref.missed_merges, cur.missed_merges);
    add({name + " localization: closures settled", std::to_string(ref.closures_settled),
         std::to_string(cur.closures_settled),
         ">= " + std::to_string(ref.closures_settled - tol.settled_drop),
         cur.closures_settled >= ref.closures_settled - tol.settled_drop});
  }
}

}  // namespace

std::string RegressionReport::table() const {
  std::string t = "| check | reference | current | allowed | |\n|---|---:|---:|---|---|\n";
  for (const RegressionLine& l : lines)
    t += "| " + l.what + " | " + l.reference + " | " + l.current + " | " + l.allowed + " | " +
         (l.ok ? "ok" : "**FAIL**") + " |\n";
  return t;
}

RegressionReport compareRuns(const RunRecord& reference, const RunRecord& current,
                             const RegressionTolerance& tol) {
  RegressionReport r;
  const auto add = [&](RegressionLine line) {
    r.passed = r.passed && line.ok;
    r.lines.push_back(std::move(line));
  };
  add({"observations", std::to_string(reference.observations), std::to_string(current.observations),
       "equal", reference.observations == current.observations});
  add({"correct pairs", std::to_string(reference.correct_pairs),
       std::to_string(current.correct_pairs), "equal",
       reference.correct_pairs == current.correct_pairs});
  add({"degree accuracy", num(reference.degree_accuracy, 4), num(current.degree_accuracy, 4),
       ">= " + num(reference.degree_accuracy - tol.degree_accuracy_drop, 4),
       current.degree_accuracy >= reference.degree_accuracy - tol.degree_accuracy_drop - 1e-12});
  for (const auto& [protocol, ref_rows] : reference.protocols) {
    const auto it = current.protocols.find(protocol);
    if (it == current.protocols.end()) {
      add({protocol, "present", "missing", "present", false});
      continue;
    }
    for (const FunnelRow& ref : ref_rows) {
      const auto cur = std::find_if(it->second.begin(), it->second.end(),
                                    [&](const FunnelRow& c) { return c.stage == ref.stage; });
      if (cur == it->second.end()) {
        add({protocol + " " + ref.stage, "present", "missing", "present", false});
        continue;
      }
      // Recall is judged against each run's own correct pairs.
      const double ref_recall = reference.correct_pairs > 0
                                    ? static_cast<double>(ref.correct) / reference.correct_pairs
                                    : 1.0;
      const double cur_recall = current.correct_pairs > 0
                                    ? static_cast<double>(cur->correct) / current.correct_pairs
                                    : 1.0;
      add({protocol + " " + ref.stage + " correct",
           std::to_string(ref.correct) + " (" + num(ref_recall, 3) + ")",
           std::to_string(cur->correct) + " (" + num(cur_recall, 3) + ")",
           "recall >= " + num(ref_recall - tol.recall_drop, 3),
           cur_recall >= ref_recall - tol.recall_drop - 1e-12});
      const int rise =
          std::max(tol.fp_rise, static_cast<int>(std::ceil(tol.fp_rise_fraction * ref.incorrect)));
      add({protocol + " " + ref.stage + " incorrect", std::to_string(ref.incorrect),
           std::to_string(cur->incorrect), "<= " + std::to_string(ref.incorrect + rise),
           cur->incorrect <= ref.incorrect + rise});
    }
  }
  compareMaps(reference, current, tol, add);
  return r;
}

}  // namespace mineloop::results
