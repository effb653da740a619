#pragma once
// The survey's state while it drives: what robot/survey.cpp (stop and go, and what both kinds
// share) and robot/drive_through.cpp (the spinning lidars on the move) work on. Internal to
// robot/; robot/survey.hpp is the interface.
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "robot/survey.hpp"
#include "sensors/raycast_scene.hpp"

namespace octomap {
class OcTree;
}

namespace mineloop::robot::detail {

/// One arrival while its local map is still being built.
struct Pending {
  Observation obs;
  std::vector<ScanSlice> scans_odom;   ///< 2D scans in the odometry frame
  std::vector<Eigen::Vector3f> raw3d;  ///< 3D sweep in the vehicle frame at the stop
  std::vector<Eigen::Vector3f> cloud_odom;  ///< drive through: lidar returns, odometry frame
  Eigen::Isometry3d T_odom_local = Eigen::Isometry3d::Identity();  ///< drive through: at the pass
  double stop_distance = 0.0;          ///< odometry distance at the stop (or pass) [m]
  std::size_t epoch = 0;               ///< the leg's index: the mine as it was at the stop
  /// Drive through: the returns of a rotation within `range` of the pass join the cloud.
  void addReturns(const std::vector<Eigen::Vector3f>& points_odom, double range);
};

/// One lidar rotation's returns kept for the observation whose pass is still ahead.
struct RecentSweep {
  double distance = 0.0;  ///< [m] odometer at mid-rotation
  std::vector<Eigen::Vector3f> points_odom;
};

class Survey {
 public:
  Survey(const worldgen::Mine& mine, const SurveySettings& s, std::uint64_t seed);
  ~Survey();
  SurveyResult run(const SurveyProgress& progress, const ObservationSink& sink);

 private:
  /// [m] of odometry past a stop (or pass) that its observation still takes scans from. A
  /// rotation is cast once it is complete, half a rotation's travel after its middle.
  double keepFor() const;
  /// Where the first sensor sits on the vehicle: the viewpoint of normals and the OctoMap.
  const Eigen::Isometry3d& firstMount() const;
  /// The changes of every epoch: one per leg, then the drive through the last junction.
  void planChanges(const std::vector<Leg>& legs, const Leg& through);
  /// The scene of epoch k: the mesh, with that epoch's changes as its overlay.
  void enterEpoch(std::size_t k);
  /// The truth of what had changed at a stop in `epoch` (the junction's own neighbourhood).
  void recordChanges(Observation& obs, std::size_t epoch);
  /// One physics step; odometry, the trajectory and (with lidars) the pose history follow it.
  void step(const ControlCommand& cmd);
  /// Counts the scan's rays (beams times sub-rays) into the result, and passes it on.
  sensors::LaserScan counted(const sensors::Lms200& laser, sensors::LaserScan scan);
  /// Both lasers' horizontal scans at the current pose, into every local map being built.
  void scanPair(bool approaching, Pending* current);
  /// Stop and go: one leg, then (arriving) the stop with its scans and 3D sweep, observation
  /// of leg `epoch`; `reverse` drives the path backwards. false: the vehicle could not drive
  /// it, stuck_ says where (no stop, no observation).
  bool drive(const Leg& leg, bool arrive, std::size_t epoch, bool reverse = false);
  /// Where and how the vehicle gave up on the leg it is following.
  UndrivableLeg gaveUp(const PathFollower& follower, const Leg& leg) const;
  /// Stop and go: every leg in turn; an undrivable one is backed out of, its corridor closed
  /// and the tour goes on by a detour (robot/tour.cpp).
  void driveTour(const std::vector<Leg>& legs, const Leg& through,
                 const SurveyProgress& progress);
  /// Leg i of the tour from junction `at` (a detour first if the vehicle is elsewhere);
  /// false: the survey ends here.
  bool tourLeg(const Leg& leg, std::size_t i, int& at, std::set<int>& closed);
  /// Records the leg stuck_ describes as undrivable, with what the survey did next.
  void recordUndrivable(int leg, const std::string& outcome);
  /// Backs out of the leg the vehicle gave up on, to its first junction; false: stuck again.
  bool backOut(const Leg& leg);
  /// Drives from junction `at` to `junction` over the open corridors, without arrivals;
  /// false: no such drive, or the vehicle could not drive it.
  bool reach(int& at, int junction, const std::set<int>& closed);
  /// A drive from junction `from` to `to` (along `corridor`, or -1) that was not tried.
  UndrivableLeg notDriven(int corridor, int from, int to) const;
  /// The leg with its path kept clear of the cribs and props the plan knows of.
  Leg cleared(Leg leg) const;
  /// Drive through: the legs as one path, an observation made as the vehicle passes each
  /// leg's junction (its progress along the path reaches the junction), no stop.
  void driveThrough(const std::vector<Leg>& legs, const Leg& through,
                    const SurveyProgress& progress);
  /// The observation of the junction being passed: the pose now, and the rotations of the
  /// last cloud_radius metres (those still to come join it as they are cast).
  void pass(Pending current);
  /// Drive through: the heading of motion on arrival (the odometry chord before the pass).
  double arrivalHeading() const;
  static constexpr double kArrivalChordStart = 7.0, kArrivalChordEnd = 4.0;  ///< [m] before
  /// Every lidar rotation completed by now, cast from the true poses it spanned, placed with
  /// odometry, and handed to the observations being built.
  void scanLidars(bool approaching, Pending* current);
  /// A rotation's slice joins the local maps being built (one every scan_spacing of travel, as
  /// the lasers' scans); all its returns join the clouds of passes within cloud_radius.
  void addSweep(std::size_t k, LidarSweep sweep, bool approaching, Pending* current);
  /// The oldest pending observation: its local map, node detection, 3D scan, OctoMap, truth.
  void finalize();

  const worldgen::Mine& mine_;
  const SurveySettings& s_;
  std::uint64_t seed_;
  sensors::RaycastScene scene_;
  std::vector<sensors::Lms200> lasers_;
  std::vector<sensors::SpinningLidar> lidars_;
  Odometry odo_;
  PoseHistory history_;               ///< drive through: the poses the lidars are cast from
  std::deque<RecentSweep> recent_;    ///< drive through: rotations for the pass ahead
  std::vector<double> lidar_t0_;      ///< [s] start of each lidar's rotation in progress
  std::vector<double> last_slice_distance_;  ///< [m] odometer at each lidar's last 2D slice
  std::uint64_t lidar_stream_ = 0;
  std::deque<std::pair<double, Vec2>> track_;  ///< drive through: odometer [m], odometry x, y
  std::vector<Keepout> keepouts_;  ///< the cribs and props every path goes round
  UndrivableLeg stuck_;            ///< the last drive the vehicle gave up on
  std::unique_ptr<Vehicle> vehicle_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::vector<Pending> pending_;
  ObservationSink sink_;
  SurveyResult result_;
  std::uint64_t scan_stream_ = 0;
  int observations_ = 0;
  std::map<int, std::size_t> last_epoch_at_;  ///< junction -> epoch of its last stop
  double last_scan_distance_ = -1e9;
  double next_sample_ = 0.0;
};

}  // namespace mineloop::robot::detail
