#pragma once
/// @file journal_fit.hpp
/// Fitting the robot's timing from executor journals (docs/calibration.md, "From executor
/// journals"). A journal (`robosched execute --journal`) records when every robot command was
/// sent and when the robot reported it done. ReplayJournal runs the coordinator again on the
/// journal (the executor's replay: the same options, the journal answering for the robot) and
/// gives back every command with its samples and gripper steps; FitJournalTiming fits, per
/// motion kind and pooled over the kinds, the speeds and gripper times that explain the
/// measured durations (done - sent) by weighted nonlinear least squares, with uncertainties.
///
/// The robot time law fitted is drivers::CommandPieces / drivers::MoveSeconds: a command is its
/// gripper steps and its moves between samples; a free move takes max(|dp|/v, |dtheta|/omega),
/// a task move the same but never less than its commanded time; a close step grasp_s, an open
/// step release_s. Units: seconds, metres, radians.

#include <cstdint>
#include <string>
#include <vector>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched::calibrate {

/// One command of a journaled run. Copyable value.
struct JournalCommand {
  enum class Status {
    kUsed,        ///< Sent once and reported done: its duration is a measurement.
    kStopped,     ///< Halted by the coordinator (preemption): left out.
    kFaulted,     ///< A robot fault or a lost connection interrupted it: left out.
    kResent,      ///< Sent again after a reconnection: left out.
    kUnfinished,  ///< The journal ends before its done: left out.
  };
  std::string journal;   ///< The journal file.
  std::size_t line = 0;  ///< Line of its first `sent` entry.
  RobotCommand command;  ///< As the coordinator sent it (re-simulated).
  Status status = Status::kUsed;
  double measured_s = 0.0;  ///< kUsed: done - sent, coordinator seconds.
};
/// "used", "stopped", "faulted", "resent", "unfinished".
const char* ToString(JournalCommand::Status status);

/// Re-simulates the run that `journal_path` records: `scenario` with `policy` and `motion`
/// (nullptr: the scenario's straight-line model) must be the run's (the caller checks the
/// journal header's fingerprint). Throws JournalError naming the file (and line) when the
/// journal is malformed, or when the run goes differently from the journaled one.
std::vector<JournalCommand> ReplayJournal(const Scenario& scenario, const SchedulingPolicy& policy,
                                          const MotionModel* motion,
                                          const std::string& journal_path);

/// The parameters FitJournalTiming accepts in `fit`: the scenario's robot keys
/// robot.linear_speed_m_per_s, robot.angular_speed_rad_per_s, robot.grasp_s, robot.release_s,
/// and latency_s (a constant added to every command: the executor's and the link's latency).
const std::vector<std::string>& JournalFitParameters();

struct JournalFitOptions {
  std::vector<std::string> fit;  ///< Names from JournalFitParameters(); at least one.
  /// Starts of the search: every fitted parameter starts at its scenario value times each
  /// factor in turn (latency at 0); the lowest cost wins.
  std::vector<double> start_factors = {1.0, 0.5, 2.0};
};

/// One fitted value. Copyable value.
struct FittedParameter {
  std::string name;    ///< "robot.linear_speed_m_per_s" (pooled) or "deploy.linear_speed_m_per_s".
  std::string kind;    ///< "all" (pooled) or the motion kind.
  double start = 0.0;  ///< The scenario's value.
  double value = 0.0;
  /// One standard deviation (ceres::Covariance scaled by the residual variance); valid only
  /// when `identified`.
  double sigma = 0.0;
  bool identified = false;          ///< The data constrain it (some residual depends on it).
  double lower = 0.0, upper = 0.0;  ///< Bounds.
  int pieces = 0;                   ///< Pieces of used commands that depend on it.
};

/// One used command's fit. Copyable value.
struct CommandFit {
  std::string journal;
  std::size_t line = 0;
  std::uint64_t command = 0;
  std::string label;
  std::vector<std::string> kinds;  ///< Motion kinds of its pieces that take time.
  double measured_s = 0.0;
  double predicted_s = 0.0;  ///< With the per-kind fit.
  double residual_s = 0.0;   ///< measured - predicted.
  /// Left out of the fit as an outlier (predicted_s and residual_s are then 0).
  bool outlier = false;
};

/// Residuals of the per-kind fit over the used commands that contain a kind. Copyable value.
struct KindFit {
  std::string kind;
  int commands = 0;
  double rms_s = 0.0;      ///< Root mean square residual.
  double max_abs_s = 0.0;  ///< Largest |residual|.
};

struct JournalFitResult {
  std::vector<FittedParameter> pooled;    ///< One value per parameter, all kinds together.
  std::vector<FittedParameter> per_kind;  ///< One per parameter and motion kind with data.
  std::vector<CommandFit> commands;       ///< Every used command.
  std::vector<KindFit> kinds;
  int used = 0, stopped = 0, faulted = 0, resent = 0, unfinished = 0;
  /// Used commands left out as outliers (residual beyond 5 robust standard deviations).
  int outliers = 0;
  double rms_pooled_s = 0.0, rms_per_kind_s = 0.0;
  /// `limits` with the pooled fit applied: the calibrated scenario's robot keys.
  RobotLimits fitted;
};

/// Fits `options.fit` on the used commands, starting from `limits`. Throws
/// std::invalid_argument for an unknown parameter or when no command is usable.
/// Deterministic: the same commands give the same result, bit for bit.
JournalFitResult FitJournalTiming(const std::vector<JournalCommand>& commands,
                                  const RobotLimits& limits, const JournalFitOptions& options);

}  // namespace robosched::calibrate
