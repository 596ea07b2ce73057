#pragma once
/// @file collision_world.hpp
/// Internal to robosched::planning: the bodies of a collision scene (robot links, the tool,
/// the held object, static obstacles) as FCL objects, which pairs are checked (from the
/// allowed-collision matrix), and the discrete queries through FCL's broadphase managers.
/// The robot's link poses come from RobotModel::ForwardKinematics into a workspace owned
/// here (the model stays const and shared).

#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>

#include <Eigen/Geometry>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "robosched/planning/allowed_collision_matrix.hpp"
#include "robosched/planning/collision_scene.hpp"
#include "shape_bounds.hpp"

namespace robosched::planning::collision {

inline constexpr const char* kToolBody = "tool";

enum class BodyKind { kLink, kTool, kHeld, kObstacle };

/// One body: the shapes driven by one link (or the world), checked as a unit.
struct Body {
  std::string name;
  BodyKind kind = BodyKind::kLink;
  int link = -1;   ///< Driving link (robot bodies).
  int entry = -1;  ///< Its entry in the allowed-collision matrix.
  std::vector<Part> parts;
  std::vector<double> reach;  ///< Per dof: R_bj (docs/planning.md); 0: joint does not move b.
  bool moves = false;
  Geometry source;                   ///< Obstacles and the held object: the shape as given.
  std::vector<std::string> ignored;  ///< Held object: bodies it may touch.
  mutable Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< AABB.

  void UpdateBox() const {
    lo = parts.front().lo;
    hi = parts.front().hi;
    for (const Part& p : parts) {
      lo = lo.cwiseMin(p.lo);
      hi = hi.cwiseMax(p.hi);
    }
  }
};

/// A checked pair: robot body `a` against obstacle `b`, or (self) robot bodies a < b.
struct BodyPair {
  int a = -1, b = -1;
  bool self = false;
  /// Check order: obstacle pairs first, each list by (a, b).
  bool operator<(const BodyPair& o) const {
    return self != o.self ? !self : (a != o.a ? a < o.a : b < o.b);
  }
  bool operator==(const BodyPair& o) const = default;
};

/// The bodies of a scene and its discrete queries. Copyable (geometry shared; the broadphase
/// managers are rebuilt on first use after a copy or a change).
class CollisionWorld {
 public:
  CollisionWorld(std::shared_ptr<const RobotModel> robot, const Eigen::Isometry3d& base,
                 CollisionSceneOptions options);

  // --- Model (the scene edits these, then calls Rebuild) -------------------------------
  std::shared_ptr<const RobotModel> robot;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  CollisionSceneOptions options;
  std::vector<Body> robot_bodies;  ///< Links, then tool, then the held object (if any).
  std::vector<Body> obstacles;
  AllowedCollisionMatrix acm;
  std::set<std::string> tables;  ///< Obstacle ids added by AddTable.
  std::set<int> tool_group;      ///< Links rigidly fixed to the tool link (the gripper).
  // Check lists, from Rebuild.
  std::vector<std::pair<int, int>> obstacle_pairs;  ///< (robot body, obstacle).
  std::vector<std::pair<int, int>> self_pairs;      ///< (robot body, robot body).
  /// Per self pair and dof: bound on the pair's relative speed (PairReach).
  std::vector<std::vector<double>> self_reach;

  int held_index() const {
    return !robot_bodies.empty() && robot_bodies.back().kind == BodyKind::kHeld
               ? static_cast<int>(robot_bodies.size()) - 1
               : -1;
  }
  bool NameTaken(const std::string& name) const;
  int FindObstacle(const std::string& id) const;
  int RequireObstacle(const std::string& id) const;  ///< Throws naming the known ids.
  /// A robot body driven by `link`; each shape with its pose in the link frame.
  Body MakeRobotBody(const std::string& name, BodyKind kind, int link,
                     const std::vector<std::pair<Geometry, Eigen::Isometry3d>>& shapes);
  /// A static obstacle: one part placed in the world.
  Body MakeObstacle(const std::string& id, const Geometry& shape);
  bool Allowed(const Body& a, const Body& b) const { return acm.IsAllowed(a.entry, b.entry); }
  /// Recomputes the check lists; call after any change of bodies or allowed pairs.
  void Rebuild();
  /// An obstacle changed in place (MoveObstacle): the broadphase must be rebuilt.
  void GeometryChanged() { managers_.stale = true; }
  void CheckQ(const Eigen::VectorXd& q) const;  ///< Throws on a wrong size.

  // --- Queries (at the configuration of the last Update) -------------------------------
  /// Places every robot body at q (world frame).
  void Update(const Eigen::VectorXd& q) const;
  bool AnyCollision() const;
  /// Every colliding checked pair, in check order.
  std::vector<BodyPair> CollidingPairs() const;
  /// The deepest contact of a colliding pair (FCL contact query per overlapping part pair).
  CollisionReport Contact(const BodyPair& pair) const;
  /// Minimum exact distance over all checked pairs.
  ClearanceReport Clearance() const;

  const Body& first(const BodyPair& p) const { return robot_bodies[static_cast<std::size_t>(p.a)]; }
  const Body& second(const BodyPair& p) const {
    return (p.self ? robot_bodies : obstacles)[static_cast<std::size_t>(p.b)];
  }

  /// Calls fn(a, b, robot_index, self_index) for every checked pair in check order:
  /// robot_index >= 0 for a robot body against an obstacle, else self_index is the self
  /// pair's index. Stops when fn returns false.
  template <typename Fn>
  void ForEachPair(Fn&& fn) const {
    for (const auto& [a, o] : obstacle_pairs) {
      if (!fn(robot_bodies[static_cast<std::size_t>(a)], obstacles[static_cast<std::size_t>(o)], a,
              -1)) {
        return;
      }
    }
    for (std::size_t k = 0; k < self_pairs.size(); ++k) {
      const auto& [a, b] = self_pairs[k];
      if (!fn(robot_bodies[static_cast<std::size_t>(a)], robot_bodies[static_cast<std::size_t>(b)],
              -1, static_cast<int>(k))) {
        return;
      }
    }
  }

 private:
  struct Managers;
  /// Owns the FCL managers of the last build; a copy starts without them (they point into
  /// the bodies of the world that built them).
  struct ManagerSlot {
    ManagerSlot();
    ~ManagerSlot();
    ManagerSlot(const ManagerSlot&);
    ManagerSlot& operator=(const ManagerSlot&);
    std::unique_ptr<Managers> built;
    bool stale = true;
  };
  struct Query;
  static bool Callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data);
  void BuildRobot();
  /// Whether the obstacle pairs, the self pairs go through an FCL manager (else the pair list).
  bool ObstacleManager() const;
  bool SelfManager() const;
  Managers& managers() const;  ///< Built when stale; robot boxes from the last Update.
  void Collide(Query* query) const;
  /// The pair (a robot body, `b` an obstacle or a robot body) when their bodies' boxes
  /// overlap and the narrowphase finds contact; false when it stops the query.
  bool Visit(const BodyPair& pair, Query* query) const;
  /// Narrowphase of two bodies: FCL on every shape pair whose boxes overlap.
  bool CollideBodies(const Body& a, const Body& b) const;

  mutable KinematicsWorkspace kinematics_;
  mutable ManagerSlot managers_;
  std::vector<std::uint8_t> checked_obstacle_;  ///< robot body x obstacle: pair is checked.
  std::vector<std::uint8_t> checked_self_;      ///< robot body x robot body.
  mutable fcl::CollisionRequestd bool_request_;
  mutable fcl::CollisionResultd bool_result_;
};

}  // namespace robosched::planning::collision
