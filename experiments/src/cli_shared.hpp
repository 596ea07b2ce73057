#pragma once
/// @file cli_shared.hpp
/// What several commands share: the output level (-q/-v) and how stderr is written under it
/// (notes, warnings, detail, progress), the schedule options (--scheduler, --quantum, and for
/// `validate`/`execute` the robot, motion model and obstacles), the validators of option values,
/// the recurring option kinds, and how `run` and `execute` print a run's result.

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robosched/planning/robot_model.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/robot_motion.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sim/validation.hpp"
#include "robosched/sweep/progress.hpp"

namespace robosched::cli {

/// Per-process metrics and run totals as text (a table), csv (one row per process) or json.
std::string PrintRun(const RunResult& r, const std::string& format);

/// Largest number of seconds an option takes (the nanosecond clock holds about 9.2e9 s).
inline constexpr double kMaxOptionSeconds = 1e9;

/// A finite number; `what` says in the message what was expected ("metres").
CLI::Validator FiniteNumber(const std::string& what);
/// A duration in seconds: finite, > 0 and at most kMaxOptionSeconds.
CLI::Validator PositiveSeconds();
/// An option in seconds checked by PositiveSeconds(); the default is shown in --help.
CLI::Option* AddSeconds(CLI::App& cmd, const std::string& name, double& seconds,
                        const std::string& help);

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
/// The run fingerprint of an execute journal's header (robosched/sim/journal.hpp): the
/// scenario file's bytes, the scheduler, quantum and motion model, and the robot's URDF bytes.
std::string RunFingerprint(const ScheduleArgs& args, const Schedule& schedule);

// ---- output level ----------------------------------------------------------------------------
// stdout carries what a command was asked for (tables, CSV, JSON) and is the same at every
// level; the level only changes what goes to stderr. Errors are always written.

enum class Verbosity {
  kQuiet,    ///< -q: only errors (and the requested output).
  kNormal,   ///< Notes, warnings and progress.
  kVerbose,  ///< -v: also detail (per-item lines, timings, files written).
};
/// Adds -q,--quiet and -v,--verbose to `app` and to every command below it (so every command
/// has them, including ones registered later than this file knows of: call it last). -q and -v
/// together are an error.
void AddVerbosityFlags(CLI::App& app);
Verbosity OutputVerbosity();
inline bool Quiet() { return OutputVerbosity() == Verbosity::kQuiet; }
inline bool Verbose() { return OutputVerbosity() == Verbosity::kVerbose; }

/// "robosched: LINE" on stderr, unless -q.
void Note(const std::string& line);
/// "robosched: warning: LINE" on stderr, unless -q.
void Warn(const std::string& line);
/// "robosched: LINE" on stderr, with -v only.
void Detail(const std::string& line);
/// Progress of `total` `unit` ("motions") of `label` on stderr (sweep::Progress): off with -q;
/// with -v it ends with a summary line (count and time).
sweep::Progress StartProgress(std::string label, std::string unit, std::uint64_t total);
/// Simulate() with progress on stderr: "LABEL: N/M processes" (ended of created so far).
RunResult SimulateWithProgress(const std::string& label, const Scenario& scenario,
                               const SchedulingPolicy& policy, SimOptions options);
/// ValidateSchedule() with progress on stderr (motions checked) and, with -v, one line per
/// motion: its verdict and how long checking it took.
ValidationReport ValidateWithProgress(const std::string& label, const Scenario& scenario,
                                      const RunResult& run,
                                      std::shared_ptr<const planning::RobotModel> robot,
                                      ValidationOptions options);
/// The warnings of a loaded robot: missing visual meshes (they only matter for pictures) in one
/// summary line (each listed with -v), other warnings one by one; nothing with -q.
void ReportRobotWarnings(const planning::RobotModel& robot);

// ---- commands and recurring options -----------------------------------------------------------

/// A subcommand `name`, described by `Args::kHelp`, whose options fill an `Args` and whose
/// callback is `run(args)`.
template <class Args>
std::pair<CLI::App*, std::shared_ptr<Args>> AddCommand(CLI::App& parent, const std::string& name,
                                                       void (*run)(const Args&)) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd = parent.add_subcommand(name, Args::kHelp);
  cmd->callback([args, run] { run(*args); });
  return {cmd, args};
}
/// A file that must exist: positional when `name` has no dashes, required when `required`.
CLI::Option* AddInputFile(CLI::App& cmd, const std::string& name, std::string& path,
                          const std::string& help, bool required = true);
/// A string that takes one of `choices`; the default is shown in --help.
CLI::Option* AddChoice(CLI::App& cmd, const std::string& name, std::string& value,
                       const std::string& help, const std::vector<std::string>& choices);
/// A number > 0; the default is shown in --help.
CLI::Option* AddPositive(CLI::App& cmd, const std::string& name, double& value,
                         const std::string& help);
/// --time-scale of execute and fake-robot (both ends of a real-time link must use the same):
/// the scale > 0, `meaning` says what it scales; the default is shown in --help.
CLI::Option* AddTimeScale(CLI::App& cmd, double& scale, const std::string& meaning);
/// --physics: settle released objects with Bullet; `effect` tells what it does to this command.
CLI::Option* AddPhysicsFlag(CLI::App& cmd, bool& physics, const std::string& effect);

}  // namespace robosched::cli
