// The coordinator's robot side: task actions as robot commands, the gripper's tool commands,
// the robot's events (done, faults, perception) and unstable placements (fail, retry,
// continue). The decision itself is in coordinator.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "robosched/sim/engine/coordinator.hpp"

namespace robosched::engine {

RobotCommand Coordinator::NewCommand(SimTime duration) {
  RobotCommand cmd;
  cmd.id = next_command_++;
  cmd.duration_ns = duration.ns();
  return cmd;
}

void Coordinator::BeginCommand(const RobotCommand& cmd, Notes* notes) {
  robot_cmd_ = cmd.id;
  if (notes != nullptr) {
    switch_notes_ = std::move(*notes);
  } else {
    switch_notes_.clear();
  }
  robot.Begin(cmd, now());
}

// ---- task actions ---------------------------------------------------------------------------
void Coordinator::StartAction() {
  Demand(active_ != kNoProcess, "an action starts without an active process");
  ProcessContext& c = Ctx(active_);
  Demand(c.path.has_value(), "an action starts without a path");
  mode_ = Mode::kRunning;
  action_start_ = now();
  run_from_ = c.progress;
  if (c.progress > 0 && c.path->law) RestartFromRest(*c.path, c.progress);  // resumes from rest
  if (c.progress == 0) {
    if (c.rollback) c.rollback->held_at_start.reset();
    if (world.Holds(active_))
      c.rollback.get_or_create().held_at_start =
          std::make_pair(*world.held(), world.grasp_offset());
  }
  Observe([&](auto& o) { o.OnTaskBegin(active_, c.progress, action_start_); });
  const std::size_t transition = *kernel.process(active_).current_transition;
  if (tracing_) {
    Trace(active_, c.progress > 0 ? "resume" : "transition_start",
          fmt::format("transition {} at {} s of {} s", transition,
                      FormatSeconds(SimTime::Nanoseconds(c.progress)),
                      FormatSeconds(SimTime::Nanoseconds(c.path->duration))));
  }
  cmd_first_tool_ = c.next_tool;
  RobotCommand cmd = NewCommand(SimTime::Nanoseconds(c.path->duration - c.progress));
  if (trajectories_) {
    cmd.label = fmt::format("task {} transition {}", kernel.process(active_).name, transition);
    std::optional<ResourceIndex> holding;
    if (world.Holds(active_)) holding = world.held();
    FillTaskCommand(cmd, *c.path, c.progress, c.next_tool, world.tcp(), holding,
                    kernel.resources());
  }
  BeginCommand(cmd);
  if (quantum_ && !slice_running_) NewSlice();
}

void Coordinator::FinishAction() {
  const ProcessId p = active_;
  ProcessContext& c = Ctx(p);
  ApplyTools(p, c.path->duration);
  Observe([&](auto& o) { o.OnTaskEnd(p, *c.path, c.path->duration, world.tcp()); });
  if (!c.path->abstract) world.set_tcp(c.path->poses.back());
  Observe([&](auto& o) { o.OnTaskMotion(now() - action_start_); });
  if (spare_paths_.size() < kSpares) {
    // Its box, for a next path; the samples are freed now (kept, they would add to the peak).
    if (!c.path->abstract) *c.path = TimedPath();
    spare_paths_.push_back(std::move(c.path));
  }
  c.ClearAction();
  mode_ = Mode::kIdle;
  const std::size_t t = *kernel.process(p).current_transition;
  // Unstable releases of this action are acted on now that it has ended.
  if (c.HasUnstable()) {
    if (HandleUnstable(p)) return;                      // failed
    if (!kernel.process(p).current_transition) return;  // rolled back: runs again
  }
  if (c.rollback) c.rollback->retries = 0;
  if (kernel.CompleteTransition(p)) {
    SetStatus(p, ProcessStatus::kTerminated);
    ReleaseLive(c);
    observer.OnTerminated(p, now());
    Trace(p, "terminated");
    active_ = kNoProcess;
    EndSlice();
    if (world.Holds(p)) {  // a behavior ended holding an object: it stays in the gripper
      Trace(p, "warning", "terminated holding an object");
    }
  } else {
    if (tracing_) Trace(p, "transition_done", fmt::format("transition {}", t));
  }
}

void Coordinator::HaltRunning(ProcessId p) {
  ProcessContext& c = Ctx(p);
  // Stop at the next safe point; the robot says how far it got.
  const TimedRobotEvent halted = robot.Halt(now());
  robot_cmd_ = 0;
  loop.AdvanceTo(halted.time);
  c.progress = halted.event.kind == RobotEvent::Kind::kDone
                   ? c.path->duration
                   : std::min(c.path->duration, run_from_ + halted.event.progress_ns);
  if (trajectories_ && halted.event.kind != RobotEvent::Kind::kDone) {
    ApplyToolSteps(p, halted.event.gripper_done);
  } else {
    ApplyTools(p, c.progress);
  }
  Observe([&](auto& o) { o.OnTaskEnd(p, *c.path, c.progress, world.tcp()); });
  if (!c.path->abstract) world.set_tcp(c.path->PoseAt(c.progress));
  Observe([&](auto& o) { o.OnTaskMotion(now() - action_start_); });
  mode_ = Mode::kIdle;
}

// ---- the gripper ----------------------------------------------------------------------------
void Coordinator::ApplyToolsUpTo(ProcessId p, std::int64_t upto) {
  ProcessContext& c = Ctx(p);
  while (c.next_tool < c.path->tools.size() && c.path->tools[c.next_tool].at <= upto) ApplyTool(p);
}

void Coordinator::ApplyToolSteps(ProcessId p, std::size_t done) {
  ProcessContext& c = Ctx(p);
  if (!c.path) return;
  while (c.next_tool < c.path->tools.size() && c.next_tool < cmd_first_tool_ + done) ApplyTool(p);
}

void Coordinator::ApplyTool(ProcessId p) {
  ProcessContext& c = Ctx(p);
  const auto& tool = c.path->tools[c.next_tool++];
  const Pose tcp = c.path->PoseAt(tool.at);
  // Tool commands are applied lazily; their trace events and placements carry the time the
  // gripper really acted.
  const SimTime when = action_start_ + SimTime::Nanoseconds(tool.at - run_from_);
  trace_at_ = when;
  if (tool.kind == ToolCommand::Kind::kClose) {
    if (tool.object && !world.held()) {
      world.Grasp(*tool.object, p, tcp.Inverse() * kernel.resources()[*tool.object].pose);
      Trace(p, "grasp", Id(*tool.object));
      observer.OnTool(tool.at, true, Id(*tool.object));
    }
  } else if (world.held()) {
    const ResourceIndex obj = *world.held();
    observer.OnTool(tool.at, false, Id(obj));
    kernel.SetResourcePose(obj,
                           Settle(p, obj, tcp * world.grasp_offset(), std::nullopt, false, when));
    world.SetPlace(obj, Place::kScene);
    world.Release();
    Trace(p, "release", Id(obj));
  }
  trace_at_.reset();
}

// ---- the robot's events ---------------------------------------------------------------------
void Coordinator::OnRobotEvent(const RobotEvent& e) {
  using K = RobotEvent::Kind;
  switch (e.kind) {
    case K::kDone:
      if (robot_cmd_ == 0 || e.command != robot_cmd_) break;  // stale
      robot_cmd_ = 0;
      if (mode_ == Mode::kSwitching) {
        StartAction();
      } else if (mode_ == Mode::kRunning) {
        FinishAction();
      }
      break;
    case K::kFailed:
    case K::kStopped:
      Fault(e);
      break;
    case K::kObjectSeen:
    case K::kObjectGone:
      Perceive(e);
      break;
    case K::kStarted:
    case K::kProgress:
      break;
  }
}

void Coordinator::Fault(const RobotEvent& e) {
  stopped_ = true;
  outcome_ = RunOutcome::kFault;
  auto& rep = report_;
  const char* what = e.kind == RobotEvent::Kind::kStopped ? "stopped" : ToString(e.fault);
  rep.push_back(fmt::format("fault at {} s: {}: {} (robot command {}, after {} s of it)",
                            FormatSeconds(now()), what, e.reason.empty() ? "-" : e.reason,
                            e.command, FormatSeconds(SimTime::Nanoseconds(e.progress_ns))));
  std::map<ResourceIndex, std::string> override_line;
  if (active_ != kNoProcess && mode_ == Mode::kRunning) {
    ProcessContext& c = Ctx(active_);
    ApplyToolSteps(active_, e.gripper_done);
    if (e.fault == FaultKind::kGrasp && c.next_tool < c.path->tools.size() &&
        c.path->tools[c.next_tool].object) {
      const ResourceIndex obj = *c.path->tools[c.next_tool].object;
      if (world.place(obj) == Place::kScene) world.SetPlace(obj, Place::kUnknown);
    }
    const std::int64_t at = std::min(c.path->duration, run_from_ + e.progress_ns);
    rep.push_back(
        fmt::format("{} suspended at {} s of transition {} ({} s long); the arm is stopped",
                    kernel.process(active_).name, FormatSeconds(SimTime::Nanoseconds(at)),
                    *kernel.process(active_).current_transition,
                    FormatSeconds(SimTime::Nanoseconds(c.path->duration))));
  } else if (active_ != kNoProcess) {
    rep.push_back(
        fmt::format("{}: robot moves before its next action were interrupted; the "
                    "arm is stopped",
                    kernel.process(active_).name));
    for (std::size_t i = e.gripper_done; i < switch_notes_.size(); ++i)
      override_line[switch_notes_[i].first] = switch_notes_[i].second;
  }
  const auto& res = kernel.resources();
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    if (res[r].preemptive) continue;
    if (auto it = override_line.find(r); it != override_line.end()) {
      rep.push_back(it->second);
      continue;
    }
    rep.push_back(world.Whereabouts(r));
  }
  for (const auto& line : rep) Trace(kNoProcess, "fault", line);
}

void Coordinator::Perceive(const RobotEvent& e) {
  const auto& res = kernel.resources();
  for (ResourceIndex r = 0; r < res.size(); ++r) {
    if (res[r].preemptive || res[r].id != e.object || world.place(r) == Place::kAbsent) continue;
    if (e.kind == RobotEvent::Kind::kObjectSeen &&
        (world.place(r) == Place::kScene || world.place(r) == Place::kUnknown)) {
      kernel.SetResourcePose(r, e.pose);
      world.SetPlace(r, Place::kScene);
      Trace(kNoProcess, "seen", e.object);
    } else if (e.kind == RobotEvent::Kind::kObjectGone && world.place(r) == Place::kScene) {
      world.SetPlace(r, Place::kUnknown);
      Trace(kNoProcess, "gone", e.object);
    }
    return;
  }
  if (tracing_)
    Trace(kNoProcess, "perception", fmt::format("{}: not an object of the scenario", e.object));
}

// ---- unstable placements --------------------------------------------------------------------
bool Coordinator::HandleUnstable(ProcessId p) {
  if (!Ctx(p).HasUnstable()) return false;
  ProcessContext::Rollback& c = *Ctx(p).rollback;
  const auto unstable = std::move(c.unstable);
  c.unstable.clear();
  const PlacementPolicy& placement = kernel.behavior_of(p).placement_policy();
  if (placement.on_unstable == UnstablePlacementPolicy::kContinue) return false;
  std::vector<std::string> what;
  std::vector<ResourceIndex> objects;
  for (const auto& [obj, reason] : unstable) {
    what.push_back(fmt::format("{}: {}", Id(obj), reason));
    objects.push_back(obj);
  }
  const std::size_t t = *kernel.process(p).current_transition;
  std::string why =
      fmt::format("unstable placement in transition {}: {}", t, fmt::join(what, "; "));
  if (placement.on_unstable == UnstablePlacementPolicy::kRetry) {
    if (c.retries >= placement.max_retries) {
      why += fmt::format(" (after {} {})", c.retries, c.retries == 1 ? "retry" : "retries");
    } else if (const std::string blocker = RollBack(p); !blocker.empty()) {
      why += " (" + blocker + ")";
    } else {
      ++c.retries;
      observer.OnRetry(p);
      Trace(p, "retry",
            fmt::format("transition {} again ({} of {}): {}", t, c.retries, placement.max_retries,
                        fmt::join(what, "; ")));
      return false;
    }
  }
  FailProcess(p, why, objects);
  return true;
}

std::string Coordinator::RollBack(ProcessId p) {
  ProcessContext& c = Ctx(p);
  const bool holds = world.Holds(p);
  const auto& held_at_start = c.held_at_start();
  if (holds && (!held_at_start || held_at_start->first != *world.held()))
    return "the gripper holds an object grasped after the release: no rollback";
  kernel.AbortTransition(p);
  c.ClearAction();
  for (const auto& [ref, r] : kernel.process(p).bindings) {
    Pose* const pose = c.frame_poses.Find(ref);
    if (pose && !kernel.resources()[r].preemptive) *pose = kernel.resources()[r].pose;
  }
  if (held_at_start && !holds) c.rollback->grasp_back = held_at_start;
  return {};
}

void Coordinator::FailProcess(ProcessId p, const std::string& why,
                              const std::vector<ResourceIndex>& objects) {
  ProcessContext& c = Ctx(p);
  Demand(world.deposit(p) == nullptr, "a failing process has a deployed object");
  if (world.Holds(p)) {
    const ResourceIndex obj = *world.held();
    kernel.SetResourcePose(obj,
                           Settle(p, obj, world.tcp() * world.grasp_offset(), std::nullopt, false));
    world.SetPlace(obj, Place::kScene);
    world.Release();
    Trace(p, "release", Id(obj));
    if (c.rollback) c.rollback->unstable.clear();
  }
  SetStatus(p, ProcessStatus::kTerminated);
  kernel.FailProcess(p, objects);
  c.ClearAction();
  ReleaseLive(c);
  if (c.rollback) c.rollback->grasp_back.reset();
  observer.OnFailed(p, now(), why);
  Trace(p, "failed", why);
  if (active_ == p) {
    active_ = kNoProcess;
    mode_ = Mode::kIdle;
    EndSlice();
  }
}

Pose Coordinator::Settle(ProcessId p, ResourceIndex obj, const Pose& released,
                         std::optional<PlacementResult> known, bool deploy,
                         std::optional<SimTime> at) {
  const Resource& r = kernel.resources()[obj];
  PlacementRecord rec;
  rec.process = p == kNoProcess ? "" : kernel.process(p).name;
  rec.object = r.id;
  rec.time = at ? *at : now();
  rec.deploy = deploy;
  rec.pose = released;
  if (physics.enabled() && PlacementAdapter::HasShape(r)) {
    const PlacementResult res = known ? *known : physics.SettleRelease(obj, released);
    rec.pose = res.settled;
    rec.stable = res.stable();
    rec.reason = res.reason;
    if (!rec.stable && res.outcome != PlacementOutcome::kNotSettled) {
      // Parts dropped into a container (a bin) may tumble and pile up: inside its footprint
      // and above the table is where they belong, whatever their attitude.
      if (const auto bin = physics.ContainerUnder(obj, res.settled.position)) {
        rec.stable = true;
        rec.reason.clear();
        Trace(p, "in_container", fmt::format("{} rests in {} ({})", r.id, *bin, res.reason));
      }
    }
    if (!rec.stable) {
      Trace(p, "unstable_placement", fmt::format("{}: {}", r.id, res.reason));
      if (!deploy && p != kNoProcess)
        Ctx(p).rollback.get_or_create().unstable.emplace_back(obj, res.reason);
    }
  }
  observer.OnPlacement(rec);
  return rec.pose;
}

}  // namespace robosched::engine
