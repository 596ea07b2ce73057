#pragma once
/// @file workcell_robot.hpp
/// The scenario's robot as the planning layer needs it: the tool frame and tool geometry of
/// robot.tcp and robot.tool_geometry, the SRDF of robot.srdf and the pairs never checked for
/// collision (the SRDF's disable_collisions and robot.allowed_collisions), each name checked
/// against the loaded robot, and the joint acceleration limits of robot.joint_accel_rad_per_s2.
/// See docs/robot-model.md, "Your own robot".

#include <optional>
#include <string>

#include "robosched/planning/allowed_collision_matrix.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/planning/srdf.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched {

/// The tool of robot.tcp and robot.tool_geometry (the default Tool when neither is given: the
/// robot's own tool link, TCP at its origin).
planning::Tool WorkcellTool(const Workcell& workcell);

/// The SRDF of robot.srdf, its names checked against `robot`; nullopt without one. Throws
/// planning::RobotModelError naming the file, line and element.
std::optional<planning::SemanticDescription> WorkcellSrdf(const Workcell& workcell,
                                                          const planning::RobotModel& robot);

/// The explicit allowed-collision pairs of the scenario: the SRDF's disable_collisions and
/// robot.allowed_collisions. Names of robot.allowed_collisions must be links of `robot`,
/// `tool`, the table or an obstacle of the scenario: otherwise throws planning::RobotModelError
/// naming them.
planning::AllowedCollisionMatrix WorkcellAllowedCollisions(const Scenario& scenario,
                                                           const planning::RobotModel& robot);

/// Joint acceleration limits of validation-timed runs: robot.joint_accel_rad_per_s2 (one
/// value for every joint, or one per joint); nullopt when the scenario gives none. Throws
/// planning::RobotModelError when the list's length is not the robot's number of joints.
std::optional<Eigen::VectorXd> JointAccelerationLimits(const RobotLimits& limits,
                                                       const planning::RobotModel& robot);

}  // namespace robosched
