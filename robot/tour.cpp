// The stop-and-go tour: every leg of the route in turn, and what the survey does when the
// vehicle cannot drive one (robot/README.md, "A leg the vehicle cannot drive").
#include <algorithm>

#include "robot/survey_run.hpp"

namespace mineloop::robot::detail {

/// Stop and go: every leg in turn. A leg the vehicle cannot drive is backed out of to its
/// first junction and its corridor closed; the tour goes on from the leg's last junction,
/// reached by the shortest detour over the open corridors. Legs on a closed corridor are
/// skipped. Backing out or a detour that fails as well ends the survey there.
void Survey::driveTour(const std::vector<Leg>& legs, const Leg& through,
                       const SurveyProgress& progress) {
  std::set<int> closed;  // corridors found undrivable
  int at = legs.front().from_junction;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    enterEpoch(i);
    const bool going = tourLeg(legs[i], i, at, closed);
    if (progress)
      progress(going ? static_cast<double>(i + 1) / static_cast<double>(legs.size()) : 1.0);
    if (!going) return;
  }
  // Drive on through the last junction so its local map is built like the others.
  enterEpoch(legs.size());
  if (at != through.from_junction || closed.count(through.corridor)) return;
  if (!drive(through, false, legs.size())) recordUndrivable(-1, "survey ended");
}

/// Leg i of the tour from junction `at`: reached by a detour if the vehicle is elsewhere,
/// skipped on a closed corridor, driven, or backed out of (its corridor closed). false: the
/// survey ends here.
bool Survey::tourLeg(const Leg& leg, std::size_t i, int& at, std::set<int>& closed) {
  if (at != leg.from_junction && !reach(at, leg.from_junction, closed)) return false;
  if (closed.count(leg.corridor)) {
    stuck_ = notDriven(leg.corridor, leg.from_junction, leg.to_junction);
    recordUndrivable(s_.first_leg + static_cast<int>(i), "skipped");
    return true;
  }
  if (drive(leg, true, i)) {
    at = leg.to_junction;
    return true;
  }
  closed.insert(leg.corridor);
  recordUndrivable(s_.first_leg + static_cast<int>(i), "backed out");
  if (!backOut(leg)) return false;
  at = leg.from_junction;
  return true;
}

/// Records the leg stuck_ describes as undrivable, with what the survey did next.
void Survey::recordUndrivable(int leg, const std::string& outcome) {
  stuck_.leg = leg;
  stuck_.outcome = outcome;
  result_.undrivable_legs.push_back(stuck_);
}

/// Backs out of the leg the vehicle gave up on, reversing along the part of its path it had
/// driven to its first junction; false (recorded: the survey ends) when that fails as well.
/// The observations still waiting for scans past their stop are completed with what they have.
bool Survey::backOut(const Leg& leg) {
  const double driven = PathFollower(leg.path, s_.controller).length() - stuck_.remaining;
  Leg back = leg;
  back.path = {vehicle_->pose().translation().head<2>()};
  double run = 0.0;
  std::vector<Vec2> prefix{leg.path.front()};
  for (std::size_t k = 1; k < leg.path.size(); ++k) {
    run += (leg.path[k] - leg.path[k - 1]).norm();
    if (run >= driven) break;
    prefix.push_back(leg.path[k]);
  }
  back.path.insert(back.path.end(), prefix.rbegin(), prefix.rend());
  std::swap(back.from_junction, back.to_junction);
  // Gave up within a few decimetres of the junction: the vehicle is there already.
  const bool ok = PathFollower(back.path, s_.controller).length() < s_.controller.stop_tolerance ||
                  drive(back, false, 0, true);
  if (!ok) recordUndrivable(-1, "survey ended");
  while (!pending_.empty()) finalize();
  last_scan_distance_ = odo_.distance();  // the odometer ran backwards: scan again from here
  return ok;
}

/// Drives from junction `at` to `junction` over the open corridors, without arrivals (the
/// scans still go into the local maps being built); false when there is no such drive
/// (recorded as not attempted, corridor -1), or the vehicle could not drive it (recorded);
/// the survey ends then.
bool Survey::reach(int& at, int junction, const std::set<int>& closed) {
  const std::optional<std::vector<Leg>> legs = detour(mine_.topology, at, junction, closed);
  if (!legs) {  // the closed corridors cut the mine in two
    stuck_ = notDriven(-1, at, junction);
    recordUndrivable(-1, "survey ended");
    return false;
  }
  for (const Leg& raw : *legs) {
    const Leg leg = cleared(raw);
    if (!drive(leg, false, 0)) {
      recordUndrivable(-1, "survey ended");
      return false;
    }
    result_.detour_length += PathFollower(leg.path, s_.controller).length();
    at = leg.to_junction;
  }
  return true;
}

/// A drive from junction `from` to `to` (along `corridor`, or -1) that was not tried.
UndrivableLeg Survey::notDriven(int corridor, int from, int to) const {
  UndrivableLeg u;
  u.corridor = corridor;
  u.from_junction = from;
  u.to_junction = to;
  u.position = vehicle_->pose().translation().head<2>();
  u.time = vehicle_->time();
  u.attempted = false;
  return u;
}

/// The leg with its path kept clear of the cribs and props the plan knows of.
Leg Survey::cleared(Leg leg) const {
  leg.path = keepClear(leg.path, keepouts_, 0.5 * s_.vehicle.width + 0.4);
  return leg;
}

}  // namespace mineloop::robot::detail
