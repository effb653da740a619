#include "mapper/arrival.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mineloop::mapper {
namespace {

/// Index of the heading nearest `direction`.
int nearest(const std::vector<double>& headings, double direction) {
  int best = -1;
  double best_d = 1e300;
  for (std::size_t k = 0; k < headings.size(); ++k) {
    const double d = std::abs(wrapAngle(headings[k] - direction));
    if (d < best_d) best_d = d, best = static_cast<int>(k);
  }
  return best;
}

Eigen::Vector2d nodeInOdom(const SensedStop& s) {
  const double c = std::cos(s.odom_local.z()), si = std::sin(s.odom_local.z());
  return s.odom_local.head<2>() + Eigen::Vector2d(c * s.node_local.x() - si * s.node_local.y(),
                                                  si * s.node_local.x() + c * s.node_local.y());
}

/// The odometry between two stops.
struct Leg {
  double path = 0.0;      ///< [m] all of it
  double corridor = 0.0;  ///< [m] from the last way out of the previous node's circle, plus
                          ///< its radius: the corridor without the manoeuvres at the junction
  double departure = std::numeric_limits<double>::quiet_NaN();  ///< [rad] direction of that way out
};

/// A way out is the robot's for good once it is this many circle radii from the node: a
/// manoeuvre at the junction goes less far, and a corridor that loops back to its own
/// junction re-enters the circle at the end of the drive, not at its start.
constexpr double kGoneFactor = 3.0;

/// `k` is the odometry cursor, left at the first sample after `to`.
Leg driveBetween(const SensedStop& from, const SensedStop& to,
                 const std::vector<OdometrySample>& odometry, std::size_t& k, double radius) {
  const Eigen::Vector2d node = nodeInOdom(from);
  while (k < odometry.size() && odometry[k].t < from.time) ++k;
  Leg leg;
  double since_exit = 0.0;
  bool gone = false;
  Eigen::Vector2d last = from.odom_local.head<2>();
  const auto step = [&](const Eigen::Vector2d& xy) {
    const double d = (xy - last).norm();
    leg.path += d;
    last = xy;
    const double from_node = (xy - node).norm();
    gone = gone || (!std::isnan(leg.departure) && from_node > kGoneFactor * radius);
    // The last crossing of the circle outwards before the robot is gone: a robot that backs
    // and turns at the junction (a three-point turn, a recovery) may leave it more than once.
    if (gone) {
      since_exit += d;
    } else if (from_node < radius) {
      leg.departure = std::numeric_limits<double>::quiet_NaN();
      since_exit = 0.0;
    } else if (std::isnan(leg.departure)) {
      leg.departure = std::atan2(xy.y() - node.y(), xy.x() - node.x());
      since_exit = 0.0;
    } else {
      since_exit += d;
    }
  };
  for (; k < odometry.size() && odometry[k].t <= to.time; ++k) step(odometry[k].pose.head<2>());
  step(to.odom_local.head<2>());
  leg.corridor = std::isnan(leg.departure) ? leg.path : radius + since_exit;
  return leg;
}

}  // namespace

double wrapAngle(double a) {
  const double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a, two_pi);
  if (a <= -std::numbers::pi) a += two_pi;
  if (a > std::numbers::pi) a -= two_pi;
  return a;
}

std::vector<Arrival> arrivalsFromOdometry(std::vector<SensedStop> stops,
                                          const std::vector<OdometrySample>& odometry,
                                          double departure_distance) {
  std::vector<Arrival> out;
  std::size_t k = 0;  // odometry cursor
  double odometer = 0.0;
  for (std::size_t n = 0; n < stops.size(); ++n) {
    const SensedStop& s = stops[n];
    if (n > 0 && s.time < stops[n - 1].time)
      throw std::invalid_argument("observation " + std::to_string(s.id) +
                                  ": stops are not in time order");
    if (static_cast<int>(s.headings_local.size()) != s.degree)
      throw std::invalid_argument("observation " + std::to_string(s.id) + ": degree " +
                                  std::to_string(s.degree) + " but " +
                                  std::to_string(s.headings_local.size()) + " headings");
    Arrival a;
    a.id = s.id;
    a.degree = s.degree;
    for (const double h : s.headings_local) a.headings.push_back(wrapAngle(h + s.odom_local.z()));
    std::vector<int> order(a.degree);  // counter-clockwise from -pi
    for (int i = 0; i < a.degree; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](int x, int y) { return a.headings[x] < a.headings[y]; });
    std::vector<double> sorted;
    for (const int i : order) sorted.push_back(a.headings[i]);
    a.headings = sorted;
    a.entry = nearest(a.headings, s.arrival_heading + std::numbers::pi);
    if (n > 0) {
      const Leg leg = driveBetween(stops[n - 1], s, odometry, k, departure_distance);
      odometer += leg.path;
      a.length = leg.corridor;
      if (!std::isnan(leg.departure)) {
        a.previous_exit = nearest(out.back().headings, leg.departure);
        a.turn = wrapAngle(s.arrival_heading - leg.departure);
      }
    }
    a.odometer = odometer;
    a.position = nodeInOdom(s);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace mineloop::mapper
