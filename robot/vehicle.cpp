#include "robot/vehicle.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.hpp"

namespace mineloop::robot {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kConnectionZ = -0.2;  ///< wheel attachment below the chassis centre [m]
constexpr double kGravity = 9.81;      ///< [m/s^2]

btVector3 bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}

}  // namespace

struct Vehicle::Impl {
  VehicleSettings s;
  double ground_offset = 0.0;  ///< chassis centre above the ground at rest [m]
  double t = 0.0;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btTriangleMesh triangles;
  std::unique_ptr<btBvhTriangleMeshShape> mine_shape;
  std::unique_ptr<btRigidBody> mine_body;
  std::unique_ptr<btBoxShape> chassis_shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> chassis;
  std::unique_ptr<btDefaultVehicleRaycaster> raycaster;
  std::unique_ptr<btRaycastVehicle> vehicle;

  ~Impl() {
    // Bullet wants the vehicle and the bodies out of the world before it goes (trap 7).
    if (vehicle) world.removeVehicle(vehicle.get());
    if (chassis) world.removeRigidBody(chassis.get());
    if (mine_body) world.removeRigidBody(mine_body.get());
  }
};

Vehicle::Vehicle(const TriMesh& mesh, const Eigen::Isometry3d& T_world_start,
                 const VehicleSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.s = settings;
  const VehicleSettings& s = m.s;
  m.world.setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravity)));
  for (const auto& tri : mesh.triangles) {
    m.triangles.addTriangle(bt(mesh.vertices[tri[0]]), bt(mesh.vertices[tri[1]]),
                            bt(mesh.vertices[tri[2]]));
  }
  m.mine_shape = std::make_unique<btBvhTriangleMeshShape>(&m.triangles, true);
  m.mine_body = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0.0f, nullptr, m.mine_shape.get()));
  m.world.addRigidBody(m.mine_body.get());

  // The floor under the start point: the lowest surface the vertical line crosses.
  const Eigen::Vector3d p = T_world_start.translation();
  double zmax = -1e30;
  for (const auto& v : mesh.vertices) zmax = std::max(zmax, v.z());
  btCollisionWorld::AllHitsRayResultCallback down(bt({p.x(), p.y(), zmax + 1.0}),
                                                  bt({p.x(), p.y(), -1e4}));
  m.world.rayTest(down.m_rayFromWorld, down.m_rayToWorld, down);
  if (!down.hasHit()) throw InputError("the vehicle's start point is outside the mine");
  double floor_z = 1e30;
  for (int k = 0; k < down.m_hitPointWorld.size(); ++k) {
    floor_z = std::min(floor_z, static_cast<double>(down.m_hitPointWorld[k].z()));
  }

  // Static compression of each spring: 4 k x m = m g (Bullet scales stiffness by chassis mass).
  const double compression = kGravity / (4.0 * s.suspension_stiffness);
  m.ground_offset = -kConnectionZ + (s.suspension_rest - compression) + s.wheel_radius;
  m.chassis_shape =
      std::make_unique<btBoxShape>(bt({0.5 * s.length, 0.5 * s.width, 0.5 * s.chassis_height}));
  btTransform start;
  start.setIdentity();
  start.setRotation(
      btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(yawOf(T_world_start.linear()))));
  start.setOrigin(bt({p.x(), p.y(), floor_z + m.ground_offset + 0.02}));
  m.motion = std::make_unique<btDefaultMotionState>(start);
  btVector3 inertia(0, 0, 0);
  m.chassis_shape->calculateLocalInertia(static_cast<btScalar>(s.mass), inertia);
  m.chassis = std::make_unique<btRigidBody>(btRigidBody::btRigidBodyConstructionInfo(
      static_cast<btScalar>(s.mass), m.motion.get(), m.chassis_shape.get(), inertia));
  m.chassis->setActivationState(DISABLE_DEACTIVATION);
  m.world.addRigidBody(m.chassis.get());

  btRaycastVehicle::btVehicleTuning tuning;
  tuning.m_suspensionStiffness = static_cast<btScalar>(s.suspension_stiffness);
  // Per kg as well: about 0.6 of critical damping for the four springs together.
  const double omega = std::sqrt(4.0 * s.suspension_stiffness);
  tuning.m_suspensionCompression = static_cast<btScalar>(0.5 * omega);
  tuning.m_suspensionDamping = static_cast<btScalar>(0.6 * omega);
  tuning.m_frictionSlip = 1.2f;
  tuning.m_maxSuspensionForce = static_cast<btScalar>(4.0 * s.mass * kGravity);
  tuning.m_maxSuspensionTravelCm = static_cast<btScalar>(100.0 * s.suspension_rest);
  m.raycaster = std::make_unique<btDefaultVehicleRaycaster>(&m.world);
  m.vehicle = std::make_unique<btRaycastVehicle>(tuning, m.chassis.get(), m.raycaster.get());
  m.vehicle->setCoordinateSystem(1, 2, 0);  // right = y, up = z, forward = x (trap 7)
  m.world.addVehicle(m.vehicle.get());
  const btVector3 down_dir(0, 0, -1), axle(0, -1, 0);
  for (int k = 0; k < 4; ++k) {
    const bool front = k < 2;
    const double x = (front ? 0.5 : -0.5) * s.wheelbase, y = (k % 2 == 0 ? 0.5 : -0.5) * s.track;
    btWheelInfo& w = m.vehicle->addWheel(bt({x, y, kConnectionZ}), down_dir, axle,
                                         static_cast<btScalar>(s.suspension_rest),
                                         static_cast<btScalar>(s.wheel_radius), tuning, front);
    w.m_rollInfluence = 0.1f;
  }
  m.vehicle->resetSuspension();
}

Vehicle::~Vehicle() = default;

const VehicleSettings& Vehicle::settings() const {
  return impl_->s;
}
double Vehicle::time() const {
  return impl_->t;
}

double Vehicle::curvature(double steer) const {
  const double delta = std::clamp(steer, -1.0, 1.0) * impl_->s.max_steer_deg * kDeg;
  return 2.0 * std::tan(delta) / impl_->s.wheelbase;
}

VehicleStep Vehicle::step(double steer, double throttle, double brake) {
  Impl& m = *impl_;
  const VehicleSettings& s = m.s;
  // Skid-free four-wheel steering: the turning centre lies on the lateral line through the
  // chassis centre, at R = 1 / kappa; each wheel points perpendicular to its radius.
  const double kappa = curvature(steer);
  for (int k = 0; k < 4; ++k) {
    const double x = (k < 2 ? 0.5 : -0.5) * s.wheelbase, y = (k % 2 == 0 ? 0.5 : -0.5) * s.track;
    const double angle = std::abs(kappa) < 1e-9 ? 0.0 : std::atan2(x * kappa, 1.0 - y * kappa);
    m.vehicle->setSteeringValue(static_cast<btScalar>(angle), k);
    m.vehicle->applyEngineForce(
        static_cast<btScalar>(std::clamp(throttle, -1.0, 1.0) * s.max_engine_force), k);
    m.vehicle->setBrake(static_cast<btScalar>(std::clamp(brake, 0.0, 1.0) * s.max_brake), k);
  }
  m.world.stepSimulation(static_cast<btScalar>(s.step), 0);
  m.t += s.step;
  VehicleStep out;
  for (int k = 0; k < 4; ++k) {
    const btWheelInfo& w = m.vehicle->getWheelInfo(k);
    out.wheel_distance += 0.25 * w.m_deltaRotation * w.m_wheelsRadius;
    out.wheels_in_contact += w.m_raycastInfo.m_isInContact ? 1 : 0;
  }
  const btTransform& T = m.chassis->getCenterOfMassTransform();
  out.yaw_rate = m.chassis->getAngularVelocity().dot(T.getBasis().getColumn(2));
  return out;
}

Eigen::Isometry3d Vehicle::pose() const {
  const btTransform& T = impl_->chassis->getCenterOfMassTransform();
  Eigen::Isometry3d T_world_chassis = Eigen::Isometry3d::Identity();
  const btMatrix3x3& R = T.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T_world_chassis.linear()(r, c) = R[r][c];
  }
  T_world_chassis.translation() =
      Eigen::Vector3d(T.getOrigin().x(), T.getOrigin().y(), T.getOrigin().z());
  return T_world_chassis * Eigen::Translation3d(0.0, 0.0, -impl_->ground_offset);
}

double Vehicle::speed() const {
  const btTransform& T = impl_->chassis->getCenterOfMassTransform();
  return impl_->chassis->getLinearVelocity().dot(T.getBasis().getColumn(0));
}

}  // namespace mineloop::robot
