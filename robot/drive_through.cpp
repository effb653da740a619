// The drive-through survey: one path over every leg, an observation made as the vehicle passes
// each junction, the spinning lidars' rotations cut into 2D slices and 3D clouds
// (robot/README.md, "Drive through with a spinning lidar").
#include <algorithm>
#include <cmath>

#include "robot/survey_run.hpp"

namespace mineloop::robot::detail {

/// Drive through: the legs as one path, an observation made as the vehicle passes each
/// leg's junction (its progress along the path reaches the junction), no stop.
void Survey::driveThrough(const std::vector<Leg>& legs, const Leg& through, const SurveyProgress& progress) {
  std::vector<Vec2> path;
  std::vector<double> ends;  // [m] along the path: each leg's junction
  double length = 0.0;
  const auto append = [&](const std::vector<Vec2>& points) {
    for (const Vec2& q : points) {
      if (!path.empty() && (q - path.back()).norm() < 1e-9) continue;
      if (!path.empty()) length += (q - path.back()).norm();
      path.push_back(q);
    }
  };
  for (const Leg& leg : legs) {
    append(leg.path);
    ends.push_back(length);
  }
  append(through.path);
  PathFollower follower(path, s_.controller);
  std::size_t next = 0;
  Pending current;
  current.obs.truth.junction = legs.front().to_junction;
  current.obs.truth.corridor = legs.front().corridor;
  enterEpoch(0);
  const double t0 = vehicle_->time(), limit = follower.length() / 0.2 + 120.0;
  const double max_curvature = vehicle_->curvature(1.0);
  while (!follower.arrived(vehicle_->speed())) {
    step(follower.update(vehicle_->pose(), vehicle_->speed(), max_curvature, s_.vehicle.step));
    const Vec2 p = vehicle_->pose().translation().head<2>();
    result_.max_path_deviation = std::max(result_.max_path_deviation, follower.distanceTo(p));
    const bool approaching = next < legs.size() && ends[next] - follower.progress() <= s_.approach;
    scanLidars(approaching, &current);
    if (!lasers_.empty() && odo_.distance() - last_scan_distance_ >= s_.scan_spacing) {
      last_scan_distance_ = odo_.distance();
      scanPair(approaching, &current);
    }
    if (next < legs.size() && follower.progress() >= ends[next] - 1e-6) {
      pass(std::move(current));
      ++next;
      enterEpoch(next);
      current = Pending{};
      const Leg& leg = next < legs.size() ? legs[next] : through;
      current.obs.truth.junction = leg.to_junction;
      current.obs.truth.corridor = leg.corridor;
      if (progress) progress(static_cast<double>(next) / static_cast<double>(legs.size()));
    }
    while (!pending_.empty() && odo_.distance() - pending_.front().stop_distance > keepFor())
      finalize();
    if (vehicle_->time() - t0 > limit) {
      // One path for the whole tour: the survey ends where the vehicle gave up, with every
      // junction passed before (the one ahead has no observation).
      stuck_ = gaveUp(follower, next < legs.size() ? legs[next] : through);
      if (next < legs.size()) stuck_.remaining = ends[next] - follower.progress();
      recordUndrivable(next < legs.size() ? s_.first_leg + static_cast<int>(next) : -1,
                       "survey ended");
      break;
    }
  }
  result_.recoveries += follower.recoveries();
}

/// The direction of motion on arrival, the odometry chord from kArrivalChordStart to
/// kArrivalChordEnd metres before the pass: along the corridor of arrival, before the vehicle
/// turns through the junction (at the pass it is half way through a turn). The odometry yaw
/// where the track is shorter (not on bruceton's tour: every corridor is longer).
double Survey::arrivalHeading() const {
  const double d = odo_.distance();
  const auto at = [&](double back) {
    for (const auto& [distance, xy] : track_) {
      if (distance >= d - back) return xy;
    }
    return track_.back().second;
  };
  if (track_.empty() || track_.front().first > d - kArrivalChordStart) return odo_.pose().yaw;
  const Vec2 chord = at(kArrivalChordEnd) - at(kArrivalChordStart);
  return std::atan2(chord.y(), chord.x());
}

/// The observation of the junction being passed: the pose now, and the rotations of the
/// last cloud_radius metres (those still to come join it as they are cast).
void Survey::pass(Pending current) {
  current.epoch = static_cast<std::size_t>(observations_);
  current.obs.id = observations_++;
  current.obs.time = vehicle_->time();
  current.obs.arrival_heading = arrivalHeading();
  current.obs.odom_local = odo_.pose();
  current.obs.truth.T_world_vehicle = vehicle_->pose();
  current.stop_distance = odo_.distance();
  current.T_odom_local = tiltedOdometry(odo_.pose(), vehicle_->pose());
  for (const RecentSweep& r : recent_) {
    if (current.stop_distance - r.distance <= s_.cloud_radius)
      current.addReturns(r.points_odom, s_.cloud_range);
  }
  pending_.push_back(std::move(current));
}

/// Every lidar rotation completed by now, cast from the true poses it spanned, placed with
/// odometry, and handed to the observations being built.
void Survey::scanLidars(bool approaching, Pending* current) {
  const double now = vehicle_->time();
  for (std::size_t k = 0; k < lidars_.size(); ++k) {
    const sensors::SpinningLidar& lidar = lidars_[k];
    while (lidar_t0_[k] + lidar.scanPeriod() <= now) {
      const double t0 = lidar_t0_[k];
      lidar_t0_[k] += lidar.scanPeriod();
      const sensors::MovingScan scan = sensors::scanMoving(
          lidar, scene_, [this](double t) { return history_.truthAt(t); }, t0, seed_,
          lidar_stream_++);
      result_.rays += scan.rays;
      addSweep(k, placeSweep(lidar, scan, history_, s_.slice_elevation_deg), approaching, current);
    }
  }
  history_.dropBefore(*std::min_element(lidar_t0_.begin(), lidar_t0_.end()));
}

/// A rotation's slice joins the local maps being built (one every scan_spacing of travel, as
/// the lasers' scans); all its returns join the clouds of passes within cloud_radius.
void Survey::addSweep(std::size_t k, LidarSweep sweep, bool approaching, Pending* current) {
  if (sweep.distance - last_slice_distance_[k] >= s_.scan_spacing) {
    last_slice_distance_[k] = sweep.distance;
    for (Pending& p : pending_) {
      if (sweep.distance - p.stop_distance <= s_.depart) p.scans_odom.push_back(sweep.slice);
    }
    if (approaching && current) current->scans_odom.push_back(sweep.slice);
  }
  for (Pending& p : pending_) {
    if (std::abs(sweep.distance - p.stop_distance) <= s_.cloud_radius)
      p.addReturns(sweep.points_odom, s_.cloud_range);
  }
  while (!recent_.empty() && recent_.front().distance < sweep.distance - s_.cloud_radius - 0.5)
    recent_.pop_front();
  recent_.push_back({sweep.distance, std::move(sweep.points_odom)});
}

}  // namespace mineloop::robot::detail
