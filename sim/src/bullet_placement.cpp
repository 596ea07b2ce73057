// Bullet-backed placement model. Bullet is linked PRIVATE to robosched_sim, built with
// BT_USE_DOUBLE_PRECISION against Debian's *-float64 libraries (see sim/physics.cmake); no
// Bullet type leaves this file.

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "robosched/sim/placement.hpp"

static_assert(sizeof(btScalar) == sizeof(double),
              "robosched links Bullet's double-precision libraries: build with "
              "BT_USE_DOUBLE_PRECISION");

namespace robosched {
namespace {

constexpr double kGravity_m_per_s2 = 9.81;
constexpr double kRadToDeg = 57.295779513082323;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

btTransform ToBt(const Pose& p) {
  const Eigen::Quaterniond q = p.orientation.normalized();
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(p.position));
}

Pose FromBt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Pose p;
  p.position = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  p.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  return p;
}

/// One freshly built Bullet world; owns everything it creates and tears it down in order.
class World {
 public:
  explicit World(const BulletPlacementOptions& o) : options_(o), config_(SmallPools()) {
    dispatcher_ = std::make_unique<btCollisionDispatcher>(&config_);
    world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), &broadphase_, &solver_,
                                                       &config_);
    world_->setGravity(btVector3(0.0, 0.0, -kGravity_m_per_s2));
    btContactSolverInfo& info = world_->getSolverInfo();
    info.m_numIterations = o.solver_iterations;
    info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;  // Fixed constraint order: determinism.
  }
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World() {
    for (auto it = bodies_.rbegin(); it != bodies_.rend(); ++it) world_->removeRigidBody(it->get());
  }

  /// Adds a body with `shape` at `pose`; mass 0 makes it static.
  btRigidBody* Add(std::unique_ptr<btCollisionShape> shape, const Pose& pose, double mass_kg,
                   double friction, double restitution) {
    // A sphere's margin is its radius; every other shape gets the small contact margin.
    if (shape->getShapeType() != SPHERE_SHAPE_PROXYTYPE)
      shape->setMargin(options_.collision_margin_m);
    btVector3 inertia(0.0, 0.0, 0.0);
    if (mass_kg > 0.0) shape->calculateLocalInertia(mass_kg, inertia);
    btRigidBody::btRigidBodyConstructionInfo ci(mass_kg, nullptr, shape.get(), inertia);
    ci.m_startWorldTransform = ToBt(pose);
    ci.m_friction = friction;
    ci.m_restitution = restitution;
    auto body = std::make_unique<btRigidBody>(ci);
    if (mass_kg > 0.0) body->setActivationState(DISABLE_DEACTIVATION);  // Rest is judged here.
    world_->addRigidBody(body.get());
    shapes_.push_back(std::move(shape));
    bodies_.push_back(std::move(body));
    return bodies_.back().get();
  }

  void Step() { world_->stepSimulation(options_.time_step_s, 0); }  // Exactly one step of dt.

 private:
  static btDefaultCollisionConstructionInfo SmallPools() {
    // The defaults preallocate (and touch) 4096-entry pools, megabytes per world.
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 64;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 64;
    return info;
  }

  const BulletPlacementOptions& options_;
  btDefaultCollisionConfiguration config_;
  btDbvtBroadphase broadphase_;
  btSequentialImpulseConstraintSolver solver_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
};

std::unique_ptr<btCollisionShape> MakeShape(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::kBox:
      return std::make_unique<btBoxShape>(ToBt(0.5 * s.box_extents_m));
    case ShapeKind::kCylinder:
      return std::make_unique<btCylinderShapeZ>(
          btVector3(s.radius_m, s.radius_m, 0.5 * s.height_m));
    case ShapeKind::kSphere:
      return std::make_unique<btSphereShape>(s.radius_m);
    case ShapeKind::kConvexMesh: {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const auto& v : s.vertices_m) hull->addPoint(ToBt(v), false);
      hull->recalcLocalAabb();
      return hull;
    }
  }
  throw std::invalid_argument("placement: unknown shape kind");
}

bool AtRest(const btRigidBody& b, double v_max, double w_max) {
  return b.getLinearVelocity().length2() <= v_max * v_max &&
         b.getAngularVelocity().length2() <= w_max * w_max;
}

}  // namespace

BulletPlacementModel::BulletPlacementModel(BulletPlacementOptions options) : options_(options) {
  const std::string error = options_.Validate();
  if (!error.empty()) throw std::invalid_argument("BulletPlacementOptions: " + error);
}

PlacementResult BulletPlacementModel::DoSettle(const PlacementRequest& request) const {
  const BulletPlacementOptions& o = options_;
  World world(o);

  const TableSpec& t = request.table;
  if (t.present) {
    Pose table;
    table.position =
        Eigen::Vector3d(t.center_xy_m.x(), t.center_xy_m.y(), t.top_z_m - 0.5 * t.thickness_m);
    world.Add(MakeShape(Shape::Box({t.size_xy_m.x(), t.size_xy_m.y(), t.thickness_m})), table, 0.0,
              t.friction, t.restitution);
  }
  std::vector<btRigidBody*> others;
  std::vector<btRigidBody*> dynamic;
  others.reserve(request.world.size());
  for (const PhysicsBody& b : request.world) {
    btRigidBody* body = world.Add(MakeShape(b.shape), b.pose, b.dynamic ? b.mass_kg : 0.0,
                                  b.friction, b.restitution);
    others.push_back(body);
    if (b.dynamic) dynamic.push_back(body);
  }
  const PhysicsBody& obj = request.object;
  btRigidBody* object =
      world.Add(MakeShape(obj.shape), obj.pose, obj.mass_kg, obj.friction, obj.restitution);
  dynamic.push_back(object);

  // Step until every dynamic body has been at rest for sleep_time_s, the object falls below
  // the table top, or the time limit.
  const int max_steps = static_cast<int>(std::ceil(o.time_limit_s / o.time_step_s - 1e-9));
  const int rest_steps = static_cast<int>(std::ceil(o.sleep_time_s / o.time_step_s - 1e-9));
  int steps = 0;
  int resting = 0;
  bool settled = false;
  bool below_table = false;
  while (steps < max_steps) {
    world.Step();
    ++steps;
    // The centre below the table top: it cannot be resting on the table (a fast impact may
    // push a corner a few millimetres into the top for a step, so corners do not count).
    if (t.present && object->getWorldTransform().getOrigin().z() < t.top_z_m - o.below_table_m) {
      below_table = true;
      break;
    }
    bool all = true;
    for (const btRigidBody* b : dynamic) {
      if (!AtRest(*b, o.sleep_linear_m_per_s, o.sleep_angular_rad_per_s)) {
        all = false;
        break;
      }
    }
    resting = all ? resting + 1 : 0;
    if (resting >= rest_steps && resting > 0) {
      settled = true;
      break;
    }
  }

  PlacementResult r;
  r.settled = FromBt(object->getWorldTransform());
  r.steps = steps;
  r.settle_time_s = steps * o.time_step_s;
  r.world_poses.reserve(others.size());
  for (const btRigidBody* b : others) r.world_poses.push_back(FromBt(b->getWorldTransform()));

  const Eigen::Vector3d up_local =
      request.target.orientation.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up = r.settled.orientation * up_local;
  r.tilt_rad = std::acos(std::clamp(up.z(), -1.0, 1.0));
  r.slide_m = (r.settled.position - request.target.position).head<2>().norm();
  r.drop_m = request.target.position.z() - r.settled.position.z();

  if (below_table) {
    r.outcome = PlacementOutcome::kFellOff;
    r.reason = fmt::format(
        "fell below the table top (z = {:.4f} m) after {:.3f} s, {:.4f} m from "
        "the target horizontally",
        t.top_z_m, r.settle_time_s, r.slide_m);
  } else if (r.tilt_rad > o.max_tilt_rad) {
    r.outcome = PlacementOutcome::kToppled;
    r.reason = fmt::format("up axis tilted {:.1f} deg (tolerance {:.1f} deg)",
                           r.tilt_rad * kRadToDeg, o.max_tilt_rad * kRadToDeg);
  } else if (r.drop_m > o.max_drop_m) {
    r.outcome = PlacementOutcome::kFellOff;
    r.reason = fmt::format(
        "came to rest {:.4f} m below the target (tolerance {:.4f} m): fell off "
        "its support",
        r.drop_m, o.max_drop_m);
  } else if (r.slide_m > o.max_slide_m) {
    r.outcome = PlacementOutcome::kSlid;
    r.reason =
        fmt::format("slid {:.4f} m from the target (tolerance {:.4f} m)", r.slide_m, o.max_slide_m);
  } else if (!settled) {
    r.outcome = PlacementOutcome::kNotSettled;
    r.reason = fmt::format("still moving after the time limit of {:.3f} s", o.time_limit_s);
  }
  return r;
}

}  // namespace robosched
