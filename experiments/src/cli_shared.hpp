#pragma once
/// @file cli_shared.hpp
/// What several commands share: the schedule options (--scheduler, --quantum, and for
/// `validate`/`execute` the robot, motion model and obstacles), the validators of option values
/// and how `run` and `execute` print a run's result.

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robosched/planning/robot_model.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/robot_motion.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::cli {

/// Per-process metrics and run totals as text (a table), csv (one row per process) or json.
std::string PrintRun(const RunResult& r, const std::string& format);

/// Largest number of seconds an option takes (the nanosecond clock holds about 9.2e9 s).
inline constexpr double kMaxOptionSeconds = 1e9;

/// A finite number; `what` says in the message what was expected ("metres").
CLI::Validator FiniteNumber(const std::string& what);
/// A duration in seconds: finite, > 0 and at most kMaxOptionSeconds.
CLI::Validator PositiveSeconds();

/// The scheduler overrides of run, validate and execute: absent = the scenario's.
struct PolicyArgs {
  std::optional<std::string> scheduler;
  std::optional<double> quantum;  ///< Seconds (> 0).
  bool given() const { return scheduler.has_value() || quantum.has_value(); }
};
/// Adds --scheduler (one of kPolicyNames) and --quantum (seconds > 0).
void AddPolicyOptions(CLI::App& cmd, PolicyArgs& args);
/// Applies the given overrides to `scenario`.
void ApplyPolicyOptions(const PolicyArgs& args, Scenario& scenario);

/// x,y,z,sx,sy,sz (metres): an axis-aligned obstacle box centred at (x, y, z), named
/// obstacle_<index + 1>. Throws CLI::ValidationError naming --add-obstacle for a wrong count
/// or sizes that are not > 0.
WorkcellBox MakeObstacle(const std::vector<double>& values, std::size_t index);

/// Exactly `n` comma-separated finite numbers (C locale). Throws std::invalid_argument naming
/// `what` otherwise.
std::vector<double> ParseNumbers(const std::string& text, std::size_t n, const std::string& what);

/// What `validate` and `execute` take to set up a schedule on the robot model.
struct ScheduleArgs {
  std::string scenario, robot, srdf;
  PolicyArgs policy;
  std::string motion = "robot";
  std::vector<std::vector<double>> obstacles;  ///< One x,y,z,sx,sy,sz list per --add-obstacle.
};
/// Adds --robot (URDF) and --srdf, replacing the scenario's robot.urdf and robot.srdf.
void AddRobotOptions(CLI::App& cmd, ScheduleArgs& args);
/// Adds the positional scenario, the policy options, --robot, --srdf, --motion and
/// --add-obstacle.
void AddScheduleOptions(CLI::App& cmd, ScheduleArgs& args);

/// A scenario set up as ScheduleArgs say: scheduler and quantum applied, the robot loaded (its
/// warnings printed), the robot-timed motion model when --motion robot, the extra obstacles.
struct Schedule {
  Scenario scenario;
  std::unique_ptr<SchedulingPolicy> policy;
  std::string urdf;
  std::shared_ptr<const planning::RobotModel> robot;
  std::unique_ptr<RobotMotionModel> timed;  ///< nullptr with --motion line.
  std::vector<WorkcellBox> obstacles;
};
Schedule LoadSchedule(const ScheduleArgs& args);

}  // namespace robosched::cli
