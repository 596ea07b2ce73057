#pragma once
/// @file validation.hpp
/// Planner-aware validation of a whole schedule: every recorded robot motion (task segments,
/// transfers, context-switch moves) is mapped to joint space on the robot model, checked for
/// reachability, joint limits and collisions (continuously between samples), and where a
/// transfer or context-switch move collides it is replanned in joint space. Object-frame task
/// segments are never replanned: they stay exact or fail. See docs/validation.md.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched {

struct MotionCheck;

/// Settings of one validation.
struct ValidationOptions {
  std::string planner = "RRTConnect";  ///< OMPL planner used to replan colliding moves.
  std::uint64_t seed = 1;              ///< Seed of the planner (OMPL's RNG is seeded once).
  int max_iterations = 20000;          ///< Planner iteration bound (no timers, no threads).
  /// Objects are shrunk by this much on every side so that resting contact (a cube on the
  /// table) is not a collision, metres.
  double resting_contact_m = 0.002;
  /// Free moves are straight TCP lines; IK samples them at this spacing, metres / radians.
  double line_step_m = 0.01;
  double line_step_rad = 0.05;
  std::vector<WorkcellBox> extra_obstacles;  ///< --add-obstacle boxes.
  /// Progress (a long schedule takes a while): called after each motion is checked, with the
  /// motions checked so far and the schedule's motions. On the validating thread.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Called with each motion's verdict as soon as it is known (before `progress`).
  std::function<void(const MotionCheck&)> on_motion;
};

/// A motion's first collision.
struct CollisionFinding {
  double time_s = 0.0;
  std::string body_a, body_b;
  double depth_m = 0.0;  ///< Penetration depth (>= 0), or 0 when only within the clearance.
};

/// A TCP pose the robot cannot reach.
struct UnreachableFinding {
  double time_s = 0.0;
  Pose pose;  ///< World frame.
  std::string message;
};

enum class MotionStatus { kOk, kReplanned, kFailed };
const char* MotionStatusName(MotionStatus s);  ///< "ok", "replanned", "failed"

/// A joint trajectory: times (s, schedule clock) and joint values (rad or m).
struct JointTrajectory {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q;
};

/// The verdict on one recorded motion.
struct MotionCheck {
  std::size_t index = 0;  ///< Into RunResult::motions.
  std::string process;
  MotionKind kind = MotionKind::kTask;
  double start_s = 0.0, end_s = 0.0;  ///< As scheduled.
  MotionStatus status = MotionStatus::kOk;
  std::optional<CollisionFinding> collision;      ///< First collision (also when replanned).
  std::optional<UnreachableFinding> unreachable;  ///< When IK failed.
  std::string reason;                             ///< Human-readable, empty when ok.
  double planned_duration_s = 0.0;                ///< Replanned motions: planned duration.
  JointTrajectory trajectory;                     ///< The validated joint motion.
};

/// The verdict on a schedule.
struct ValidationReport {
  std::vector<std::string> joint_names;
  std::vector<MotionCheck> motions;
  int ok = 0, replanned = 0, failed = 0;
  std::vector<PlacementRecord> placements;  ///< From the run (settled by physics if enabled).
  int unstable = 0;                         ///< Unstable placements.
  /// Processes of the run that failed (ProcessMetrics::failed): name and why.
  std::vector<std::pair<std::string, std::string>> failed_processes;
  /// Layout problems found before checking (LayoutWarnings): they do not fail validation.
  std::vector<std::string> warnings;
  bool passed() const { return failed == 0 && unstable == 0; }
};

/// Thrown when validation cannot start: the home pose is unreachable, or the robot's start
/// configuration is in collision (e.g. an obstacle placed on the robot).
struct ValidationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The robot's joint values at the scenario's home pose (IK seeded from robot.home_joints or
/// mid-range). Throws ValidationError when the home pose is out of reach.
Eigen::VectorXd HomeJoints(const Scenario& scenario, const planning::RobotModel& robot);

/// Checks every motion of `run` (simulated with SimOptions::record_motions) in `scenario`'s
/// workcell on `robot`. Deterministic for equal inputs and seed.
ValidationReport ValidateSchedule(const Scenario& scenario, const RunResult& run,
                                  std::shared_ptr<const planning::RobotModel> robot,
                                  const ValidationOptions& options = {});

/// The report as JSON: {"passed", "counts", "motions": [...]} (see docs/validation.md).
std::string ValidationReportJson(const ValidationReport& report);

/// All validated motions as one CSV: header t,<joint names> (s, rad), rows in time order.
std::string JointTrajectoryCsv(const ValidationReport& report);

}  // namespace robosched
