#include "matcher/registry.hpp"

#include <algorithm>

#include "common/error.hpp"
#include "matcher/paper_matcher.hpp"
#include "matcher/radius_only.hpp"

namespace mineloop::matcher {

// Each matcher's file defines its entry (name, doc, declared parameters, factory).
MatcherInfo scanContextInfo();
MatcherInfo gicpInfo();
MatcherInfo fpfhRansacInfo();

ScoreRun Matcher::scoreSources(const NodeSource& nodes, SourceRange sources) const {
  ScoreRun all = scoreAll(nodes);
  const std::size_t n = nodes.size(), per = n > 0 ? n - 1 : 0;
  const std::size_t first = std::min(sources.first, n), last = std::min(sources.last, n);
  ScoreRun part;
  part.timing = std::move(all.timing);
  if (last <= first) return part;
  part.pairs.reserve((last - first) * per);
  for (std::size_t k = first * per; k < last * per; ++k) part.pairs.push_back(all.pairs[k]);
  return part;
}

std::string stageName(const std::vector<std::string>& stages, int stage) {
  return stage >= 0 && stage < static_cast<int>(stages.size()) ? stages[stage] : "accepted";
}

const std::vector<MatcherInfo>& matcherRegistry() {
  static const std::vector<MatcherInfo> table = {paperInfo(), scanContextInfo(), gicpInfo(),
                                                 fpfhRansacInfo(), radiusOnlyInfo()};
  return table;
}

const MatcherInfo& matcherInfo(const std::string& name) {
  std::string known;
  for (const MatcherInfo& m : matcherRegistry()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InputError("unknown matcher \"" + name + "\" (known: " + known + ")");
}

std::unique_ptr<Matcher> makeMatcher(const std::string& name, const ParamValues& params) {
  return matcherInfo(name).make(params);
}

std::unique_ptr<Matcher> matcherFromModel(const nlohmann::json& model, const std::string& source) {
  if (!model.is_object()) throw InputError(source + ": not a mineloop model");
  const nlohmann::json name = model.value("matcher", nlohmann::json("paper"));
  if (!name.is_string()) throw InputError(source + ": \"matcher\" is not a string");
  const MatcherInfo& info = matcherInfo(name.get<std::string>());
  std::unique_ptr<Matcher> m = info.make(ParamValues(info.params));
  m->loadModel(model, source);
  return m;
}

}  // namespace mineloop::matcher
