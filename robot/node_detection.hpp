#pragma once
/// Node detection on the robot's 2D local map (the paper, Sec. 2.4 and 3): the GVD node of
/// the intersection, its Voronoi radius and its degree, from sensed points only.
///
/// Method (robot/README.md says why): an occupancy grid with ray-traced free space; the exact
/// Euclidean feature transform of the occupied cells (Felzenszwalb & Huttenlocher 2012, with
/// the nearest occupied cell tracked); a skeleton of the known free space kept only where the
/// two nearest obstacle points lie in clearly different directions (the GVD of bodies, not
/// the medial axis with a branch into every corner); meet points where three or more such
/// directions meet; meet points with overlapping clearance disks merged into one node, as the
/// truth topology does; the degree is the number of GVD branches crossing a circle around it.
#include <Eigen/Core>
#include <vector>

namespace mineloop::robot {

/// One horizontal scan placed in the local map's frame: where the laser was, what it hit.
struct ScanSlice {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< [m]
  std::vector<Eigen::Vector2d> points;               ///< returns [m]
  /// Where beams without a return end at the laser's maximum range [m]. They clear free
  /// space up to the first cell where something was sensed: down a corridor longer than
  /// the range, nothing else would.
  std::vector<Eigen::Vector2d> misses;
};

struct LocalMap2d {
  std::vector<ScanSlice> scans;
  std::size_t size() const;                     ///< number of points
  std::vector<Eigen::Vector2d> points() const;  ///< all returns, scan after scan
};

struct NodeDetectionSettings {
  double resolution = 0.05;     ///< [m] grid cell
  double half_extent = 14.0;    ///< [m] the grid spans the query +- this
  double occupied_ratio = 0.3;  ///< a cell is occupied if hits >= this * (hits + passes)
  double min_clearance = 0.6;   ///< [m] no GVD where the vehicle could not go
  double skeleton_angle_deg =
      100.0;  ///< nearest obstacle points at least this far apart, seen from the cell
  double direction_gap_deg = 60.0;  ///< obstacle directions closer than this are one obstacle
  double search_radius = 6.0;       ///< [m] the node is looked for this close to the query
  double circle_factor = 1.25;   ///< degree circle radius = this * node radius (+ cluster spread)
  double branch_check_radius = 0.6;  ///< [m] a meet point needs 3 skeleton branches this far out
  double coverage_range = 30.0;  ///< [m] returns counted for angular coverage (max range)
  int coverage_bins = 72;        ///< 5 deg bins
  bool keep_grid = false;        ///< return the classified grid (for pictures and debugging)
};

/// The grid detection worked on, one byte per cell, row after row from `origin` (the corner
/// of cell 0): what each cell was classified as.
struct DetectionGrid {
  enum Cell : unsigned char { kUnknown = 0, kFree = 1, kOccupied = 2, kSkeleton = 3, kMeet = 4 };
  int width = 0, height = 0;
  double resolution = 0.0;                           ///< [m]
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< [m]
  std::vector<unsigned char> cells;
};

struct NodeDetection {
  bool found = false;  ///< false: no GVD near the query (nothing sensed)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< the node in the map frame [m]
  double radius = 0.0;           ///< Voronoi radius: clearance at the node [m]
  int degree = 0;                ///< GVD branches leaving the node
  int meet_points = 0;           ///< GVD vertices merged into the node (0 for degree <= 2)
  std::vector<double> headings;  ///< direction of each branch at the circle [rad], ascending
  double coverage = 0.0;         ///< fraction of angular bins around the node with returns
  double circle_radius = 0.0;    ///< [m] innermost degree circle
  DetectionGrid grid;            ///< filled when NodeDetectionSettings::keep_grid
};

/// Detects the node nearest `query` (e.g. where the robot stopped) in the local map.
NodeDetection detectNode(const LocalMap2d& map, const Eigen::Vector2d& query,
                         const NodeDetectionSettings& settings = {});

/// Fraction of `bins` equal angular sectors around `centre` holding a point within `range`.
double angularCoverage(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                       double range, int bins);

}  // namespace mineloop::robot
