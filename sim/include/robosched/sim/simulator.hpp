#pragma once
/// @file simulator.hpp
/// The discrete-event simulator: runs a scenario's behaviors as processes under a scheduling
/// policy on a simulated robot and reports the schedule and the paper's metrics.
///
/// Phase order inside one instant (events at the same time): object arrivals, then robot
/// completions (a context switch or an action finishing), then time-slice expiries, then one
/// dispatch: processes are created, statuses refreshed and the policy decides. Within a phase,
/// events run in the order they were scheduled. An expired process keeps the ready-queue place
/// it got at the expiry (before or after the processes created in the instant, per
/// rr_arrival_order) when it is suspended (docs/paper-reading.md, "Phase order").

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/placement.hpp"
#include "robosched/sim/robot_port.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// One line of the event trace.
struct TraceEvent {
  SimTime time;
  std::string process;   ///< Process name, or empty for world events.
  std::string behavior;  ///< Behavior name, or empty.
  std::string event;     ///< created, active, transition_start, transition_done, preempted,
                         ///< slice_expired, blocked, ready, deploy, regrasp, restore, switch,
                         ///< terminated, arrival, stuck, unstable_placement, retry, failed,
                         ///< buried (docs/physics.md)
  std::string detail;
};

/// Per-process metrics (seconds).
struct ProcessMetrics {
  std::string process;
  std::string behavior;
  SimTime ready;         ///< Created (first ready).
  SimTime first_active;  ///< First dispatched.
  SimTime terminated;
  SimTime ready_total;   ///< All time ready but not active (textbook waiting time).
  SimTime active_total;  ///< All time active (including its restore moves).
  SimTime blocked_total;
  int preemptions = 0;
  bool finished = false;  ///< Reached a final state.
  /// Ended without reaching a final state (an unstable placement under policy fail, or retries
  /// exhausted); `terminated` is when, `failure` says why.
  bool failed = false;
  std::string failure;
  int retries = 0;  ///< Transitions rolled back and run again after an unstable placement.
  SimTime flow() const { return terminated - ready; }    ///< Turnaround.
  SimTime wait() const { return first_active - ready; }  ///< Paper's t_wait.
};

/// One change of the active process and what it cost the robot.
struct ContextSwitch {
  SimTime time;
  std::string from, to;
  SimTime deploy;   ///< Moving the held object to a deploy slot and releasing it.
  SimTime regrasp;  ///< Moving to the new process's deployed object and grasping it.
  SimTime restore;  ///< Moving to the new process's saved pose (or its first pose).
};

/// What a robot motion is for (validation and export name these).
enum class MotionKind {
  kTask,      ///< A task action in an object frame (exact: never replanned).
  kTransfer,  ///< A task action in a transfer frame (may be replanned).
  kConnect,   ///< Bridging a gap between consecutive actions of one process.
  kDeploy,    ///< Context switch: carrying a held object to a deploy slot.
  kRegrasp,   ///< Context switch: moving to a deployed object and grasping it.
  kRestore,   ///< Context switch: moving to the saved pose or the first pose of an action.
};
/// "task", "transfer", "connect", "deploy", "regrasp", "restore".
const char* MotionKindName(MotionKind kind);

/// An object of the world as it is at the start of a motion.
struct ObjectState {
  std::string id;
  std::string type;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< Bounding-box extents.
  Pose pose;
};

/// One robot motion of the schedule with the world it moves through, recorded when
/// SimOptions::record_motions is set. Poses are TCP poses in the world frame.
struct MotionRecord {
  std::string process;
  MotionKind kind = MotionKind::kTask;
  SimTime start, end;          ///< Including tool dwell at the end.
  std::vector<SimTime> times;  ///< When the TCP reaches each pose.
  std::vector<Pose> poses;     ///< At least two.
  /// Gripper closing on (or opening from) an object during the motion.
  struct ToolChange {
    SimTime time;
    std::size_t after_pose = 0;  ///< Index of the last pose reached when it happens.
    bool close = false;
    std::string object;  ///< Grasped or released object (may be empty for an idle open).
    Pose offset;         ///< Object pose relative to the TCP while held.
  };
  std::vector<ToolChange> tools;
  std::string held;                   ///< Object in the gripper at the start, empty when none.
  Pose held_offset;                   ///< Its pose relative to the TCP.
  std::vector<std::string> contacts;  ///< Objects the gripper and held object may touch.
  std::vector<ObjectState> world;     ///< Every other object present at the start.
};

/// Where a released object came to rest (task releases and deploy-slot deposits).
struct PlacementRecord {
  std::string process;
  std::string object;
  SimTime time;
  Pose pose;  ///< Settled world pose.
  bool stable = true;
  bool deploy = false;  ///< Deposited in a deploy slot during a context switch.
  std::string reason;   ///< Why it is unstable, empty when stable.
};

/// Why the run ended.
enum class RunOutcome {
  kCompleted,
  kStuck,
  kTimeLimit,
  kFault,  ///< The robot failed (or was lost); the report says where everything is.
};
/// "completed", "stuck", "time_limit", "fault".
const char* ToString(RunOutcome outcome);

/// The result of one episode.
struct RunResult {
  std::string scheduler;
  RunOutcome outcome = RunOutcome::kCompleted;
  std::vector<ProcessMetrics> processes;  ///< In creation order.
  std::vector<ContextSwitch> switches;
  std::vector<TraceEvent> trace;            ///< Empty unless SimOptions::record_trace.
  std::vector<std::string> report;          ///< Stuck/time-limit report: who waits for what.
  std::vector<MotionRecord> motions;        ///< Empty unless SimOptions::record_motions.
  std::vector<PlacementRecord> placements;  ///< Every release, in time order.
  int unstable_placements() const;
  int failed_processes() const;
  SimTime total;           ///< First process ready -> last terminated.
  SimTime end_time;        ///< Simulated time when the run ended.
  SimTime task_motion;     ///< Robot time spent in task actions.
  SimTime switch_motion;   ///< Robot time spent in context-switch work.
  std::size_t events = 0;  ///< Events processed.

  int context_switches() const { return static_cast<int>(switches.size()); }
  double mean_flow_s() const;
  double mean_wait_s() const;
  double mean_ready_total_s() const;
};

/// Checks run after every event when enabled (randomized invariant tests).
struct InvariantViolation : std::logic_error {
  using std::logic_error::logic_error;
};

/// Options of one run.
struct SimOptions {
  bool record_trace = false;
  bool check_invariants = false;        ///< Throw InvariantViolation when an invariant breaks.
  bool record_motions = false;          ///< Fill RunResult::motions (for validation).
  const MotionModel* motion = nullptr;  ///< nullptr: straight-line model from the scenario.
  /// Where released objects come to rest; nullptr keeps the released pose (no physics).
  const PlacementModel* placement = nullptr;
  /// With record_trace: called with every trace event as it is written (live progress of an
  /// executed run). Grasp and release events may come after later events; the final trace is
  /// in time order.
  std::function<void(const TraceEvent&)> on_trace;
  /// Progress of a long run (physics makes every placement slow): called after each process
  /// ends (terminated or failed) with the processes ended so far and the processes created so
  /// far; the total grows as processes are created. Called on the simulating thread; printing
  /// is the caller's business.
  std::function<void(std::size_t done, std::size_t total)> progress;
};

/// Runs one episode of `scenario` under `policy`. Deterministic: the same inputs give the
/// same result, bit for bit.
RunResult Simulate(const Scenario& scenario, const SchedulingPolicy& policy,
                   const SimOptions& options = {});

/// Runs one episode on `robot`: the simulated robot (Simulate) or a real one (Execute). The
/// engine is the same; only the robot side of the event interface differs.
RunResult RunEpisode(const Scenario& scenario, const SchedulingPolicy& policy, RobotPort& robot,
                     const SimOptions& options = {});

/// Renders the trace as CSV with header time_s,process,behavior,event,detail.
std::string TraceToCsv(const std::vector<TraceEvent>& trace);

}  // namespace robosched
