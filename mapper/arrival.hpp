#pragma once
/// What the robot knows at one arrival at an intersection, from sensed data only: the detected
/// degree and corridor headings (hence their cyclic order), the corridor it arrived along, the
/// corridor of the previous intersection it left by, and the odometry of the corridor driven
/// between the two. The truth (junction, corridor) never enters here.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace mineloop::mapper {

struct Arrival {
  int id = 0;      ///< observation id (the matcher's pairs are keyed by it)
  int degree = 0;  ///< detected number of corridors
  /// Direction of each corridor leaving the intersection, in the odometry frame [rad], in
  /// counter-clockwise order (the cyclic order of the edge-ordered graph); size() == degree.
  std::vector<double> headings;
  int entry = -1;  ///< index into `headings` of the corridor arrived along
  /// Index into the previous arrival's `headings` of the corridor left by; -1 for the first
  /// arrival or when unknown (no edge is then recorded).
  int previous_exit = -1;
  double length = std::numeric_limits<double>::quiet_NaN();  ///< [m] of the corridor driven
  double turn = std::numeric_limits<double>::quiet_NaN();    ///< [rad] arrival heading minus
                                                             ///< departure heading, wrapped
  double odometer = 0.0;  ///< [m] odometry path length from the start to this arrival
  /// [m] the detected node in the odometry frame (NaN when unknown: no geometry term).
  Eigen::Vector2d position{std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::quiet_NaN()};
};

/// One observation as the survey (or a robot) records it: what `arrivalsFromOdometry` needs.
struct SensedStop {
  int id = 0;
  int degree = 0;
  double time = 0.0;                                     ///< [s] of the stop
  Eigen::Vector3d odom_local = Eigen::Vector3d::Zero();  ///< odometry pose of the stop (x, y, yaw)
  Eigen::Vector2d node_local = Eigen::Vector2d::Zero();  ///< detected node in the stop frame [m]
  std::vector<double> headings_local;  ///< corridor directions in the stop frame [rad]
  double arrival_heading = 0.0;        ///< [rad] odometry heading of motion on arrival
};

/// Odometry samples over time: t [s], x [m], y [m], yaw [rad] (the robot's belief only).
struct OdometrySample {
  double t = 0.0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
};

/// The arrivals in time order. Entry: the corridor whose heading is nearest the reverse of the
/// arrival heading. Departure from a stop: the direction from its node to the first odometry
/// sample at least `departure_distance` [m] from it after the last sample inside that circle
/// (the final way out, after any turning manoeuvre); the exit corridor is the nearest heading.
/// Length: `departure_distance` plus the odometry path from that way out to the stop (the
/// corridor without the manoeuvres at the junction; the whole path counts in `odometer`);
/// turn: arrival
/// heading minus departure heading, wrapped to (-pi, pi]. std::invalid_argument when the
/// stops are not in time order or a degree does not match its headings.
std::vector<Arrival> arrivalsFromOdometry(std::vector<SensedStop> stops,
                                          const std::vector<OdometrySample>& odometry,
                                          double departure_distance);

/// Wraps an angle to (-pi, pi].
double wrapAngle(double a);

}  // namespace mineloop::mapper
