#pragma once
/// Matchers by name: each registered with its doc, its declared parameters and a factory.
/// The scenario schema (`matcher.kind`, `matcher.KIND.*`) is built from this table.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "matcher/matcher.hpp"

namespace mineloop::matcher {

struct MatcherInfo {
  std::string name;
  std::string doc;
  std::vector<ParamDecl> params;
  std::function<std::unique_ptr<Matcher>(const ParamValues&)> make;
};

/// Every built-in matcher, "paper" first.
const std::vector<MatcherInfo>& matcherRegistry();

/// The entry of `name`; InputError listing the known names when there is none.
const MatcherInfo& matcherInfo(const std::string& name);

/// A matcher with its declared defaults overridden by `params` (built from its decls).
std::unique_ptr<Matcher> makeMatcher(const std::string& name, const ParamValues& params);

/// The matcher a model file was trained as ("matcher", absent: "paper"), loaded.
std::unique_ptr<Matcher> matcherFromModel(const nlohmann::json& model, const std::string& source);

}  // namespace mineloop::matcher
