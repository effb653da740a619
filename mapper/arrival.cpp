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
      // The path since the previous stop, and the heading of departure from its node.
      const SensedStop& p = stops[n - 1];
      const Eigen::Vector2d node = nodeInOdom(p);
      while (k < odometry.size() && odometry[k].t < p.time) ++k;
      double length = 0.0, departure = std::numeric_limits<double>::quiet_NaN();
      Eigen::Vector2d last = p.odom_local.head<2>();
      for (; k < odometry.size() && odometry[k].t <= s.time; ++k) {
        const Eigen::Vector2d xy = odometry[k].pose.head<2>();
        length += (xy - last).norm();
        last = xy;
        if (std::isnan(departure) && (xy - node).norm() >= departure_distance)
          departure = std::atan2(xy.y() - node.y(), xy.x() - node.x());
      }
      length += (s.odom_local.head<2>() - last).norm();
      odometer += length;
      a.length = length;
      if (!std::isnan(departure)) {
        a.previous_exit = nearest(out.back().headings, departure);
        a.turn = wrapAngle(s.arrival_heading - departure);
      }
    }
    a.odometer = odometer;
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace mineloop::mapper
