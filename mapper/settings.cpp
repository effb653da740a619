#include "mapper/settings.hpp"

#include <numbers>

namespace mineloop::mapper {

const std::vector<matcher::ParamDecl>& mapperParams() {
  using T = matcher::ParamDecl::Type;
  static const std::vector<matcher::ParamDecl> decls = {
      {"max_hypotheses", T::kInt, "", 100, 1, 1e6,
       "K: hypotheses kept after each arrival (the best K)"},
      {"prune_ratio", T::kFloat, "", 1e-12, 0, 1,
       "A hypothesis whose posterior is below this times the best's is dropped (0: none)"},
      {"new_place_prior", T::kFloat, "", 0.3, 1e-6, 1 - 1e-6,
       "Prior probability that an arrival is at a place not seen before"},
      {"max_log_lr", T::kFloat, "", 13.8, 0.1, 700,
       "A matcher pair's |log likelihood ratio| is clamped to this (13.8: 1e6)"},
      {"length_sigma_min", T::kFloat, "m", 1.0, 1e-3, 1e3,
       "Odometry error of a corridor's length: max(this, length_sigma_rel x length)"},
      {"length_sigma_rel", T::kFloat, "", 0.05, 0, 1, "Relative odometry error of a length"},
      {"length_range", T::kFloat, "m", 200, 1, 1e6,
       "Corridor lengths are a priori uniform up to this (the density a new corridor gets)"},
      {"turn_sigma_deg", T::kFloat, "deg", 15, 0.01, 180,
       "Error of a corridor's odometry turn (arrival minus departure heading)"},
      {"heading_sigma_deg", T::kFloat, "deg", 10, 0, 180,
       "Odometry heading error of a place seen again right away (0: headings not used)"},
      {"heading_drift_deg", T::kFloat, "deg", 3, 0, 180,
       "Growth of that error per 100 m of odometry path since the place was last seen"},
      {"departure_distance", T::kFloat, "m", 3.0, 0.1, 100,
       "The departure heading from a stop is the direction to the odometry this far out"},
      {"loop_sigma_min", T::kFloat, "m", 1.0, 1e-3, 1e3,
       "Error of a loop's residual (the arrival's odometry position against its place's last "
       "visit): max(this, loop_sigma_rel x the path since)"},
      {"loop_sigma_rel", T::kFloat, "", kCalibratedRate, kCalibratedRate, 1,
       "Odometry drift per metre of path of that residual (0: no geometry term); -1: learnt "
       "on the training mines' surveys"},
      {"loop_range", T::kFloat, "m", 200, 1, 1e6,
       "A loop closed at a wrong place has a residual a priori uniform in a disc of this radius"},
      {"loop_outlier", T::kFloat, "", 1e-3, 0, 1,
       "Share of loop residuals beyond the noise model (a slip, a detection far off)"},
      {"corridor_error_rate", T::kFloat, "", 1e-3, 0, 0.5,
       "A map that contradicts a known corridor is kept at this factor (the corridor left by "
       "or arrived by sensed wrong; no edge recorded); 0: a contradiction rules the map out"},
      {"hidden_exit_rate", T::kFloat, "", kCalibratedRate, kCalibratedRate, 0.5,
       "P(a corridor of a place is not seen at an arrival: a curtain, a machine, a miss); "
       "-1: learnt on the training mines' surveys"},
      {"phantom_exit_rate", T::kFloat, "", kCalibratedRate, kCalibratedRate, 0.5,
       "P(an arrival sees a corridor its place does not have); -1: learnt on the training "
       "mines' surveys"},
      {"max_sensing_errors", T::kInt, "", 1, 0, 1,
       "Hidden or phantom exits one arrival may have (0: a degree mismatch never merges)"},
  };
  return decls;
}

MapperSettings mapperSettings(const matcher::ParamValues& v) {
  const double deg = std::numbers::pi / 180.0;
  MapperSettings s;
  s.max_hypotheses = v.getInt("max_hypotheses");
  s.prune_ratio = v.get("prune_ratio");
  s.new_place_prior = v.get("new_place_prior");
  s.max_log_lr = v.get("max_log_lr");
  s.length_sigma_min = v.get("length_sigma_min");
  s.length_sigma_rel = v.get("length_sigma_rel");
  s.length_range = v.get("length_range");
  s.turn_sigma = v.get("turn_sigma_deg") * deg;
  s.heading_sigma = v.get("heading_sigma_deg") * deg;
  s.heading_drift = v.get("heading_drift_deg") * deg;
  s.departure_distance = v.get("departure_distance");
  s.loop_sigma_min = v.get("loop_sigma_min");
  s.loop_sigma_rel = v.get("loop_sigma_rel");
  s.loop_range = v.get("loop_range");
  s.loop_outlier = v.get("loop_outlier");
  s.corridor_error_rate = v.get("corridor_error_rate");
  s.sensing.hidden_exit_rate = v.get("hidden_exit_rate");
  s.sensing.phantom_exit_rate = v.get("phantom_exit_rate");
  s.sensing.max_errors = v.getInt("max_sensing_errors");
  return s;
}

MapperSettings defaultMapperSettings() {
  return mapperSettings(matcher::ParamValues(mapperParams()));
}

}  // namespace mineloop::mapper
