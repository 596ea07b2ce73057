#pragma once
/// @file motion_model.hpp
/// How long robot motions take. The event engine asks this narrow interface for every move;
/// the default is the straight-line model, a planner-backed model can replace it.

#include <vector>

#include "robosched/behaviors/pose.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// Robot speed and acceleration limits and tool timing, SI units.
struct RobotLimits {
  double linear_speed_m_per_s = 0.1;
  double angular_speed_rad_per_s = 1.0;
  /// TCP acceleration limits; 0: unlimited (constant speed, instant start and stop).
  double linear_accel_m_per_s2 = 0.0;
  double angular_accel_rad_per_s2 = 0.0;
  double grasp_s = 0.0;    ///< Time to close the gripper on an object.
  double release_s = 0.0;  ///< Time to open the gripper.
  /// Added to every context switch that deposits or regrasps (stop, settle, replan), s.
  double switch_overhead_s = 0.0;
  /// Joint acceleration limits of validation-timed runs, rad/s^2 (m/s^2 for prismatic
  /// joints): empty: the URDF's, else unlimited; one value: every joint; else one per joint.
  std::vector<double> joint_accel_rad_per_s2;
  /// Either TCP acceleration limit is set.
  bool accelerated() const { return linear_accel_m_per_s2 > 0.0 || angular_accel_rad_per_s2 > 0.0; }
};

/// A rest-to-rest trapezoidal time law on a normalised path coordinate u in [0, 1]: constant
/// acceleration up to the peak rate, cruise, constant deceleration to rest (a triangle when
/// the peak is never reached). Copyable value.
struct RestToRestLaw {
  double duration_s = 0.0;  ///< Total time.
  double ramp_s = 0.0;      ///< Time of the acceleration (= the deceleration) phase.
  double accel = 0.0;       ///< d2u/dt2 during the ramps, 1/s^2 (0: no ramps).

  /// The fastest law with du/dt <= `rate` (1/s; <= 0: unbounded) and |d2u/dt2| <= `accel`
  /// (1/s^2; <= 0: unbounded). Both unbounded: duration 0.
  static RestToRestLaw Fastest(double rate, double accel);
  /// The same law slowed down uniformly to last `duration_s` (>= this duration).
  RestToRestLaw StretchedTo(double duration_s) const;
  /// u at `t_s` (clamped to [0, duration]).
  double FractionAt(double t_s) const;
  /// The time u is reached (the inverse of FractionAt), u in [0, 1].
  double TimeAt(double u) const;
};

/// The time law of a free move from `from` to `to` under `limits`: linear and angular motion
/// synchronised on one law (the fastest that keeps both within their speed and acceleration
/// limits; the slower one sets the time). Without acceleration limits: constant rate,
/// duration max(|dp| / v, |dtheta| / omega).
RestToRestLaw FreeMoveLaw(const RobotLimits& limits, const Pose& from, const Pose& to);

/// Time to reach, from rest at the acceleration limits, the constant speed of a trajectory step
/// from `from` to `to` that takes `step_s` seconds (the slower of linear and angular), s.
double RampSeconds(const RobotLimits& limits, const Pose& from, const Pose& to, double step_s);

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
/// demonstration did. A speed of 0 means "infinitely fast" (zero-cost moves). With an
/// acceleration limit a move is FreeMoveLaw's rest-to-rest trapezoid instead; a step keeps
/// its constant-speed time (the trajectory's ramps are added over whole pieces, see
/// engine::BuildTimedPath).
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
