#pragma once
/// The survey: the Bullet vehicle drives the route, its sensors scan, odometry drifts, and at
/// every junction the robot builds its 2D local map, detects the node from it and takes the
/// 3D scan. Stop and go (the paper, Sec. 2.1 and 4.1): the tilting LMS-200s sweep at a stop on
/// the junction. Drive through: spinning lidars scan on the move and the observation is made
/// as the vehicle passes the junction (robot/lidar_pass.hpp). Sensed fields and truth are kept
/// apart: `Observation::truth` is for grading only.
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "robot/change_schedule.hpp"
#include "robot/cloud.hpp"
#include "robot/controller.hpp"
#include "robot/lidar_pass.hpp"
#include "robot/node_detection.hpp"
#include "robot/odometry.hpp"
#include "robot/route.hpp"
#include "robot/vehicle.hpp"
#include "sensors/lms200.hpp"
#include "sensors/spinning_lidar.hpp"
#include "worldgen/mine.hpp"

namespace mineloop::robot {

struct SurveySettings {
  VehicleSettings vehicle;
  OdometrySettings odometry;
  ControllerSettings controller;
  NodeDetectionSettings detection;
  CloudSettings cloud;
  /// The mounted sensors, in scan order: tilting LMS-200s (Groundhog's pair, front and back,
  /// with their mounts) and spinning lidars (stream `sensors.MODEL`, one scan per rotation).
  std::vector<sensors::LaserSettings> lasers;
  std::vector<sensors::SpinningLidarSettings> lidars;
  /// false: stop and go, a 3D sweep of the lasers at every junction (needs a laser, no lidar);
  /// true: drive through, the lidars' scans make the 3D cloud (needs a lidar).
  bool drive_through = false;
  double slice_elevation_deg = 1.2;  ///< [deg] lidar beams this near level make the 2D slice
  double cloud_radius = 1.5;  ///< [m] of odometry either side of the pass: scans in the 3D cloud
  double cloud_range = 12.0;  ///< [m] returns this far from the pass (horizontally) at most
  double approach = 10.0;         ///< [m] 2D scans enter a node's local map from this far before it
  double depart = 4.0;            ///< [m] ... until this far past it (driving through the junction)
  double scan_spacing = 0.25;     ///< [m] of travel between 2D scan pairs while driving
  double trajectory_rate = 10.0;  ///< [Hz] trajectory samples
  double octomap_resolution = 0.2;  ///< [m] survey map; 0 disables it
  double octomap_max_range = 12.0;  ///< [m]
  int max_legs = 0;                 ///< drive only the first legs of the route (0 = all)
  /// Start at this leg of the route (its first junction, facing along it); with max_legs, a
  /// stretch of the tour on its own (tests)
  int first_leg = 0;
  worldgen::ChangeSettings changes;  ///< what changes between passes (all 0: nothing)
};

/// What the robot knows of one arrival at a node.
struct Observation {
  int id = 0;
  double time = 0.0;             ///< [s] of the stop
  Pose2 odom_local;              ///< odometry pose of the local frame (the vehicle at the stop)
  double arrival_heading = 0.0;  ///< [rad] odometry heading of motion on arrival
  LocalMap2d map;                ///< 2D local map in the local frame
  NodeDetection node;            ///< detected from `map` only, in the local frame
  CloudWithNormals scan3d;       ///< 3D scan in the node frame (vehicle frame at the stop,
                                 ///< origin moved to the detected node)
  struct Truth {
    int junction = -1;  ///< true junction id
    int corridor = -1;  ///< corridor of arrival
    int degree = 0;
    double radius = 0.0;                                                ///< [m]
    Eigen::Isometry3d T_world_vehicle = Eigen::Isometry3d::Identity();  ///< at the stop
    Eigen::Vector2d node_world =
        Eigen::Vector2d::Zero();  ///< detected node, placed with the true pose
    double position_error = 0.0;  ///< [m] detected node to the true junction
    double radius_error = 0.0;    ///< [m]
    /// What had changed in the mine at this stop (SurveyResult::changes), within
    /// kChangeSight of the junction (robot/change_schedule.hpp); empty when nothing changes.
    ChangesSeen changes;
  } truth;
  static constexpr double kChangeSight = 30.0;  ///< [m]
};

struct TrajectorySample {
  double t = 0.0;
  Eigen::Isometry3d T_world_vehicle = Eigen::Isometry3d::Identity();  ///< truth
  Pose2 odom;                                                         ///< what the robot believes
};

/// A leg the vehicle could not drive: it was pushing against something, backing off and trying
/// again, until the leg's time limit (its length at 0.2 m/s plus 2 min). The leg's observation
/// is missing; the corridor is not driven again.
struct UndrivableLeg {
  int leg = -1;  ///< index in Route::legs; -1 for a drive without an arrival (a detour, the
                 ///< drive through the last junction, backing out)
  int corridor = -1, from_junction = -1, to_junction = -1;
  Vec2 position = Vec2::Zero();  ///< [m] true position where the vehicle gave up
  double remaining = 0.0;        ///< [m] of the leg's path still ahead then
  int recoveries = 0;            ///< back-offs on the leg
  double time = 0.0;             ///< [s] of simulation when the vehicle gave up
  /// false: not driven at all, its corridor was found undrivable on an earlier leg (or, with
  /// corridor -1, no drive between the two junctions was left over the open corridors)
  bool attempted = true;
  /// What the survey did next: "backed out" (reversed to the leg's first junction, went on
  /// by a detour), "skipped" (not attempted), "survey ended" (nothing after it was driven)
  std::string outcome;
};

struct SurveyResult {
  Route route;
  std::vector<Observation> observations;
  std::vector<TrajectorySample> trajectory;
  double sim_time = 0.0;  ///< [s]
  std::size_t physics_steps = 0;
  std::size_t rays = 0;  ///< laser rays cast
  double max_path_deviation =
      0.0;                       ///< [m] worst distance of the vehicle from the route's centre line
  int recoveries = 0;            ///< times the vehicle backed off an obstacle it pushed against
  double min_uprightness = 1.0;  ///< smallest z component of the vehicle's up axis
  std::string octomap;           ///< survey.bt bytes (OctoMap binary), empty when disabled
  ChangeSchedule changes;        ///< the sites and which were there at each stop (epoch k:
                                 ///< leg k, so the observation id while no leg is undrivable)
  /// The legs the vehicle could not drive, in driving order; empty when every leg was driven.
  std::vector<UndrivableLeg> undrivable_legs;
  /// Extra corridors driven without an arrival to go round an undrivable one [m]
  double detour_length = 0.0;
};

/// Progress: fraction of the route done, in [0, 1].
using SurveyProgress = std::function<void(double)>;

/// Drives the whole route. The mine's topology gives the route only; the mesh is what the
/// vehicle and the lasers meet. A leg the vehicle cannot drive does not end the survey: stop
/// and go, the vehicle backs out to the leg's first junction and the tour goes on from the
/// leg's last one by the shortest detour over the other corridors (SurveyResult::
/// undrivable_legs); driving through, the survey ends there.
/// Receives each observation as soon as it is complete, in id order; with one, the survey
/// keeps none of them (SurveyResult::observations stays empty), so its memory does not grow
/// with the clouds of every stop.
using ObservationSink = std::function<void(Observation&&)>;

SurveyResult runSurvey(const worldgen::Mine& mine, const SurveySettings& settings,
                       std::uint64_t seed, const SurveyProgress& progress = {},
                       const ObservationSink& sink = {});

}  // namespace mineloop::robot
