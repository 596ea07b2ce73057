#pragma once
/// @file commands.hpp
/// Each group of subcommands registers itself on the robosched CLI.

#include <CLI/CLI.hpp>

namespace robosched::cli {

/// run, table: the simulator and the paper's experiment.
void RegisterCoreCommands(CLI::App& app);
/// learn, generalize: single-shot learning from a demonstration.
void RegisterLearningCommands(CLI::App& app);
/// robot: inspect a URDF robot (joints, limits, forward kinematics).
void RegisterRobotCommands(CLI::App& app);
/// validate: check and replan every motion of a schedule on the robot model.
void RegisterValidateCommands(CLI::App& app);
/// reach: every pose a schedule needs, checked on the robot model; a base placement search.
void RegisterReachCommand(CLI::App& app);
/// sweep, merge, summarize: parameter sweeps over many episodes.
void RegisterSweepCommands(CLI::App& app);
/// fake-robot: a fake robot serving the line protocol on a TCP port.
void RegisterFakeRobotCommand(CLI::App& app);
/// execute: run a validated schedule on a robot through a driver.
void RegisterExecuteCommands(CLI::App& app);
/// calibrate-journal: fit the robot's timing from executor journals.
void RegisterCalibrateJournalCommand(CLI::App& app);
/// plot gantt, plot sweep: PNGs from a run's trace or a sweep's results.
void RegisterPlotCommands(CLI::App& app);
/// calibrate: fit scenario parameters to measured runs.
void RegisterCalibrateCommand(CLI::App& app);

}  // namespace robosched::cli
