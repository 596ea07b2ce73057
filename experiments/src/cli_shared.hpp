#pragma once
/// @file cli_shared.hpp
/// What several commands share: how `run` and `execute` print a run's result, how `validate`
/// and `execute` read an obstacle option.

#include <CLI/CLI.hpp>
#include <memory>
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

/// "x,y,z,sx,sy,sz" (metres): an axis-aligned obstacle box centred at (x, y, z), named
/// obstacle_<index + 1>. Throws CLI::ValidationError naming --add-obstacle.
WorkcellBox ParseObstacle(const std::string& text, std::size_t index);

/// What `validate` and `execute` take to set up a schedule on the robot model.
struct ScheduleArgs {
  std::string scenario, scheduler, robot;
  std::string motion = "robot";
  double quantum = 0.0;
  std::vector<std::string> obstacles;
};
/// Adds the positional scenario and --scheduler, --quantum, --robot, --motion, --add-obstacle.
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
