#pragma once
/// The mapper's declared parameters (scenario keys mapper.NAME), next to its code, and the
/// settings they imply.
#include <vector>

#include "mapper/sensing.hpp"
#include "matcher/params.hpp"

namespace mineloop::mapper {

/// What the declarations imply (mapperSettings); the defaults live in mapperParams() only.
struct MapperSettings {
  int max_hypotheses = 0;         ///< K: hypotheses kept after each arrival
  double prune_ratio = 0;         ///< drop a hypothesis below this x the best's posterior
  double new_place_prior = 0;     ///< prior probability that an arrival is a new place
  double max_log_lr = 0;          ///< a pair's |log LR| is clamped to this
  double length_sigma_min = 0;    ///< [m] odometry length error: max(min, rel x length)
  double length_sigma_rel = 0;    ///< [1]
  double length_range = 0;        ///< [m] corridor lengths a priori uniform in [0, range]
  double turn_sigma = 0;          ///< [rad] error of a corridor's odometry turn
  double heading_sigma = 0;       ///< [rad] heading error of a place re-observed; 0: off
  double heading_drift = 0;       ///< [rad per 100 m] growth of it with the path between
  double departure_distance = 0;  ///< [m] the departure heading is taken this far out
  /// Eq. 6, the loop residual of a place seen again: [m] its error is max(min, rel x the
  /// odometry path since the place was last seen); 0 rel: no geometry term.
  double loop_sigma_min = 0;
  double loop_sigma_rel = 0;   ///< [1] negative: learnt on the training mines
  double loop_range = 0;       ///< [m] a wrong place's residual, a priori uniform in a disc
  double loop_outlier = 0;     ///< [1] share of residuals beyond the noise model
  /// Eq. 2 made robust: a branch that contradicts a known corridor is kept at this rate (the
  /// robot's corridor left by or arrived by sensed wrong), with no edge recorded; 0: never.
  double corridor_error_rate = 0;
  /// Hidden and phantom exits (eq. 1). A negative rate is not calibrated yet: the caller
  /// sets it from the training mines (calibrateSensing) before the mapper runs.
  SensingModel sensing;
};

/// The declared value that asks for the rate learnt on the training mines.
inline constexpr double kCalibratedRate = -1.0;

/// The declared parameters, in schema order.
const std::vector<matcher::ParamDecl>& mapperParams();

/// Settings from declared values (degrees in the declarations become radians here).
MapperSettings mapperSettings(const matcher::ParamValues& values);
MapperSettings defaultMapperSettings();  ///< every declared default

}  // namespace mineloop::mapper
