#pragma once
/// @file switch_planner.hpp
/// The robot work of a context switch (Sec. 3 of the paper): set the held object down in a
/// deploy slot, regrasp the incoming process's deployed object, restore its saved pose (or
/// move to the first pose of its next action). The planner only computes: it returns a plan
/// value (the moves, their durations and the robot command's trajectory) that the coordinator
/// applies to the workcell state. Part of the simulator engine (docs/architecture.md).

#include <optional>
#include <string>
#include <vector>

#include "robosched/scheduler/status.hpp"
#include "robosched/sim/motion_model.hpp"
#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::engine {

/// One free move of the robot within a plan, as a motion record describes it. Copyable value.
struct PlannedMove {
  MotionKind kind = MotionKind::kRestore;
  ProcessId process = kNoProcess;  ///< The process the move is done for.
  Pose from, to;                   ///< TCP poses, world frame.
  SimTime start;                   ///< From the start of the plan.
  SimTime move;                    ///< Moving.
  SimTime dwell;                   ///< Closing or opening the gripper at `to`.
  struct Tool {
    bool close = false;
    std::string object;
    Pose offset;  ///< Object pose relative to the TCP while held.
  };
  std::optional<Tool> tool;  ///< Done at start + move + dwell.
  std::vector<std::string> contacts;
  SimTime end() const { return start + move + dwell; }
};

/// What the coordinator decided the switch must do. Copyable value.
struct SwitchRequest {
  Pose tcp;  ///< Where the TCP is now.
  struct Deposit {
    ProcessId owner = kNoProcess;
    std::string object;
    Pose object_pose;                   ///< Where the object is to rest in the slot.
    Pose grasp_offset;                  ///< Object pose relative to the TCP.
    std::vector<std::string> contacts;  ///< The object it is set down on, if stacked.
  };
  std::optional<Deposit> deposit;  ///< The held object goes to a deploy slot first.
  struct Regrasp {
    ProcessId process = kNoProcess;
    std::string object;
    Pose object_pose;  ///< Where the object rests now.
    Pose offset;       ///< Its grasp: object pose relative to the TCP.
  };
  std::optional<Regrasp> regrasp;               ///< Then an object is grasped again.
  ProcessId process = kNoProcess;               ///< The process the last move is done for.
  std::optional<Pose> target;                   ///< Where the TCP goes last; nullopt: stays.
  MotionKind last_kind = MotionKind::kRestore;  ///< kRestore, or kConnect (no switch).
};

/// The computed switch. Copyable value.
struct SwitchPlan {
  /// The robot's stop/settle/replan time before the moves (robot.switch_overhead_s; only in
  /// a context switch that deposits or regrasps).
  SimTime overhead;
  SimTime deploy, regrasp, restore;  ///< Durations of the three parts.
  Pose drop;                         ///< TCP pose when the deposit is released.
  Pose grasp;                        ///< TCP pose when the regrasp closes.
  Pose end;                          ///< TCP pose at the end.
  std::vector<PlannedMove> moves;    ///< In order; a zero-length last move is left out.
  /// The robot command's trajectory (with trajectories only): samples and gripper steps.
  std::vector<CommandSample> samples;
  std::vector<GripperStep> steps;
  SimTime total() const { return overhead + deploy + regrasp + restore; }
};

/// Immutable after construction. Every free move is timed by the motion model; with TCP
/// acceleration limits the robot command samples each move's ramps on FreeMoveLaw (stretched
/// onto the model's duration), so the robot follows the time the simulator assumed.
class ContextSwitchPlanner {
 public:
  /// `trajectories`: also compute the robot command's samples and gripper steps.
  ContextSwitchPlanner(const MotionModel& motion, const RobotLimits& limits, bool trajectories)
      : motion_(motion), limits_(limits), trajectories_(trajectories) {}

  SwitchPlan Plan(const SwitchRequest& request) const;
  /// The last move of a plan (restore or connect): from `tcp` to `end` for process `p`,
  /// `start` into the plan, `duration` long (the motion model's time for it).
  static PlannedMove LastMove(const Pose& tcp, const Pose& end, ProcessId p, MotionKind kind,
                              SimTime start, SimTime duration) {
    return {kind, p, tcp, end, start, duration, SimTime::Zero(), std::nullopt, {}};
  }

 private:
  /// The command samples of a free move `start` into the plan, ending with the one at its end.
  void AppendMove(SwitchPlan& plan, SimTime start, SimTime move, const Pose& from,
                  const Pose& to) const;

  const MotionModel& motion_;
  RobotLimits limits_;
  bool trajectories_;
};

}  // namespace robosched::engine
