#pragma once
/// @file realtime_robot.hpp
/// The real-time executor's robot: a RobotDriver driven on the wall clock. Coordinator time is
/// wall time multiplied by a time scale (a fake robot playing 50x faster runs on a 50x clock),
/// so traces of a simulated and an executed run compare directly.
///
/// Faults: a lost connection or a robot that stops answering is reconnected (bounded attempts,
/// each wait bounded); the robot's greeting says where the interrupted command stands, and only
/// what is left of it is sent again. A failed motion, a failed grasp, an emergency stop, a
/// protocol violation (never retried), more than `reconnect_attempts` losses of one command
/// without progress, or a robot that cannot be reached again end the run with a fault
/// (RunOutcome::kFault); with a journal, running the same command again continues it
/// (docs/executor.md).

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robosched/sim/journal.hpp"
#include "robosched/sim/robot_port.hpp"

namespace robosched {

/// Options of RealTimeRobot. Copyable value.
struct RealTimeOptions {
  double time_scale = 1.0;                          ///< Coordinator seconds per wall second (> 0).
  std::chrono::milliseconds connect_timeout{3000};  ///< Per connection attempt.
  /// Longest wait for an answer the robot owes: a stop's acknowledgement, or a command's end
  /// beyond its scheduled duration (scaled). Past it the robot counts as not answering.
  std::chrono::milliseconds answer_timeout{3000};
  int reconnect_attempts = 5;                      ///< After a loss, then the run stops.
  std::chrono::milliseconds reconnect_delay{200};  ///< Between attempts.
  /// Called with one line for every notable thing (connections, reconnections, replays).
  std::function<void(const std::string&)> note;
};

/// A RobotPort on a RobotDriver; see the file comment. Not copyable.
class RealTimeRobot final : public RobotPort {
 public:
  /// `journal` (optional) receives every entry; `replay` are the entries of an earlier run of
  /// the same run (ReadJournal) to answer from before going live.
  RealTimeRobot(RobotDriver& driver, RealTimeOptions options, JournalWriter* journal = nullptr,
                std::vector<JournalEntry> replay = {});
  ~RealTimeRobot() override;
  RealTimeRobot(const RealTimeRobot&) = delete;
  RealTimeRobot& operator=(const RealTimeRobot&) = delete;

  bool wants_trajectories() const override { return true; }
  void Begin(const RobotCommand& command, SimTime now) override;
  TimedRobotEvent Halt(SimTime now) override;
  std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) override;

  /// Journal entries not consumed by the replay (non-zero after the run: the journal belongs
  /// to a run that went differently).
  std::size_t replay_left() const { return replay_.size(); }
  /// Reconnections made during the run.
  int reconnections() const { return reconnections_; }

 private:
  struct Flight {
    RobotCommand command;      ///< As the coordinator sent it (its time line).
    std::uint64_t wire = 0;    ///< Id of the wire command now carrying it.
    std::int64_t base_ns = 0;  ///< Where the wire command starts in `command`.
    std::size_t base_gripper = 0;
    std::chrono::steady_clock::time_point wall_start;  ///< When the wire command was sent.
  };
  using Clock = std::chrono::steady_clock;

  SimTime Now() const;
  Clock::time_point WallAt(SimTime t) const;
  void Note(const std::string& line) const;
  void Journal(const JournalEntry& e);
  /// Switches from the journal to the robot and connects; the fault if it cannot be reached.
  std::optional<TimedRobotEvent> GoLive();
  void Connect();  ///< Opens the connection (with retries) and reconciles the flight.
  /// After the connection failed with `why`: reconnects, or returns the fault that stops the
  /// run (a protocol violation at once; a loss past --reconnect losses without progress; a
  /// robot that cannot be reached again).
  std::optional<TimedRobotEvent> Recover(FaultKind why, const std::string& what);
  /// After a greeting: completes, resumes or resends the command in flight.
  void Reconcile(const RobotHello& hello);
  void SendRest(std::int64_t progress_ns, std::size_t gripper_done);
  RobotEvent ToCommandEvent(const RobotEvent& wire) const;
  TimedRobotEvent Stamp(const RobotEvent& e, std::optional<SimTime> deadline);
  std::optional<TimedRobotEvent> NextReplay(std::optional<SimTime> deadline);
  TimedRobotEvent LostFault(FaultKind why, const std::string& what);
  void JournalFault(const TimedRobotEvent& fault);
  TimedRobotEvent JournalPerception(const RobotEvent& e);  ///< Journals it, stamped now.

  RobotDriver& driver_;
  RealTimeOptions opt_;
  JournalWriter* journal_;
  std::deque<JournalEntry> replay_;
  bool live_ = false;
  bool connected_ = false;
  bool halting_ = false;
  std::optional<Flight> flight_;
  std::optional<TimedRobotEvent> pending_;  ///< An event to hand out next.
  /// Perception events that came in while a halt waited for its answer, or that were pending
  /// when it began: handed out after `pending_`, in the order they came.
  std::deque<TimedRobotEvent> seen_;
  std::uint64_t next_wire_ = 1;
  SimTime last_now_;
  SimTime origin_sim_;
  Clock::time_point origin_wall_;
  int reconnections_ = 0;
  int losses_ = 0;  ///< Connections lost during the command in flight without progress.
  std::int64_t confirmed_ns_ = 0;  ///< Furthest point of the command the robot reported.
};

}  // namespace robosched
