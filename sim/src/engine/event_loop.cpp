#include "robosched/sim/engine/event_loop.hpp"

#include <algorithm>

namespace robosched::engine {

void EventLoop::ScheduleArrivals(const std::vector<SimTime>& at) {
  arrivals_.clear();
  arrivals_.reserve(at.size());
  for (std::size_t i = 0; i < at.size(); ++i) arrivals_.emplace_back(at[i], i);
  // As a timer queue would order them: by time, then in the order scheduled (object order).
  std::sort(arrivals_.begin(), arrivals_.end());
  next_arrival_ = 0;
}

LoopEnd EventLoop::Run(InstantHandler& handler) {
  auto& batch = batch_;
  while (true) {
    std::optional<SimTime> timer;
    if (!queue_.empty()) timer = queue_.Top().time;
    if (next_arrival_ < arrivals_.size() && (!timer || arrivals_[next_arrival_].first < *timer))
      timer = arrivals_[next_arrival_].first;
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
    // (The arrival list's timers were scheduled before every queued one.)
    while (next_arrival_ < arrivals_.size() && arrivals_[next_arrival_].first == now_) {
      ++events_;
      handler.OnArrival(arrivals_[next_arrival_++].second);
    }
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
