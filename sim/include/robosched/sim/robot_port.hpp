#pragma once
/// @file robot_port.hpp
/// The robot as the coordinator drives it: the one event interface of robot_interface.hpp seen
/// from the coordinator's side, on the coordinator's time line (SimTime, nanoseconds).
///
/// The coordinator (the process engine behind Simulate and Execute) begins one command at a
/// time, may halt it, and asks for the robot's next event no later than its next timer (an
/// object arrival, a time-slice expiry). Two implementations:
///  - SimulatedRobot: the discrete-event simulator's robot; a command is done exactly its
///    duration after it began, events come back on simulated time, nothing waits.
///  - RealTimeRobot (realtime_robot.hpp): a RobotDriver on the wall clock, scaled by a time
///    scale, with asynchronous events, timeouts, reconnection and a journal.

#include <optional>

#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// A robot event and the coordinator time it is handled at.
struct TimedRobotEvent {
  SimTime time;
  RobotEvent event;
};

/// The coordinator's view of the robot. Not copyable through the base.
class RobotPort {
 public:
  virtual ~RobotPort() = default;
  /// True when commands must carry their samples and gripper steps (a real robot); the
  /// simulated robot needs only ids, labels and durations, which keeps sweeps fast.
  virtual bool wants_trajectories() const = 0;
  /// Begins `command` at coordinator time `now`. At most one command runs at a time; the
  /// previous one is done or halted.
  virtual void Begin(const RobotCommand& command, SimTime now) = 0;
  /// Stops the running command at the next safe point, asked at `now`. Returns kStopped with
  /// how far it got (progress_ns into the command, gripper steps done), or kDone when it
  /// finished first. The returned time is when the arm came to rest (>= now).
  virtual TimedRobotEvent Halt(SimTime now) = 0;
  /// The robot's next event that comes no later than `deadline` (no deadline: wait for the
  /// running command); nullopt when the deadline comes first or nothing runs and no deadline
  /// is given. kStarted and kProgress are not handed out.
  virtual std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) = 0;
  /// After a fault the coordinator stops unless the port can go on (a journal replay knows
  /// the run was continued after the fault). Default: stop.
  virtual bool ContinueAfterFault() const { return false; }
};

/// The discrete-event simulator's robot: exact durations, no waiting. Stateless between runs.
class SimulatedRobot final : public RobotPort {
 public:
  bool wants_trajectories() const override { return false; }
  void Begin(const RobotCommand& command, SimTime now) override;
  TimedRobotEvent Halt(SimTime now) override;
  std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) override;

 private:
  struct Running {
    std::uint64_t id = 0;
    SimTime start, end;
  };
  std::optional<Running> running_;
};

}  // namespace robosched
