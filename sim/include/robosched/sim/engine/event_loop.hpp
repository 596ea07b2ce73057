#pragma once
/// @file event_loop.hpp
/// The engine's clock: integer simulated time, the coordinator's timers (object arrivals,
/// slice expiries) in (time, sequence) order, the robot's events, and the phases inside one
/// instant: arrivals, the robot's event, slice expiries, then one decision
/// (docs/paper-reading.md, "Phase order inside one instant"). Ends at the scenario's time
/// limit. Part of the simulator engine (docs/architecture.md).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "robosched/sim/event_queue.hpp"
#include "robosched/sim/robot_port.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched::engine {

/// A coordinator timer. Kinds are ordered by phase.
struct Timer {
  /// kWake only ends the instant with a decision (a preemption point inside an action).
  enum class Kind { kArrival = 0, kSliceExpiry = 2, kWake = 3 };
  Kind kind = Kind::kArrival;
  std::size_t object = 0;        ///< kArrival: index into the scenario's objects.
  std::uint64_t generation = 0;  ///< kSliceExpiry: stale if it differs from the current slice.
};

/// What the loop calls, phase by phase, in each instant.
class InstantHandler {
 public:
  virtual ~InstantHandler() = default;
  virtual void OnArrival(std::size_t object) = 0;
  virtual void OnRobotEvent(const RobotEvent& event) = 0;
  virtual void OnSliceExpiry(std::uint64_t generation) = 0;
  /// The decision of the instant; returns false when the run must stop (a robot fault).
  virtual bool Decide() = 0;
};

/// How the loop ended.
enum class LoopEnd { kDrained, kTimeLimit, kStopped };

/// Not copyable (it refers to the robot it waits on).
class EventLoop {
 public:
  /// `limit`: the simulated-time limit; `max_events` bounds the events processed.
  EventLoop(RobotPort& robot, SimTime limit, std::size_t max_events = 50'000'000)
      : robot_(robot), limit_(limit), max_events_(max_events) {}
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  SimTime now() const { return now_; }
  /// The robot got to `t` late (a real robot halting): the clock moves on, never back.
  void AdvanceTo(SimTime t) {
    if (t > now_) now_ = t;
  }
  void Schedule(SimTime at, Timer timer) { queue_.Push(at, timer); }
  /// The arrival timers of a run, object i at `at[i]`; each comes out of the loop as a kArrival
  /// timer scheduled before every other timer (same-time arrivals in object order). They are
  /// kept in a sorted list beside the timer queue: they never move, and the queue stays as
  /// small as the timers pending besides them (slice expiries, wakes). Call once, before Run.
  void ScheduleArrivals(const std::vector<SimTime>& at);
  std::size_t events() const { return events_; }

  /// Runs instants until nothing is left to happen, the time limit, or a stop.
  LoopEnd Run(InstantHandler& handler);

 private:
  RobotPort& robot_;
  SimTime limit_;
  std::size_t max_events_;
  EventQueue<Timer> queue_;
  /// ScheduleArrivals: (time, object) by time, then object; next_arrival_ is the next one due.
  std::vector<std::pair<SimTime, std::size_t>> arrivals_;
  std::size_t next_arrival_ = 0;
  std::vector<EventQueue<Timer>::Entry> batch_;  ///< Run's timers of one instant.
  SimTime now_;
  std::size_t events_ = 0;
};

}  // namespace robosched::engine
