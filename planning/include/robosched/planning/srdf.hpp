#pragma once
/// @file srdf.hpp
/// MoveIt's semantic robot description (SRDF): which link pairs are never checked for
/// collision, which joints form the arm, the end effector and named joint poses. Read with the
/// same size and depth limits as a URDF (xml_limits.hpp); the names it uses are checked
/// against the URDF separately (CheckAgainst), so one SRDF file can be read before the robot.
///
/// Elements read: <group> (with <chain base_link tip_link/>, <joint name/>, <link name/> and
/// subgroups <group name/>), <group_state> (with <joint name value/>), <end_effector>,
/// <disable_collisions link1 link2 reason/>, <passive_joint>. Accepted and ignored:
/// <virtual_joint> (the scenario's robot.base places the robot), <enable_collisions>,
/// <disable_default_collisions>, <link_sphere_approximation>, <joint_property>.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "robosched/planning/allowed_collision_matrix.hpp"
#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

/// A named set of joints (MoveIt's planning group).
struct SrdfGroup {
  std::string name;
  std::vector<std::pair<std::string, std::string>> chains;  ///< (base_link, tip_link).
  std::vector<std::string> joints, links, subgroups;
  int line = 0;
};

/// A named joint pose of a group (MoveIt's group_state), values in rad or m.
struct SrdfGroupState {
  std::string name, group;
  std::vector<std::pair<std::string, double>> joints;
  int line = 0;
};

struct SrdfEndEffector {
  std::string name, group, parent_link, parent_group;
  int line = 0;
};

/// A link pair never checked for collision; `reason` as MoveIt writes it (Adjacent, Never,
/// Default, User), informative only.
struct SrdfDisabledPair {
  std::string link1, link2, reason;
  int line = 0;
};

/// What one SRDF file says. Names are as written; CheckAgainst compares them with a robot.
struct SemanticDescription {
  std::string robot_name;
  std::string source;  ///< The file (or source name), for messages.
  std::vector<SrdfGroup> groups;
  std::vector<SrdfGroupState> group_states;
  std::vector<SrdfEndEffector> end_effectors;
  std::vector<SrdfDisabledPair> disabled_collisions;
  std::vector<std::string> passive_joints;

  /// nullptr when there is none of that name.
  const SrdfGroup* FindGroup(const std::string& name) const;
  const SrdfGroupState* FindGroupState(const std::string& name) const;
};

/// Reads an SRDF file within the URDF's limits. Throws RobotModelError "FILE:LINE: ..." naming
/// the element and what was expected.
SemanticDescription LoadSrdf(const std::string& path);
/// Parses SRDF text; `source` names it in errors.
SemanticDescription ParseSrdf(const std::string& xml, const std::string& source);

/// Checks every link, joint and group the description names against `robot`: throws
/// RobotModelError listing each unknown name with its line.
void CheckAgainst(const SemanticDescription& srdf, const RobotModel& robot);

/// Joint values of group state `name` in the robot's q order; joints the state does not name
/// keep their value in `fallback` (size robot.dof()). Throws RobotModelError for an unknown
/// state (listing the known ones), a joint that is not movable or a value outside its limits.
Eigen::VectorXd GroupStateJoints(const SemanticDescription& srdf, const RobotModel& robot,
                                 const std::string& name, const Eigen::VectorXd& fallback);

/// Links of the end effectors' groups (their links, the child links of their joints, through
/// subgroups): the gripper, which may touch what it holds. Names as in the SRDF.
std::vector<std::string> EndEffectorLinks(const SemanticDescription& srdf, const RobotModel& robot);

/// Every disable_collisions pair as an explicit pair of `acm`.
void AddDisabledCollisions(const SemanticDescription& srdf, AllowedCollisionMatrix* acm);

}  // namespace robosched::planning
