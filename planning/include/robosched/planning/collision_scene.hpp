#pragma once
/// @file collision_scene.hpp
/// Collision checking of a robot against a static workcell and itself (FCL behind a pimpl).
///
/// Bodies and their names:
/// * robot links with collision geometry: the URDF link name (all shapes of a link form one
///   body);
/// * the gripper shapes of RobotModel::tool(): `tool` (a gripper modelled as URDF links keeps
///   its link names);
/// * the object held in the gripper (AttachObject): its id;
/// * static obstacles (table, objects, deploy areas, user boxes): their ids.
/// Names are unique across all of them.
///
/// Allowed collisions (pairs never checked): RobotModel::AdjacentLinkPairs(); `tool` with its
/// attach link and that link's neighbours; robot links that never move (no movable joint
/// between them and the root) with a table added by AddTable; the held object with `tool`,
/// with the links rigidly fixed to the tool link (the gripper links), and with the bodies
/// named on attach; and every pair given to AllowCollision (by name, also for
/// obstacles added later).
///
/// Continuous checks (CheckMotion, CheckPath) use conservative advancement with a per-body
/// Lipschitz bound (Schwarzer, Saha, Latombe, "Adaptive dynamic collision checking for single
/// and multiple articulated robots in complex environments", IEEE T-RO 2005):
///
/// Claim. Along a straight joint-space segment q(s) = q0 + s (q1 - q0), s in [0, 1], no point
/// of body b moves farther than D_b * |s' - s| between s and s', with
///     D_b = sum_j |q1_j - q0_j| R_bj,
/// where j runs over the movable joints between b and the root, R_bj = 1 for a prismatic
/// joint j, and for a revolute joint j
///     R_bj = |g_b| + sum_i |t_i| (+ max(|lower_i|, |upper_i|) for prismatic joints i),
/// i running over the joints after j on the chain to b's link, t_i the translation of joint
/// i's origin in its parent link, |g_b| the largest distance of b's geometry from its link
/// origin.
/// Proof. A point p of b has velocity sum_j qdot_j w_j x (p - o_j) (revolute j; axis w_j
/// through o_j) plus sum_j qdot_j a_j (prismatic j). |w_j x (p - o_j)| <= |p - o_j|, and
/// |p - o_j| <= R_bj by the triangle inequality along the chain (rotations keep lengths). On
/// the segment qdot = q1 - q0 is constant, so |dp/ds| <= D_b; integrate over [s, s'].
///
/// For two robot bodies a, b the joints above their deepest common ancestor link move both
/// rigidly, which keeps their distance; so their distance changes by at most D_ab |s' - s|,
/// D_ab summing |q1_j - q0_j| R_aj over the joints that move a but not b, and R_bj over those
/// that move b but not a (the claim, applied in the common ancestor's frame).
/// Hence if at sample s every checked pair has distance >= d, no pair can touch before
/// s + d / D (D = D_b against an obstacle, D_ab for a self pair); any lower bound d of the
/// distance will do. The check steps to the smallest such s over all pairs. Per pair of
/// shapes it uses the gap between axis-aligned bounding boxes for far pairs (> 5 cm), the
/// analytic bound below for near ones, and the exact FCL distance where that bound is below
/// `motion_clearance_m` (the resolution). It reports a collision at the first sample where
/// some pair's exact distance is below the resolution, so every step is at least
/// motion_clearance_m / max D and the check ends. A free result is therefore exact (no
/// penetration anywhere on the segment, not only at samples); a collision result is
/// conservative: the robot came within motion_clearance_m of something.
///
/// Analytic lower bound (ShapeDistanceLowerBound). Claim: for shapes A, B the value
///     L = max(L_obb, L_capA, L_capB, L_cap2) - 1e-9 m
/// never exceeds dist(A, B) = min |x - y| over x in A, y in B. The terms:
/// * L_obb: each shape lies in its oriented bounding box O_A, O_B (the box itself; a
///   cylinder's box 2r x 2r x l; a mesh's local bounding box). For a unit vector u,
///     L_u = |u . (c_B - c_A)| - sum_i hA_i |u . a_i| - sum_i hB_i |u . b_i|
///   (box centres c, half sizes h, axes a_i, b_i) is the gap between the intervals that O_A
///   and O_B project to on u. Projection is 1-Lipschitz (|u . (x - y)| <= |x - y|), so every
///   x in O_A, y in O_B has |x - y| >= L_u. L_obb is the largest L_u over the face normals
///   of both boxes and (box against box) the 9 normalized edge cross products; a subset of
///   axes still gives a lower bound. Skipped next to a sphere (dominated by L_cap).
/// * L_capA (A a cylinder of radius r and length l, or a sphere, l = 0): every point of A is
///   within r of its axis segment S_A (length l; a cylinder point at height z in [-l/2, l/2]
///   is at radial distance <= r from the axis point at z), so A lies in the capsule
///   S_A + ball(r). For x in A pick p in S_A with |x - p| <= r; then for y in O_B,
///   |x - y| >= |p - y| - r >= dist(S_A, O_B) - r. dist(S_A, O_B) is computed exactly: in the
///   box frame the squared distance of the segment point u(t) = u0 + t e, t in [0, 1], is
///   g(t) = sum_i max(0, |u_i(t)| - h_i)^2, convex and a fixed quadratic between the at most
///   6 parameters where u_i(t) = +-h_i; its minimum is the smallest of the minima of these
///   quadratics on their intervals. L_capB likewise.
/// * L_cap2 (both capsules): |x - y| >= |p - q| - rA - rB >= dist(S_A, S_B) - rA - rB, with
///   the exact segment-segment distance (minimum of a convex quadratic over [0, 1]^2,
///   Ericson, Real-Time Collision Detection 5.1.9).
/// The 1e-9 m margin covers floating-point rounding of these few dozen operations (the
/// inputs are metre-sized; FCL's own GJK tolerance is 1e-6 m). Each term is a lower bound, so
/// their maximum is one. For sphere-sphere and sphere-box pairs L is the exact distance; a
/// unit test checks L <= the FCL distance on thousands of random shape pairs.
///
/// Broadphase: world-frame axis-aligned boxes of every shape, from its local bounding box;
/// FCL narrowphase only for pairs whose boxes overlap.
///
/// Thread safety: queries are const but use scratch space inside the scene; use one scene
/// per thread (copies are cheap: geometry is shared, immutable).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

/// Bad scene input (duplicate or unknown id, bad shape) or a start state in collision.
struct CollisionSceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Shape helpers. The pose is the shape's frame (box centre; cylinder centre, axis along z).
Geometry BoxShape(const Eigen::Vector3d& size_m,
                  const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry CylinderShape(double radius_m, double length_m,
                       const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry SphereShape(double radius_m,
                     const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
Geometry MeshShape(std::shared_ptr<const TriangleMesh> mesh,
                   const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

/// Exact distance (FCL) of two shapes, each placed at its `origin`; <= 0 when touching.
double ShapeDistance(const Geometry& a, const Geometry& b);
/// The analytic lower bound of ShapeDistance(a, b) used by the continuous check (see the
/// file comment; meshes count as their bounding box). Never larger than the true distance.
double ShapeDistanceLowerBound(const Geometry& a, const Geometry& b);

/// Options fixed at construction.
struct CollisionSceneOptions {
  /// Resolution of the continuous check: a motion is reported colliding where the robot
  /// comes closer than this to anything it is checked against. > 0.
  double motion_clearance_m = 0.001;
};

/// Result of a single-configuration check.
struct CollisionReport {
  bool collision = false;
  std::string body_a;                ///< Robot side (link, `tool` or the held object).
  std::string body_b;                ///< Obstacle or other robot body.
  double penetration_depth_m = 0.0;  ///< FCL's estimate; 0 for some mesh contacts.
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();  ///< World frame.
};

/// Result of a continuous check along a straight joint-space segment or a joint path.
struct MotionReport {
  bool collision = false;
  int segment = -1;                 ///< CheckPath: first colliding segment (path[i]..path[i+1]).
  double fraction = 1.0;            ///< s in [0, 1] of the first sample within the clearance.
  double last_free_fraction = 1.0;  ///< Last sample s known free (< fraction on collision).
  double path_position = 0.0;       ///< segment + fraction (CheckPath); fraction (CheckMotion).
  std::string body_a, body_b;       ///< The pair that came too close.
  double clearance_m = 0.0;         ///< Its distance there (<= 0: penetrating).
  int samples = 0;                  ///< Configurations evaluated.
};

/// Smallest distance between any checked pair (negative or zero: in contact).
struct ClearanceReport {
  double distance_m = 0.0;
  std::string body_a, body_b;
};

/// A robot in a static workcell. Copyable (deep copy of the scene, shared geometry).
class CollisionScene {
 public:
  /// `base_pose`: the robot's root frame in the world.
  explicit CollisionScene(std::shared_ptr<const RobotModel> robot,
                          const Eigen::Isometry3d& base_pose = Eigen::Isometry3d::Identity(),
                          CollisionSceneOptions options = {});
  ~CollisionScene();
  CollisionScene(const CollisionScene& other);
  CollisionScene& operator=(const CollisionScene& other);
  CollisionScene(CollisionScene&&) noexcept;
  CollisionScene& operator=(CollisionScene&&) noexcept;

  const RobotModel& robot() const;
  const Eigen::Isometry3d& base_pose() const;
  const CollisionSceneOptions& options() const;
  /// Robot body names (links with geometry, `tool`, the held object), in check order.
  std::vector<std::string> robot_body_names() const;

  // --- Obstacles ------------------------------------------------------------------------
  /// Adds a static obstacle; `shape.origin` is its pose in the world. Throws on a duplicate
  /// name or an invalid shape (non-positive sizes, empty mesh).
  void AddObstacle(const std::string& id, const Geometry& shape);
  /// A table: box of `size_m` (x, y, thickness) whose top face is at `top_z` around
  /// `center_xy`; static robot links may touch it.
  void AddTable(const std::string& id, double top_z, const Eigen::Vector3d& size_m,
                const Eigen::Vector2d& center_xy = Eigen::Vector2d::Zero());
  void MoveObstacle(const std::string& id, const Eigen::Isometry3d& pose);
  void RemoveObstacle(const std::string& id);
  bool HasObstacle(const std::string& id) const;
  std::vector<std::string> obstacle_ids() const;  ///< In insertion order.
  const Geometry& obstacle(const std::string& id) const;

  // --- Held object ------------------------------------------------------------------------
  /// Attaches an object to the tool; `shape.origin` is its pose relative to the TCP. It is
  /// checked against everything except `tool` and `ignored_bodies`. Replaces a held object.
  void AttachObject(const std::string& id, const Geometry& shape,
                    const std::vector<std::string>& ignored_bodies = {});
  /// Moves obstacle `id` into the gripper, keeping its world pose at configuration q.
  void AttachObstacle(const std::string& id, const Eigen::VectorXd& q,
                      const std::vector<std::string>& ignored_bodies = {});
  /// Drops the held object (it leaves the scene). No-op without one.
  void DetachObject();
  /// Puts the held object back as a static obstacle at its world pose at configuration q.
  void PlaceHeldObject(const Eigen::VectorXd& q);
  bool has_held_object() const;
  const std::string& held_object_id() const;  ///< Empty without one.

  // --- Allowed collisions -------------------------------------------------------------------
  /// Never check the pair (names of robot bodies or obstacles, order irrelevant).
  void AllowCollision(const std::string& a, const std::string& b);
  /// Removes a pair given to AllowCollision (defaults stay).
  void DisallowCollision(const std::string& a, const std::string& b);
  bool IsCollisionAllowed(const std::string& a, const std::string& b) const;

  // --- Queries ------------------------------------------------------------------------------
  /// Fast yes/no at configuration q (exact geometry).
  bool InCollision(const Eigen::VectorXd& q) const;
  /// The first colliding pair (robot bodies in order, obstacles first, then self pairs).
  CollisionReport CheckState(const Eigen::VectorXd& q) const;
  /// Every colliding pair at q.
  std::vector<CollisionReport> AllContacts(const Eigen::VectorXd& q) const;
  /// Minimum exact distance over all checked pairs (FCL distance).
  ClearanceReport Clearance(const Eigen::VectorXd& q) const;
  /// Continuous check of the straight joint-space segment q0 -> q1 (see the file comment).
  MotionReport CheckMotion(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) const;
  /// Continuous check of a piecewise-linear joint path (one sample: a state check).
  MotionReport CheckPath(const std::vector<Eigen::VectorXd>& path) const;
  /// Throws CollisionSceneError naming every colliding pair when q is in collision, and
  /// when q is outside the joint limits.
  void ValidateStartState(const Eigen::VectorXd& q) const;
  /// D_b of the file comment, maximised over robot bodies: an upper bound (m) on how far
  /// any robot point moves on the segment q0 -> q1.
  double MotionBound(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) const;

  /// Hash of everything that decides query results: robot, base pose, options, obstacles
  /// (by id), held object, allowed pairs. Equal scenes hash equal regardless of build order.
  std::uint64_t GeometryHash() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robosched::planning
