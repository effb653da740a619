#include "mapper/input_json.hpp"

#include <cmath>
#include <limits>

#include "common/json_fields.hpp"

namespace mineloop::mapper {
namespace {

nlohmann::json numberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

double numberOrNan(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = jsonField(j, key, where);
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : jsonNumber(j, key, where);
}

}  // namespace

nlohmann::json mapperInputJson(const MapperInput& in) {
  nlohmann::json arrivals = nlohmann::json::array();
  for (const Arrival& a : in.arrivals)
    arrivals.push_back({{"id", a.id},
                        {"degree", a.degree},
                        {"headings_rad", a.headings},
                        {"entry", a.entry},
                        {"previous_exit", a.previous_exit},
                        {"length_m", numberOrNull(a.length)},
                        {"turn_rad", numberOrNull(a.turn)},
                        {"odometer_m", a.odometer},
                        {"position_m", {numberOrNull(a.position.x()), numberOrNull(a.position.y())}}});
  nlohmann::json evidence = nlohmann::json::array();
  for (const auto& [i, j, lr] : in.evidence.entries()) evidence.push_back({i, j, lr});
  return {{"format", "mineloop.mapper_input/1"},
          {"max_log_lr", in.evidence.maxLogLr()},
          {"arrivals", arrivals},
          {"evidence", evidence},
          {"truth", {{"junction", in.junction}}}};
}

MapperInput mapperInputFromJson(const nlohmann::json& j, const std::string& source) {
  if (jsonString(j, "format", source) != "mineloop.mapper_input/1")
    throw InputError(source + ": format is not mineloop.mapper_input/1");
  MapperInput in;
  in.evidence.setMaxLogLr(jsonNumber(j, "max_log_lr", source));
  const nlohmann::json& arrivals = jsonField(j, "arrivals", source);
  if (!arrivals.is_array()) throw InputError(source + ": \"arrivals\" is not a list");
  for (std::size_t k = 0; k < arrivals.size(); ++k) {
    const std::string where = source + ": arrivals[" + std::to_string(k) + "]";
    const nlohmann::json& a = arrivals[k];
    Arrival r;
    r.id = static_cast<int>(jsonNumber(a, "id", where));
    r.degree = static_cast<int>(jsonNumber(a, "degree", where));
    const nlohmann::json& h = jsonField(a, "headings_rad", where);
    if (!h.is_array() || static_cast<int>(h.size()) != r.degree)
      throw InputError(where + ": \"headings_rad\" is not a list of degree numbers");
    for (const nlohmann::json& v : h) {
      if (!v.is_number()) throw InputError(where + ": \"headings_rad\" has a non-number");
      r.headings.push_back(v.get<double>());
    }
    r.entry = static_cast<int>(jsonNumber(a, "entry", where));
    r.previous_exit = static_cast<int>(jsonNumber(a, "previous_exit", where));
    if (r.entry >= r.degree || (k > 0 && r.previous_exit >= in.arrivals.back().degree))
      throw InputError(where + ": a corridor index beyond the degree");
    r.length = numberOrNan(a, "length_m", where);
    r.turn = numberOrNan(a, "turn_rad", where);
    r.odometer = jsonNumber(a, "odometer_m", where);
    if (a.contains("position_m")) {  // absent in inputs written before the geometry term
      const nlohmann::json& xy = a["position_m"];
      if (!xy.is_array() || xy.size() != 2)
        throw InputError(where + ": \"position_m\" is not a list of two numbers or nulls");
      for (int c = 0; c < 2; ++c)
        if (xy[c].is_number()) r.position[c] = xy[c].get<double>();
        else if (!xy[c].is_null()) throw InputError(where + ": \"position_m\" has a non-number");
    }
    in.arrivals.push_back(std::move(r));
  }
  const nlohmann::json& evidence = jsonField(j, "evidence", source);
  if (!evidence.is_array()) throw InputError(source + ": \"evidence\" is not a list");
  for (const nlohmann::json& e : evidence) {
    if (!e.is_array() || e.size() != 3 || !e[0].is_number_integer() || !e[1].is_number_integer() ||
        !e[2].is_number())
      throw InputError(source + ": an \"evidence\" entry is not [i, j, log_lr]");
    in.evidence.set(e[0].get<int>(), e[1].get<int>(), e[2].get<double>());
  }
  const nlohmann::json& truth =
      jsonField(jsonField(j, "truth", source), "junction", source + ": truth");
  for (const nlohmann::json& v : truth) in.junction.push_back(v.get<int>());
  return in;
}

}  // namespace mineloop::mapper
