#pragma once
/// The mapper's whole input as one JSON document (mapper_input.json, format
/// mineloop.mapper_input/1): the arrivals, the matcher's evidence and, apart under "truth",
/// the true junction of each arrival (grading only). `mineloop localize` writes it, so that
/// another mapper can run on exactly what this one saw; the benchmark reads it.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mapper/arrival.hpp"
#include "mapper/evidence.hpp"

namespace mineloop::mapper {

struct MapperInput {
  std::vector<Arrival> arrivals;
  PairEvidence evidence;
  std::vector<int> junction;  ///< truth, per arrival (-1 unknown)
};

nlohmann::json mapperInputJson(const MapperInput& input);
/// InputError naming `source` and the field.
MapperInput mapperInputFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace mineloop::mapper
