#pragma once
/// @file robot_motion.hpp
/// A MotionModel timed on the robot: a move takes the longer of the straight-line time at the
/// scenario's TCP speed limits and the joint-space time of the same move under the robot's
/// joint velocity limits (inverse kinematics at both ends, the slowest joint at its limit).
/// The default model of the event engine stays StraightLineMotionModel (fast sweeps); this one
/// is what `validate` and `run --motion robot` use. Joint times are cached by the exact bits
/// of the two poses, so sweeps over schedulers reuse them; results never depend on the cache.
/// With robot.joint_accel_rad_per_s2 the joint-space time is the synchronised rest-to-rest
/// trapezoid of the move under the joint velocity and acceleration limits, and the TCP line
/// follows robot.linear_accel_m_per_s2 / angular_accel_rad_per_s2 (StraightLineMotionModel).

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>

#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched {

class RobotMotionModel final : public MotionModel {
 public:
  /// `posture`: joint values near the home pose, the IK seed of every move's start.
  RobotMotionModel(RobotLimits limits, std::shared_ptr<const planning::RobotModel> robot,
                   const Pose& robot_base, Eigen::VectorXd posture);
  /// Joint-space time (s) of the TCP move, or a negative value when IK fails at an end.
  double JointTime(const Pose& from, const Pose& to) const;
  std::size_t cache_size() const;

 protected:
  SimTime DoMoveDuration(const Pose& from, const Pose& to) const override;
  SimTime DoStepDuration(const Pose& from, const Pose& to, double demo_dt_s) const override;

 private:
  StraightLineMotionModel line_;
  std::shared_ptr<const planning::RobotModel> robot_;
  Pose base_inverse_;
  Eigen::VectorXd posture_;
  std::optional<Eigen::VectorXd> joint_accel_;  ///< robot.joint_accel_rad_per_s2, if given.
  mutable std::mutex mutex_;
  mutable std::map<std::array<double, 14>, double> cache_;
};

}  // namespace robosched
