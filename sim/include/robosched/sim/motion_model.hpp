#pragma once
/// @file motion_model.hpp
/// How long robot motions take. The event engine asks this narrow interface for every move;
/// the default is the straight-line model, a planner-backed model can replace it.

#include "robosched/behaviors/pose.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// Robot speed limits and tool timing, SI units.
struct RobotLimits {
  double linear_speed_m_per_s = 0.1;
  double angular_speed_rad_per_s = 1.0;
  double grasp_s = 0.0;    ///< Time to close the gripper on an object.
  double release_s = 0.0;  ///< Time to open the gripper.
};

/// Duration of TCP motions. Implementations are immutable and thread-safe.
class MotionModel {
 public:
  virtual ~MotionModel() = default;
  /// Time to move the TCP from `from` to `to` as a free (context-switch or approach) move.
  SimTime MoveDuration(const Pose& from, const Pose& to) const { return DoMoveDuration(from, to); }
  /// Time for one step of a task trajectory whose demonstration took `demo_dt` seconds.
  SimTime StepDuration(const Pose& from, const Pose& to, double demo_dt_s) const {
    return DoStepDuration(from, to, demo_dt_s);
  }

 protected:
  virtual SimTime DoMoveDuration(const Pose& from, const Pose& to) const = 0;
  virtual SimTime DoStepDuration(const Pose& from, const Pose& to, double demo_dt_s) const = 0;
};

/// Straight line in Cartesian space at the speed limits: a move takes
/// max(|dp| / v_max, |dtheta| / omega_max); a trajectory step never runs faster than the
/// demonstration did. A speed of 0 means "infinitely fast" (zero-cost moves).
class StraightLineMotionModel final : public MotionModel {
 public:
  explicit StraightLineMotionModel(RobotLimits limits) : limits_(limits) {}
  const RobotLimits& limits() const { return limits_; }

 protected:
  SimTime DoMoveDuration(const Pose& from, const Pose& to) const override;
  SimTime DoStepDuration(const Pose& from, const Pose& to, double demo_dt_s) const override;

 private:
  RobotLimits limits_;
};

}  // namespace robosched
