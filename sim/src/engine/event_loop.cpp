#include "robosched/sim/engine/event_loop.hpp"

#include <algorithm>

namespace robosched::engine {

LoopEnd EventLoop::Run(InstantHandler& handler) {
  std::vector<EventQueue<Timer>::Entry> batch;
  while (true) {
    std::optional<SimTime> timer;
    if (!queue_.empty()) timer = queue_.Top().time;
    // The robot's next event no later than the next timer (a real robot: wait for it).
    const std::optional<TimedRobotEvent> robot = robot_.Next(timer);
    if (!robot && !timer) return LoopEnd::kDrained;
    const SimTime t = robot ? std::max(robot->time, now_) : *timer;
    if (t > limit_ || events_ > max_events_) return LoopEnd::kTimeLimit;
    now_ = t;
    batch.clear();
    while (!queue_.empty() && queue_.Top().time == now_) batch.push_back(queue_.Pop());
    // Phase order: arrivals, the robot's event, slice expiries, then the decision; each kind
    // in (time, sequence) order.
    for (const auto& e : batch) {
      if (e.payload.kind != Timer::Kind::kArrival) continue;
      ++events_;
      handler.OnArrival(e.payload.object);
    }
    if (robot) {
      ++events_;
      handler.OnRobotEvent(robot->event);
    }
    for (const auto& e : batch) {
      if (e.payload.kind != Timer::Kind::kSliceExpiry) continue;
      ++events_;
      handler.OnSliceExpiry(e.payload.generation);
    }
    if (!handler.Decide()) return LoopEnd::kStopped;
  }
}

}  // namespace robosched::engine
