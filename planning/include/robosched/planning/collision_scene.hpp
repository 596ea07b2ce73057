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
/// Lipschitz bound (Schwarzer, Saha, Latombe, IEEE T-RO 2005): a free result is exact (no
/// penetration anywhere on the segment), a collision result is conservative (the robot came
/// within `motion_clearance_m` of something). The bound, the analytic shape-distance bound
/// it steps with, and their proofs: docs/planning.md, "Continuous collision checking".
///
/// Discrete checks walk the checked pairs directly (each culled by its bodies' boxes) in a
/// small workcell and go through an FCL broadphase manager of the obstacles in a large one
/// (CollisionSceneOptions); contacts are reported in the check order below, not in the order
/// a manager finds them.
///
/// Thread safety: queries are const but use scratch space inside the scene (the link poses
/// of RobotModel::ForwardKinematics, the broadphase managers); use one scene per thread (copies are
/// cheap: geometry is shared, immutable).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosched/planning/allowed_collision_matrix.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/planning/shape_distance.hpp"

namespace robosched::planning {

/// How the discrete checks find the body pairs whose boxes overlap: an FCL broadphase
/// manager, or none. Results do not depend on it, only speed
/// (benchmarks/planning/collision_bench.cpp measures them; docs/planning.md).
enum class Broadphase {
  kDynamicAabbTree,       ///< fcl::DynamicAABBTreeCollisionManager.
  kDynamicAabbTreeArray,  ///< fcl::DynamicAABBTreeCollisionManager_Array.
  kSweepAndPrune,         ///< fcl::SaPCollisionManager.
  kIntervalTree,          ///< fcl::IntervalTreeCollisionManager.
  kBruteForce,            ///< fcl::NaiveCollisionManager (every pair of shapes).
  kPairList,              ///< No manager: every checked pair in check order, box test first.
  /// kPairList up to kPairListMaxObstacles obstacles, kDynamicAabbTree above (obstacles);
  /// kPairList for the self pairs (their number is the robot's).
  kAuto,
};

/// Largest obstacle count for which Broadphase::kAuto walks the pair list: where it and the
/// dynamic AABB tree cost the same for the LWR 4 over a table and small objects
/// (BM_FullRobotCheckObstacles in benchmarks/planning/collision_bench.cpp; docs/planning.md).
inline constexpr int kPairListMaxObstacles = 8;

/// Options fixed at construction.
struct CollisionSceneOptions {
  /// Resolution of the continuous check: a motion is reported colliding where the robot
  /// comes closer than this to anything it is checked against. > 0.
  double motion_clearance_m = 0.001;
  /// Robot bodies against the obstacles: a manager of the obstacles (rebuilt when the scene
  /// changes) queried with each robot body, or the pair list.
  Broadphase broadphase = Broadphase::kAuto;
  /// The robot's bodies among themselves: a manager refitted per query, or the pair list.
  Broadphase self_broadphase = Broadphase::kAuto;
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
  /// Adds every explicit pair of `pairs` (e.g. read from a robot's SRDF), by name.
  void AllowCollisions(const AllowedCollisionMatrix& pairs);
  /// The matrix over every body name the scene has seen: default pairs (adjacent links, the
  /// tool, static links on tables, the held object) and explicit ones.
  const AllowedCollisionMatrix& allowed_collisions() const;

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
