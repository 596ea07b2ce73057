#pragma once
/// @file placement.hpp
/// Where a released object comes to rest. The simulator asks this narrow interface whenever the
/// gripper lets go of an object (deposit in a deploy slot, place at a target); the default keeps
/// the released pose, a Bullet-backed model simulates the object settling under gravity.
///
/// Conventions: world frame, metres, seconds, kilograms; z is up and gravity is -9.81 m/s^2
/// along z. A body's pose is the pose of its shape's frame: the centre of a box, cylinder or
/// sphere, the origin of a convex mesh's vertex list. No Bullet type appears in this header.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robosched/behaviors/pose.hpp"

namespace robosched {

/// Kinds of collision shape a body can have.
enum class ShapeKind { kBox, kCylinder, kSphere, kConvexMesh };

/// A collision shape in the body's own frame. Copyable value; build it with the factories.
struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d box_extents_m = Eigen::Vector3d::Zero();  ///< Box: full extents x, y, z.
  double radius_m = 0.0;                                    ///< Cylinder, sphere: radius.
  double height_m = 0.0;                    ///< Cylinder: full height along the local z axis.
  std::vector<Eigen::Vector3d> vertices_m;  ///< Convex mesh: hull vertices, body frame.

  /// A box with full extents `extents_m` (metres), centred on the body frame.
  static Shape Box(const Eigen::Vector3d& extents_m);
  /// A cylinder of `radius_m` and full `height_m` along local z, centred on the body frame.
  static Shape Cylinder(double radius_m, double height_m);
  /// A sphere of `radius_m` centred on the body frame.
  static Shape Sphere(double radius_m);
  /// The convex hull of `vertices_m` (body frame, at least 4 points not all in one plane).
  static Shape ConvexMesh(std::vector<Eigen::Vector3d> vertices_m);
};

/// Lowest and highest world z of `shape` placed at `pose`, metres: {min_z, max_z}.
std::pair<double, double> ShapeZRange(const Shape& shape, const Pose& pose);

/// A rigid body of the placement world. Copyable value.
struct PhysicsBody {
  std::string id;            ///< Name used in messages.
  Shape shape;               ///< Collision shape in the body frame.
  Pose pose;                 ///< World pose of the body frame.
  double mass_kg = 0.1;      ///< Mass (> 0); used only when the body is dynamic.
  double friction = 0.7;     ///< Coulomb friction coefficient (>= 0), combined by product.
  double restitution = 0.0;  ///< Coefficient of restitution in [0, 1], combined by product.
  bool dynamic = false;      ///< World bodies: moves under gravity and contacts, else static.
};

/// The table: a static box whose top face is at `top_z_m`. Copyable value.
struct TableSpec {
  bool present = true;
  double top_z_m = 0.0;                      ///< Height of the table top, metres.
  Eigen::Vector2d center_xy_m = {0.5, 0.0};  ///< Centre of the top face, metres.
  Eigen::Vector2d size_xy_m = {1.2, 1.6};    ///< Full extents of the top, metres.
  double thickness_m = 0.05;                 ///< Box height below the top, metres.
  double friction = 0.7;
  double restitution = 0.0;
};

/// One placement question: `object` is released at `object.pose` (the gripper's pose at release
/// composed with the grasp, i.e. the held object's world pose) and should come to rest at
/// `target`. The released object is always dynamic; `world` holds the other bodies (deploy-area
/// boxes, other objects), static or dynamic as each one says. Copyable value.
struct PlacementRequest {
  PhysicsBody object;
  Pose target;
  TableSpec table;
  std::vector<PhysicsBody> world;
};

/// How a placement ended. Everything but kStable is an expected, reportable outcome.
enum class PlacementOutcome {
  kStable,      ///< At rest near the target, upright as intended.
  kToppled,     ///< At rest (or still moving) with its up axis tilted beyond the tolerance.
  kSlid,        ///< Came to rest too far from the target horizontally.
  kFellOff,     ///< Fell below the table top or off its support (too far below the target).
  kNotSettled,  ///< Some dynamic body was still moving at the time limit.
};

/// Name of an outcome ("stable", "toppled", "slid", "fell_off", "not_settled").
const char* ToString(PlacementOutcome outcome);

/// The answer to a PlacementRequest. Copyable value.
struct PlacementResult {
  Pose settled;  ///< Final world pose of the released object.
  PlacementOutcome outcome = PlacementOutcome::kStable;
  std::string reason;             ///< Why it is unstable, with figures; empty when stable.
  double settle_time_s = 0.0;     ///< Simulated time until every body was at rest (or the limit).
  int steps = 0;                  ///< Physics steps taken.
  double tilt_rad = 0.0;          ///< Angle between the intended and the final up axis.
  double slide_m = 0.0;           ///< Horizontal distance from target to settled position.
  double drop_m = 0.0;            ///< How far the settled position lies below the target.
  std::vector<Pose> world_poses;  ///< Final poses of `request.world`, same order.

  /// True when the object rests stably at its target.
  bool stable() const { return outcome == PlacementOutcome::kStable; }
};

/// Settles released objects. Not copyable through the base; implementations are immutable (all
/// state of one Settle call is local to it) and the same request gives the same result, bit for
/// bit, in one build.
class PlacementModel {
 public:
  virtual ~PlacementModel() = default;
  /// Checks `request` and returns where the object rests. Throws std::invalid_argument naming
  /// the field ("object.mass_kg", "world[2] ('crate').shape.radius_m", ...) unless: every size
  /// is finite and > 0, a convex mesh has >= 4 finite vertices spanning a volume, mass is > 0
  /// (the object and dynamic world bodies), friction >= 0, restitution in [0, 1], positions are
  /// finite and quaternions finite with norm 1 (within 1e-6), the table's sizes are > 0.
  PlacementResult Settle(const PlacementRequest& request) const;

 protected:
  /// Called with a validated request.
  virtual PlacementResult DoSettle(const PlacementRequest& request) const = 0;
};

/// The default: the object stays where it was released; always stable, zero steps, world
/// bodies unmoved. Stateless.
class KeepPlacementModel final : public PlacementModel {
 protected:
  PlacementResult DoSettle(const PlacementRequest& request) const override;
};

/// Options of BulletPlacementModel, SI units. Copyable value.
struct BulletPlacementOptions {
  double time_step_s = 1.0 / 240.0;       ///< Fixed step; one substep per step.
  double time_limit_s = 2.0;              ///< Give up (kNotSettled) after this much simulated time.
  int solver_iterations = 10;             ///< Sequential-impulse iterations per step.
  double collision_margin_m = 0.0005;     ///< Bullet contact margin of every shape.
  double sleep_linear_m_per_s = 0.005;    ///< A body is at rest below this speed ...
  double sleep_angular_rad_per_s = 0.05;  ///< ... and below this angular speed ...
  double sleep_time_s = 0.05;             ///< ... for this long without a break.
  double max_tilt_rad = 0.1745329251994330;  ///< Topple tolerance on the up axis (10 degrees).
  double max_slide_m = 0.01;  ///< Horizontal distance from the target still counted stable.
  double max_drop_m = 0.01;   ///< Distance below the target before the object "fell off".
  /// The object's frame origin (its centre) this far below the table top: it fell off; the
  /// simulation stops there.
  double below_table_m = 0.002;

  /// Empty when the options are usable, else a message naming the first bad field.
  std::string Validate() const;
};

/// Bullet rigid-body simulation: a fresh btDiscreteDynamicsWorld per request with the table,
/// the world bodies and the released object, stepped with a fixed time step until every
/// dynamic body has been at rest for `sleep_time_s` or `time_limit_s` is reached. Stops early
/// when the object falls below the table top. See docs/physics.md. Copyable; holds only its
/// options, so concurrent Settle calls share no robosched state (Bullet's own globals, such as
/// gContactAddedCallback and gDeactivationTime, are read, never written).
class BulletPlacementModel final : public PlacementModel {
 public:
  /// Throws std::invalid_argument when `options` are not usable.
  explicit BulletPlacementModel(BulletPlacementOptions options = {});
  const BulletPlacementOptions& options() const { return options_; }

 protected:
  PlacementResult DoSettle(const PlacementRequest& request) const override;

 private:
  BulletPlacementOptions options_;
};

/// One deploy slot: where an object rests at the bottom of the slot, how many objects it may
/// hold on top of each other, and the objects already in it (bottom first, current poses).
/// Copyable value.
struct DeploySlot {
  Pose pose;  ///< World pose of an object resting in the empty slot (the DeployArea slot pose).
  /// When set, the bottom object's target is raised or lowered so that its lowest point rests
  /// at this height (metres); use it when objects of different sizes share a slot.
  std::optional<double> surface_z_m;
  int max_stack = 1;  ///< Objects the slot may hold (1: no stacking). Must be >= 1.
  std::vector<PhysicsBody> occupants;  ///< Already deposited, bottom first.
};

/// Which slot to deposit `object` in. `object.pose` is ignored: the target is the slot pose
/// (empty slot) or the slot pose raised onto the top occupant, and the object is released
/// `release_height_m` above it. Every slot's occupants join `world` in the simulation (static
/// or dynamic as each says). Copyable value.
struct DeployRequest {
  std::vector<DeploySlot> slots;
  PhysicsBody object;
  TableSpec table;
  std::vector<PhysicsBody> world;   ///< Other bodies (deploy-area boxes, scene objects).
  double release_height_m = 0.002;  ///< Gap between the target and the release pose, metres.
};

/// The chosen slot, or none. Copyable value.
struct DeployChoice {
  bool found = false;
  int slot = -1;              ///< Index into DeployRequest::slots; -1 when none.
  int level = 0;              ///< Stack level (0: bottom of the slot).
  Pose target;                ///< Intended pose in the chosen slot.
  PlacementResult placement;  ///< The model's answer for the chosen slot.
  std::string reason;         ///< When not found: "no stable slot: ..." with one note per slot.
};

/// Picks the first slot, in slot order, that has room (occupants < max_stack) and where
/// `model` says the object rests stably; the model is asked once per slot with room, in order,
/// and the search stops at the first stable one. Throws std::invalid_argument naming the field
/// ("slots[1].max_stack", "slots[0].occupants[2] ('c2').mass_kg", ...) on bad input.
DeployChoice ChooseDeploySlot(const PlacementModel& model, const DeployRequest& request);

}  // namespace robosched
