#include "robosched/sim/robot_interface.hpp"

#include <algorithm>

#include "robosched/sim/robot_port.hpp"

namespace robosched {

const char* ToString(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone:
      return "none";
    case FaultKind::kMotion:
      return "motion";
    case FaultKind::kGrasp:
      return "grasp";
    case FaultKind::kEStop:
      return "estop";
    case FaultKind::kTimeout:
      return "timeout";
    case FaultKind::kDisconnect:
      return "disconnect";
    case FaultKind::kProtocol:
      return "protocol";
  }
  return "?";
}

RobotCommand RemainderOf(const RobotCommand& command, std::int64_t progress_ns,
                         std::size_t gripper_done) {
  RobotCommand out;
  out.kind = command.kind;
  out.id = command.id;
  out.label = command.label;
  const std::int64_t p = std::clamp<std::int64_t>(progress_ns, 0, command.duration_ns);
  out.duration_ns = command.duration_ns - p;
  const auto& s = command.samples;
  if (s.empty()) return out;
  // The pose at p: the last sample reached, or between it and the next one.
  std::size_t k = 0;
  while (k + 1 < s.size() && s[k + 1].t_ns <= p) ++k;
  Pose at = s[k].pose;
  if (k + 1 < s.size() && s[k].t_ns < p) {
    const double span = static_cast<double>(s[k + 1].t_ns - s[k].t_ns);
    at = Interpolate(s[k].pose, s[k + 1].pose, static_cast<double>(p - s[k].t_ns) / span);
  }
  out.samples.push_back({0, at});
  // New index of each old sample (samples reached by p collapse onto the first one).
  std::vector<std::size_t> index(s.size(), 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].t_ns <= p) continue;
    out.samples.push_back({s[i].t_ns - p, s[i].pose});
    index[i] = out.samples.size() - 1;
  }
  for (std::size_t g = gripper_done; g < command.gripper.size(); ++g) {
    GripperStep step = command.gripper[g];
    step.t_ns = std::max<std::int64_t>(0, step.t_ns - p);
    step.after_sample = step.after_sample < index.size() ? index[step.after_sample] : 0;
    out.gripper.push_back(std::move(step));
  }
  return out;
}

void SimulatedRobot::Begin(const RobotCommand& command, SimTime now) {
  running_ = Running{command.id, now, now + SimTime::Nanoseconds(command.duration_ns)};
}

TimedRobotEvent SimulatedRobot::Halt(SimTime now) {
  TimedRobotEvent e;
  e.time = now;
  if (!running_) {
    e.event.kind = RobotEvent::Kind::kStopped;
    return e;
  }
  e.event.command = running_->id;
  if (now >= running_->end) {
    e.event.kind = RobotEvent::Kind::kDone;
    e.event.progress_ns = (running_->end - running_->start).ns();
  } else {
    e.event.kind = RobotEvent::Kind::kStopped;
    e.event.progress_ns = (now - running_->start).ns();
  }
  running_.reset();
  return e;
}

std::optional<TimedRobotEvent> SimulatedRobot::Next(std::optional<SimTime> deadline) {
  if (!running_ || (deadline && running_->end > *deadline)) return std::nullopt;
  TimedRobotEvent e;
  e.time = running_->end;
  e.event.kind = RobotEvent::Kind::kDone;
  e.event.command = running_->id;
  e.event.progress_ns = (running_->end - running_->start).ns();
  running_.reset();
  return e;
}

}  // namespace robosched
