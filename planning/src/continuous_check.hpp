#pragma once
/// @file continuous_check.hpp
/// Internal to robosched::planning: the continuous check of a straight joint-space segment by
/// conservative advancement with per-body Lipschitz bounds (Schwarzer, Saha, Latombe, IEEE
/// T-RO 2005). The claim, its proof and the step rule are in docs/planning.md.

#include <Eigen/Core>
#include <vector>

#include "robosched/planning/collision_scene.hpp"

namespace robosched::planning::collision {

struct Body;
class CollisionWorld;

/// R_bj per dof for a body driven by `link` whose geometry reaches `radius` from the link
/// origin (0 for joints that do not move it).
std::vector<double> BodyReach(const RobotModel& robot, int link, double radius);
/// Per dof: bound on how fast the distance of two robot bodies changes (joints above their
/// deepest common ancestor move both rigidly and do not count).
std::vector<double> PairReach(const RobotModel& robot, const Body& a, const Body& b);
/// Continuous check of q0 -> q1; `report` gets fraction, bodies, clearance and samples.
void CheckSegment(const CollisionWorld& world, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                  MotionReport* report);
/// max over robot bodies of D_b: how far any robot point moves on q0 -> q1 (m).
double MotionBound(const CollisionWorld& world, const Eigen::VectorXd& q0,
                   const Eigen::VectorXd& q1);

}  // namespace robosched::planning::collision
