#pragma once
/// The GVD of the detection grid (robot/node_detection.hpp, steps 3 and 4): the skeleton of
/// the known free space and its meet points. Internal to the robot library.
#include <Eigen/Core>
#include <vector>

#include "robot/detection_grid.hpp"

namespace mineloop::robot::detection {

/// Step 3: known free cells with at least `min_clearance` [m] whose neighbour's nearest
/// obstacle point lies more than `angle_deg` away in direction, seen from the cell
/// (robot/README.md, GVD notes: the corners of one body make no branch).
std::vector<char> gvdSkeleton(const Grid& g, const Occupancy& occ, const FeatureTransform& ft,
                              double min_clearance, double angle_deg);

/// Headings [rad] of the skeleton runs crossing the circle of radius `rho` [m] round `centre`,
/// in the order met counter-clockwise from a gap; none when the whole circle is skeleton.
std::vector<double> skeletonCrossings(const Grid& g, const std::vector<char>& skeleton,
                                      const Eigen::Vector2d& centre, double rho);

/// A GVD vertex: where three or more obstacle directions meet [m], and its clearance [m].
struct MeetPoint {
  Eigen::Vector2d p;
  double r;
};

/// Step 4: the meet points within `search_radius` [m] of `query`: skeleton cells with three or
/// more obstacle directions (`gap_deg` apart) among the nearest points of their 5 x 5
/// neighbourhood, cells within two cells of each other one point; kept only where at least
/// three skeleton branches cross a circle of `branch_check_radius` [m] round it, unless none
/// is. `cells` receives the meet cells.
std::vector<MeetPoint> meetPoints(const Grid& g, const FeatureTransform& ft,
                                  const std::vector<char>& skeleton, const Eigen::Vector2d& query,
                                  const NodeDetectionSettings& s, std::vector<int>& cells);

}  // namespace mineloop::robot::detection
