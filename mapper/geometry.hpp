#pragma once
/// The geometry of a map (mapper/README.md, eq. 6): a place seen again closes the loop driven
/// since its last visit, and the odometry around that loop must close within its drift. Each
/// place is embedded at the odometry position of its latest visit (the odometry frame's
/// headings are known), so a closure touches that one cycle and nothing else of the map.
#include <vector>

#include "mapper/arrival.hpp"

namespace mineloop::mapper {

struct MapperSettings;

/// log [p(residual | same place) / p(residual | another place)] of closing the loop from
/// (`place_position`, `place_odometer`) to arrival `a`: a 2D normal of sigma = max(min, rel x
/// path) mixed with `loop_outlier` of the uniform density of a wrong place (a disc of radius
/// `loop_range`), against that uniform density. 0 when the term is off or a position unknown.
double logLoopRatio(const Eigen::Vector2d& place_position, double place_odometer,
                    const Arrival& a, const MapperSettings& s);

/// One loop of a labelled survey: two consecutive visits of one junction.
struct LoopSample {
  double residual = 0.0;  ///< [m] between the two visits' odometry positions
  double path = 0.0;      ///< [m] odometry path between them
};

/// The loops of a training mine's arrivals (`junction`: the truth of each, training only).
std::vector<LoopSample> loopSamples(const std::vector<Arrival>& arrivals,
                                    const std::vector<int>& junction);

/// The drift per metre by maximum likelihood, r ~ N(0, (rel x path)^2 I_2):
/// rel^2 = sum (r / path)^2 / (2 N) over the loops of at least `min_path` [m]; 0 when none.
double calibrateLoopDrift(const std::vector<LoopSample>& loops, double min_path);

}  // namespace mineloop::mapper
