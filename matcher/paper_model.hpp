#pragma once
/// The paper matcher's settings and its model.json: settings, per-degree thresholds (T_r^d,
/// T_e^d), Phi and logistic weights, the learnt acceptance thresholds and what training saw.
#include <nlohmann/json.hpp>
#include <string>

#include "matcher/params.hpp"
#include "matcher/retrieval.hpp"
#include "matcher/training.hpp"

namespace mineloop::matcher {

struct PaperConfig {
  PrepareSettings prepare;
  MatchSettings match;
  TrainingSettings training;
  RetrievalSettings retrieval;  ///< k = 0: no retrieval stage
};

/// The paper's declared parameters (scenario keys matcher.NAME), in schema order; the
/// retrieval stage's (retrievalParams()) last.
const std::vector<ParamDecl>& paperParams();

/// The settings that declared values imply.
PaperConfig paperConfig(const ParamValues& values);

/// model.json without its "training" provenance (the caller adds it). With retrieval on, the
/// settings hold "retrieval"; without it, the file is what it was before the stage existed.
nlohmann::json paperModelJson(const TrainingResult& result, const PaperConfig& config);

struct PaperModel {
  MatcherModel model;
  PaperConfig config;
};
/// Reads what paperModelJson writes; InputError names `source` and what is wrong.
PaperModel paperModelFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace mineloop::matcher
