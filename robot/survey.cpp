#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/survey_run.hpp"

namespace mineloop::robot {
namespace detail {
namespace {

std::vector<sensors::Lms200> lasersOf(const SurveySettings& s) {
  if (s.drive_through ? s.lidars.empty() : (s.lasers.empty() || !s.lidars.empty()))
    throw std::invalid_argument(s.drive_through
                                    ? "a drive-through survey needs a spinning lidar"
                                    : "a stop-and-go survey sweeps tilting lasers, and only them");
  return {s.lasers.begin(), s.lasers.end()};
}

}  // namespace

void Pending::addReturns(const std::vector<Eigen::Vector3f>& points_odom, double range) {
  const Eigen::Vector2f c = T_odom_local.translation().head<2>().cast<float>();
  const float r2 = static_cast<float>(range * range);
  for (const Eigen::Vector3f& q : points_odom) {
    if ((q.head<2>() - c).squaredNorm() <= r2) cloud_odom.push_back(q);
  }
}

Survey::Survey(const worldgen::Mine& mine, const SurveySettings& s, std::uint64_t seed)
    : mine_(mine),
      s_(s),
      seed_(seed),
      scene_(mine.mesh),
      lasers_(lasersOf(s)),
      lidars_(s.lidars.begin(), s.lidars.end()),
      odo_(s.odometry, seed),
      lidar_t0_(s.lidars.size(), 0.0),
      last_slice_distance_(s.lidars.size(), -1e9) {}

Survey::~Survey() = default;

SurveyResult Survey::run(const SurveyProgress& progress, const ObservationSink& sink) {
  sink_ = sink;
  result_.route = planRoute(mine_.topology);
  for (const worldgen::ClutterItem& c : mine_.plan.clutter) {
    if (c.kind == worldgen::ClutterKind::kCrib || c.kind == worldgen::ClutterKind::kProp)
      keepouts_.push_back({c.center, c.radius});
  }
  for (Leg& leg : result_.route.legs) leg = cleared(std::move(leg));
  const std::size_t skip = std::min<std::size_t>(std::max(0, s_.first_leg),
                                                 result_.route.legs.size() - 1);
  std::vector<Leg> legs(result_.route.legs.begin() + static_cast<std::ptrdiff_t>(skip),
                        result_.route.legs.end());
  if (s_.max_legs > 0 && static_cast<std::size_t>(s_.max_legs) < legs.size())
    legs.resize(s_.max_legs);
  if (s_.octomap_resolution > 0.0)
    tree_ = std::make_unique<octomap::OcTree>(s_.octomap_resolution);
  // The last junction is driven through along the next leg of the route.
  Leg through = skip + legs.size() < result_.route.legs.size()
                    ? result_.route.legs[skip + legs.size()]
                    : result_.route.legs.front();
  if (s_.changes.any()) planChanges(legs, through);
  std::vector<Vec2> part{through.path.front()};
  double run = 0.0;
  for (std::size_t k = 1; k < through.path.size() && run < keepFor() + 1.0; ++k) {
    run += (through.path[k] - through.path[k - 1]).norm();
    part.push_back(through.path[k]);
  }
  through.path = part;

  // Start at the first leg's junction, facing along it.
  const Leg& first = legs.front();
  const Vec2 start = first.path.front();
  Vec2 ahead = first.path.back();
  for (const Vec2& p : first.path) {
    if ((p - start).norm() > 2.0) {
      ahead = p;
      break;
    }
  }
  Eigen::Isometry3d T_start = Eigen::Isometry3d::Identity();
  T_start.linear() = Eigen::AngleAxisd(std::atan2(ahead.y() - start.y(), ahead.x() - start.x()),
                                       Eigen::Vector3d::UnitZ())
                         .toRotationMatrix();
  T_start.translation() = Eigen::Vector3d(start.x(), start.y(), 0.0);
  vehicle_ = std::make_unique<Vehicle>(mine_.mesh, T_start, s_.vehicle);
  for (int k = 0; k < 120; ++k) step({0.0, 0.0, 1.0});  // settle on the suspension
  for (double& t : lidar_t0_) t = vehicle_->time();

  if (s_.drive_through) {
    driveThrough(legs, through, progress);
  } else {
    driveTour(legs, through, progress);
  }
  while (!pending_.empty()) finalize();
  result_.sim_time = vehicle_->time();
  if (tree_) {
    tree_->updateInnerOccupancy();
    // writeBinary() logs to stderr; write its header and writeBinaryData() ourselves.
    tree_->toMaxLikelihood();
    tree_->prune();
    std::ostringstream bytes;
    bytes << "# Octomap OcTree binary file\nid " << tree_->getTreeType() << "\nsize "
          << tree_->size() << "\nres " << tree_->getResolution() << "\ndata\n";
    tree_->writeBinaryData(bytes);
    result_.octomap = bytes.str();
  }
  return std::move(result_);
}

/// [m] of odometry past a stop (or pass) that its observation still takes scans from. A
/// rotation is cast once it is complete, half a rotation's travel after its middle.
double Survey::keepFor() const {
  if (!s_.drive_through) return s_.depart;
  double period = 0.0;
  for (const sensors::SpinningLidar& l : lidars_) period = std::max(period, l.scanPeriod());
  return std::max(s_.depart, s_.cloud_radius) + s_.controller.cruise_speed * period + 0.1;
}

/// Where the first sensor sits on the vehicle: the viewpoint of normals and the OctoMap.
const Eigen::Isometry3d& Survey::firstMount() const {
  return lasers_.empty() ? lidars_.front().T_vehicle_sensor()
                         : lasers_.front().settings().T_vehicle_mount;
}

/// The changes of every epoch: one per leg, then the drive through the last junction.
void Survey::planChanges(const std::vector<Leg>& legs, const Leg& through) {
  std::vector<int> driven;
  std::vector<Vec2> standing{legs.front().path.front()};
  for (const Leg& leg : legs) {
    driven.push_back(leg.corridor);
    standing.push_back(mine_.topology.junctions.at(leg.to_junction).position);
  }
  driven.push_back(through.corridor);
  result_.changes =
      robot::scheduleChanges(worldgen::changeSites(mine_, s_.changes, seed_), s_.changes,
                             driven, standing, seed_);
}

/// The scene of epoch k: the mesh, with that epoch's changes as its overlay.
void Survey::enterEpoch(std::size_t k) {
  const ChangeSchedule& c = result_.changes;
  if (c.empty()) return;
  if (k > 0 && c.present[k] == c.present[k - 1]) return;
  scene_.setOverlay(worldgen::mergedMesh(c.sites, c.present[k]));
}

/// The truth of what had changed at a stop in `epoch` (the junction's own neighbourhood).
void Survey::recordChanges(Observation& obs, std::size_t epoch) {
  if (result_.changes.empty()) return;
  const worldgen::Junction& J = mine_.topology.junctions.at(obs.truth.junction);
  const auto last = last_epoch_at_.find(J.id);
  const long before = last == last_epoch_at_.end() ? -1 : static_cast<long>(last->second);
  obs.truth.changes =
      changesSeen(result_.changes, J, epoch, before, Observation::kChangeSight);
  last_epoch_at_[J.id] = epoch;
}

void Survey::step(const ControlCommand& cmd) {
  const VehicleStep st = vehicle_->step(cmd.steer, cmd.throttle, cmd.brake);
  odo_.update(st.wheel_distance, st.yaw_rate, s_.vehicle.step);
  ++result_.physics_steps;
  const Eigen::Isometry3d T = vehicle_->pose();
  result_.min_uprightness = std::min(result_.min_uprightness, T.linear()(2, 2));
  if (!lidars_.empty())
    history_.add(vehicle_->time(), T, tiltedOdometry(odo_.pose(), T), odo_.distance());
  if (s_.drive_through) {
    track_.emplace_back(odo_.distance(), Vec2(odo_.pose().x, odo_.pose().y));
    while (track_.size() > 2 && track_[1].first < odo_.distance() - kArrivalChordStart - 1.0)
      track_.pop_front();
  }
  if (vehicle_->time() + 1e-9 >= next_sample_) {
    result_.trajectory.push_back({vehicle_->time(), T, odo_.pose()});
    next_sample_ += 1.0 / s_.trajectory_rate;
  }
}

/// Counts the scan's rays (beams times sub-rays) into the result, and passes it on.
sensors::LaserScan Survey::counted(const sensors::Lms200& laser, sensors::LaserScan scan) {
  result_.rays +=
      scan.returns.size() * static_cast<std::size_t>(laser.settings().noise.divergence_rays);
  return scan;
}

/// Both lasers' horizontal scans at the current pose, into every local map being built.
void Survey::scanPair(bool approaching, Pending* current) {
  const Eigen::Isometry3d T_world_vehicle = vehicle_->pose();
  const Eigen::Isometry2d T_odom_vehicle = odo_.pose().matrix();
  std::vector<ScanSlice> slices;
  for (const sensors::Lms200& laser : lasers_) {
    const sensors::LaserScan scan =
        counted(laser, laser.scan2d(scene_, T_world_vehicle, seed_, scan_stream_++));
    ScanSlice slice;
    slice.origin = T_odom_vehicle * laser.settings().T_vehicle_mount.translation().head<2>();
    const sensors::LaserSettings& ls = laser.settings();
    for (const sensors::LaserReturn& r : scan.returns) {
      if (r.valid()) {
        slice.points.push_back(T_odom_vehicle * r.point_vehicle.head<2>().cast<double>());
      } else {
        // A beam without a return, out to the maximum range along its nominal direction.
        const double b = r.beam_deg * std::numbers::pi / 180.0;
        const Eigen::Vector3d end_vehicle =
            ls.T_vehicle_mount * (ls.max_range * Eigen::Vector3d(std::cos(b), std::sin(b), 0.0));
        slice.misses.push_back(T_odom_vehicle * end_vehicle.head<2>());
      }
    }
    slices.push_back(std::move(slice));
  }
  for (Pending& p : pending_) {
    if (odo_.distance() - p.stop_distance <= s_.depart) {
      p.scans_odom.insert(p.scans_odom.end(), slices.begin(), slices.end());
    }
  }
  if (approaching && current)
    current->scans_odom.insert(current->scans_odom.end(), slices.begin(), slices.end());
}

bool Survey::drive(const Leg& leg, bool arrive, std::size_t epoch, bool reverse) {
  PathFollower follower(leg.path, s_.controller, reverse);
  Pending current;
  current.epoch = epoch;
  current.obs.truth.junction = leg.to_junction;
  current.obs.truth.corridor = leg.corridor;
  const double t0 = vehicle_->time();
  const double limit = follower.length() / 0.2 + 120.0;
  const double max_curvature = vehicle_->curvature(1.0);
  while (!follower.arrived(vehicle_->speed())) {
    const ControlCommand cmd =
        follower.update(vehicle_->pose(), vehicle_->speed(), max_curvature, s_.vehicle.step);
    step(cmd);
    const Vec2 p = vehicle_->pose().translation().head<2>();
    result_.max_path_deviation = std::max(result_.max_path_deviation, follower.distanceTo(p));
    if (odo_.distance() - last_scan_distance_ >= s_.scan_spacing) {
      last_scan_distance_ = odo_.distance();
      scanPair(arrive && follower.remaining() <= s_.approach, &current);
    }
    while (!pending_.empty() && odo_.distance() - pending_.front().stop_distance > s_.depart)
      finalize();
    if (vehicle_->time() - t0 > limit) {
      result_.recoveries += follower.recoveries();
      stuck_ = gaveUp(follower, leg);
      return false;
    }
  }
  result_.recoveries += follower.recoveries();
  if (!arrive) return true;
  // Stop and go: at rest on the node, two horizontal scan pairs, then the 3D sweep of both
  // tilt units (the vehicle stays braked for the sweep's duration).
  current.obs.id = observations_++;
  current.obs.time = vehicle_->time();
  current.obs.arrival_heading = odo_.pose().yaw;
  current.obs.odom_local = odo_.pose();
  const Eigen::Isometry3d T_world_vehicle = vehicle_->pose();
  current.obs.truth.T_world_vehicle = T_world_vehicle;
  scanPair(true, &current);
  for (const sensors::Lms200& laser : lasers_) {
    const sensors::LaserScan scan =
        counted(laser, laser.scan3d(scene_, T_world_vehicle, seed_, scan_stream_++));
    for (const sensors::LaserReturn& r : scan.returns) {
      if (r.valid()) current.raw3d.push_back(r.point_vehicle);
    }
  }
  const sensors::LaserSettings& first = lasers_.front().settings();
  const double sweep = first.tiltSteps() * first.scanPeriod();
  for (double t = 0.0; t < sweep; t += s_.vehicle.step) step({0.0, 0.0, 1.0});
  scanPair(true, &current);
  current.stop_distance = odo_.distance();
  pending_.push_back(std::move(current));
  return true;
}

/// Where and how the vehicle gave up on the leg it is following.
UndrivableLeg Survey::gaveUp(const PathFollower& follower, const Leg& leg) const {
  UndrivableLeg u;
  u.corridor = leg.corridor;
  u.from_junction = leg.from_junction;
  u.to_junction = leg.to_junction;
  u.position = vehicle_->pose().translation().head<2>();
  u.remaining = follower.remaining();
  u.recoveries = follower.recoveries();
  u.time = vehicle_->time();
  return u;
}

void Survey::finalize() {
  Pending p = std::move(pending_.front());
  pending_.erase(pending_.begin());
  Observation& obs = p.obs;
  if (s_.drive_through) {  // the lidar returns in the vehicle frame at the pass
    const Eigen::Isometry3f T_local_odom = p.T_odom_local.inverse().cast<float>();
    p.raw3d.reserve(p.cloud_odom.size());
    for (const Eigen::Vector3f& q : p.cloud_odom) p.raw3d.push_back(T_local_odom * q);
    p.cloud_odom = {};
  }
  const Eigen::Isometry2d T_local_odom = obs.odom_local.matrix().inverse();
  for (ScanSlice& slice : p.scans_odom) {
    slice.origin = T_local_odom * slice.origin;
    for (Eigen::Vector2d& q : slice.points) q = T_local_odom * q;
    for (Eigen::Vector2d& q : slice.misses) q = T_local_odom * q;
  }
  obs.map.scans = std::move(p.scans_odom);
  obs.node = detectNode(obs.map, Eigen::Vector2d::Zero(), s_.detection);
  // The 3D scan in the node frame: the vehicle frame at the stop, origin on the node.
  const Eigen::Vector3f offset(static_cast<float>(obs.node.position.x()),
                               static_cast<float>(obs.node.position.y()), 0.0f);
  std::vector<Eigen::Vector3f> shifted;
  shifted.reserve(p.raw3d.size());
  for (const Eigen::Vector3f& q : p.raw3d) shifted.push_back(q - offset);
  CloudSettings cloud = s_.cloud;
  cloud.viewpoint = firstMount().translation().cast<float>() - offset;
  obs.scan3d = downsampleWithNormals(shifted, cloud);
  if (tree_) {
    // The survey map is placed with odometry (and the chassis tilt an inclinometer gives).
    const Eigen::Isometry3d T_odom_vehicle =
        tiltedOdometry(obs.odom_local, obs.truth.T_world_vehicle);
    octomap::Pointcloud cloud_odom;
    for (const Eigen::Vector3f& q : voxelDownsample(p.raw3d, s_.octomap_resolution)) {
      const Eigen::Vector3d w = T_odom_vehicle * q.cast<double>();
      cloud_odom.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()),
                           static_cast<float>(w.z()));
    }
    const Eigen::Vector3d o = T_odom_vehicle * firstMount().translation();
    tree_->insertPointCloud(cloud_odom,
                            octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                             static_cast<float>(o.z())),
                            s_.octomap_max_range, true, true);
  }
  // Grading, kept apart: the detected node placed with the true stop pose.
  const worldgen::Junction& J = mine_.topology.junctions.at(obs.truth.junction);
  obs.truth.degree = worldgen::openings(mine_.topology, J);  // a dead-end entry is one
  obs.truth.radius = J.radius;
  obs.truth.node_world = Pose2::planar(obs.truth.T_world_vehicle).matrix() * obs.node.position;
  obs.truth.position_error = (obs.truth.node_world - J.position).norm();
  obs.truth.radius_error = std::abs(obs.node.radius - J.radius);
  recordChanges(obs, p.epoch);
  if (sink_)
    sink_(std::move(obs));
  else
    result_.observations.push_back(std::move(obs));
}

}  // namespace detail

SurveyResult runSurvey(const worldgen::Mine& mine, const SurveySettings& settings,
                       std::uint64_t seed, const SurveyProgress& progress,
                       const ObservationSink& sink) {
  detail::Survey survey(mine, settings, seed);
  return survey.run(progress, sink);
}

}  // namespace mineloop::robot
