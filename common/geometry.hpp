#pragma once
/// Plain geometry types shared by every stage: Eigen at every boundary, metres throughout.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace mineloop {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

/// A simple polygon in the plan, vertices counter-clockwise, not closed (last != first). [m]
using Polygon2 = std::vector<Vec2>;

/// Signed area of a polygon, positive when counter-clockwise. [m^2]
double signedArea(const Polygon2& polygon);

/// Euclidean distance from p to the segment a-b. [m]
double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b);

/// Distance from p to the closed outline of a polygon. [m]
double distanceToOutline(const Vec2& p, const Polygon2& polygon);

/// Heading of a rotation's x axis in the plan [rad]: the yaw of a vehicle or sensor pose.
double yawOf(const Eigen::Matrix3d& R);

/// Roll, pitch, yaw (ZYX) of a rotation [rad].
Eigen::Vector3d rpy(const Eigen::Matrix3d& R);

/// The pose of a translation and roll, pitch, yaw (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)), the
/// inverse of rpy() [m, rad].
Eigen::Isometry3d poseFromXyzRpy(double x, double y, double z, double roll, double pitch,
                                 double yaw);

/// Even-odd point-in-polygon test.
bool contains(const Polygon2& polygon, const Vec2& p);

/// What a triangle of the mine mesh is: lets sensors report what a beam hit.
enum class SurfaceLabel : std::uint8_t { kFloor = 0, kRoof = 1, kRib = 2, kClutter = 3 };

/// An indexed triangle mesh. Triangles are ordered so that normals point out of the void
/// (into the rock): the mesh is the closed boundary of the open workings.
struct TriMesh {
  std::vector<Eigen::Vector3d> vertices;     ///< [m]
  std::vector<Eigen::Vector3i> triangles;    ///< indices into vertices
  std::vector<SurfaceLabel> labels;          ///< one per triangle
};

}  // namespace mineloop
