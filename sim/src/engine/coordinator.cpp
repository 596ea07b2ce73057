// The coordinator's decision: processes created, statuses refreshed, the policy asked, and the
// choice carried out (suspend, context switch, the next transition). The robot's side of the
// coordinator (actions, tools, faults, placements) is in coordinator_actions.cpp.
#include "robosched/sim/engine/coordinator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

namespace robosched::engine {
namespace {

void Demand(bool ok, const char* what) {
  if (!ok) {
    fmt::print(stderr, "robosched: broken invariant: {}\n", what);
    std::abort();
  }
}

}  // namespace

Coordinator::Coordinator(const CoordinatorParts& parts)
    : sc_(parts.scenario),
      policy_(parts.policy),
      motion_(parts.motion),
      kernel_(parts.kernel),
      world_(parts.world),
      physics_(parts.physics),
      planner_(parts.planner),
      loop_(parts.loop),
      robot_(parts.robot),
      obs_(parts.observer),
      trajectories_(parts.robot.wants_trajectories()),
      tracing_(parts.observer.wants_trace()) {}

void Coordinator::Run(RunResult& result) {
  for (std::size_t i = 0; i < sc_.objects.size(); ++i) {
    loop_.Schedule(SimTime::Seconds(sc_.objects[i].arrival_s), Timer{Timer::Kind::kArrival, i, 0});
  }
  if (loop_.Run(*this) == LoopEnd::kTimeLimit) outcome_ = RunOutcome::kTimeLimit;
  Finish(result);
}

void Coordinator::Trace(ProcessId p, const char* event, std::string detail) {
  if (!tracing_) return;
  TraceEvent e;
  e.time = trace_at_ ? *trace_at_ : now();
  if (p != kNoProcess) {
    e.process = kernel_.process(p).name;
    e.behavior = kernel_.behavior_of(p).name();
  }
  e.event = event;
  e.detail = std::move(detail);
  obs_.OnTrace(e);
}

void Coordinator::SetStatus(ProcessId p, ProcessStatus s) {
  ProcessContext& c = Ctx(p);
  obs_.OnStatusSpent(p, c.last_status, now() - c.since);
  c.since = now();
  if (s != c.last_status && s != ProcessStatus::kActive && s != ProcessStatus::kTerminated) {
    Trace(p, s == ProcessStatus::kReady ? "ready" : "blocked");
  }
  if (s == ProcessStatus::kReady && c.last_status != ProcessStatus::kReady && !c.restamped)
    Stamp(p);
  c.last_status = s;
  if (s != ProcessStatus::kTerminated) kernel_.SetStatus(p, s);
}

// ---- the phases of one instant --------------------------------------------------------------
void Coordinator::OnArrival(std::size_t object) {
  const ScenarioObject& o = sc_.objects[object];
  const ResourceIndex r = kernel_.AddResource(o.resource);
  world_.SetPlace(r, Place::kScene);
  Trace(kNoProcess, "arrival", o.resource.id);
}

void Coordinator::OnSliceExpiry(std::uint64_t generation) {
  if (generation != slice_gen_ || active_ == kNoProcess) return;
  slice_expired_ = true;
  Trace(active_, "slice_expired");
}

bool Coordinator::Decide() {
  if (stopped_) return false;
  Dispatch();
  // The ready-queue stamp an expired process got for re-entering the queue (before or after
  // the processes created now, per rr_arrival_order) is its place for the whole instant: its
  // suspension in Dispatch did not stamp it again.
  if (restamped_ != kNoProcess) Ctx(restamped_).restamped = false;
  restamped_ = kNoProcess;
  obs_.OnInstantEnd(active_, mode_ == Mode::kRunning);
  return true;
}

// ---- dispatch -------------------------------------------------------------------------------
void Coordinator::Spawn() {
  for (ProcessId p : kernel_.SpawnProcesses()) {
    ctx_.emplace_back();
    ProcessContext& c = Ctx(p);
    c.since = now();
    obs_.OnCreated(p, kernel_.process(p).name, kernel_.behavior_of(p).name(), now());
    for (const auto& [ref, r] : kernel_.process(p).bindings)
      c.frame_poses[ref] = kernel_.resources()[r].pose;
    c.nominal = NominalDurations(kernel_, p, c, motion_, sc_.limits, sc_.home);
    Stamp(p);
    std::vector<std::string> objs;
    for (const auto& [ref, r] : kernel_.process(p).bindings) objs.push_back(ref + "=" + Id(r));
    Trace(p, "created", fmt::format("{}", fmt::join(objs, " ")));
  }
}

void Coordinator::Restamp() {
  if (active_ == kNoProcess) return;
  Stamp(active_);
  Ctx(active_).restamped = true;
  restamped_ = active_;
}

Candidate Coordinator::MakeCandidate(ProcessId p) {
  Candidate c;
  c.id = p;
  c.priority = kernel_.behaviors()[kernel_.process(p).behavior].priority;
  const std::int64_t running =
      p == active_ && mode_ == Mode::kRunning ? (now() - action_start_).ns() : 0;
  c.remaining_ns = RemainingNominal(kernel_, p, Ctx(p), running);
  c.queue_stamp = Ctx(p).stamp;
  return c;
}

void Coordinator::Dispatch() {
  const bool after = sc_.rr_arrival_order == RrArrivalOrder::kAfterPreempted;
  if (slice_expired_ && after) Restamp();
  Spawn();
  if (slice_expired_ && !after) Restamp();
  if (mode_ == Mode::kSwitching) return;

  // Refresh the lists of the processes that are not active (the live ones only: the cost of
  // an instant follows the processes alive, not all that ever were).
  std::vector<Candidate> cands;
  for (const ProcessId id : kernel_.live()) {
    const Process& proc = kernel_.process(id);
    if (proc.id == active_) continue;
    const ProcessStatus s = kernel_.EvaluateStatus(proc.id);
    if (s != Ctx(proc.id).last_status) SetStatus(proc.id, s);
    if (s != ProcessStatus::kReady) continue;
    if (world_.Buried(proc.id)) {
      // Its deployed object has others on top: not dispatchable until it is on top again.
      if (!Ctx(proc.id).buried_noted) Trace(proc.id, "buried", world_.DescribeBuried(proc.id));
      Ctx(proc.id).buried_noted = true;
      continue;
    }
    cands.push_back(MakeCandidate(proc.id));
  }
  bool active_can_continue = false;
  if (active_ != kNoProcess) {
    active_can_continue = mode_ == Mode::kRunning || kernel_.Next(active_).check.can_run;
    if (active_can_continue) cands.push_back(MakeCandidate(active_));
  }
  std::sort(cands.begin(), cands.end(),
            [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
  SchedulingInput in{cands, active_can_continue ? active_ : kNoProcess, slice_expired_};
  ProcessId chosen = policy_.Select(in);
  const bool expired = slice_expired_;
  slice_expired_ = false;

  if (chosen != kNoProcess && chosen == active_) {
    if (expired) {  // alone in the queue: a fresh slice, no switch
      EndSlice();
      if (mode_ == Mode::kRunning) NewSlice();
    }
    if (mode_ == Mode::kIdle) BeginNext(chosen);
    return;
  }
  // Tool commands of the running action take effect lazily; bring them up to now so that
  // an object grasped earlier in this action counts as held when deciding on a deploy slot.
  // A real robot lags the coordinator's clock: stop it first, and its report says what the
  // gripper really did.
  bool halted = false;
  if (chosen != kNoProcess && active_ != kNoProcess && mode_ == Mode::kRunning) {
    if (trajectories_) {
      HaltRunning(active_);
      halted = true;
    } else {
      ApplyTools(active_, Ctx(active_).progress + (now() - action_start_).ns());
    }
  }
  const auto& held = world_.held();
  if (chosen != kNoProcess && held && world_.held_by() != chosen && !world_.FreeSlot(chosen)) {
    // Nowhere to set the held object down: only its holder may use the robot.
    const ProcessId holder = world_.held_by();
    const bool holder_runnable =
        std::any_of(cands.begin(), cands.end(), [&](const Candidate& c) { return c.id == holder; });
    if (holder_runnable && holder == active_) {
      Trace(active_, "no_deploy_slot", "preemption refused");
      if (halted) {
        StartAction();  // on from where the robot stopped
      } else if (mode_ == Mode::kIdle) {
        BeginNext(active_);
      }
      return;
    }
    if (!holder_runnable) {
      // The holder waits and the object blocks the gripper: nobody can run until the holder can.
      if (active_ != kNoProcess) {
        Trace(holder, "no_deploy_slot", fmt::format("{} stays in the gripper", Id(*held)));
        Suspend(active_, active_can_continue);
      }
      return;
    }
    chosen = holder;
  }
  if (active_ != kNoProcess) Suspend(active_, active_can_continue);
  if (chosen == kNoProcess) return;
  SwitchTo(chosen);
}

void Coordinator::NewSlice() {
  slice_running_ = true;
  loop_.Schedule(now() + SimTime::Nanoseconds(*policy_.quantum_ns()),
                 Timer{Timer::Kind::kSliceExpiry, 0, ++slice_gen_});
}

void Coordinator::EndSlice() {
  slice_running_ = false;
  ++slice_gen_;
}

void Coordinator::Suspend(ProcessId p, bool could_continue) {
  ProcessContext& c = Ctx(p);
  if (mode_ == Mode::kRunning) HaltRunning(p);
  if (could_continue) {
    obs_.OnPreempted(p);
    Trace(p, "preempted",
          fmt::format("at {} s of the action", FormatSeconds(SimTime::Nanoseconds(c.progress))));
  }
  c.saved_pose = world_.tcp();
  kernel_.WithdrawPreemptive(p);
  EndSlice();
  active_ = kNoProcess;
  // An unstable release of the interrupted action is acted on at suspension.
  if (!c.unstable.empty() && HandleUnstable(p)) return;
  SetStatus(p, kernel_.EvaluateStatus(p));
}

void Coordinator::PreparePath(ProcessId p) {
  ProcessContext& c = Ctx(p);
  if (kernel_.process(p).current_transition && c.path) {
    // Interrupted: resume it, re-acquiring the preemptive resources withdrawn at suspension.
    kernel_.BeginTransition(p);
    return;
  }
  const std::size_t t = kernel_.BeginTransition(p);
  const auto& tr = kernel_.behavior_of(p).transitions()[t];
  auto resolve = [&](const std::string& ref) { return RefPose(kernel_, p, c, ref); };
  c.path = BuildTimedPath(tr, resolve, &kernel_.process(p).bindings, motion_, sc_.limits);
  c.progress = 0;
  c.next_tool = 0;
}

// ---- context switches -----------------------------------------------------------------------
DeployTarget Coordinator::ChooseDeposit(ProcessId q) const {
  const auto slot = world_.FreeSlot(q);
  Demand(slot.has_value(), "no free deploy slot");
  return physics_.ChooseSlot(*world_.held(), *slot, q);
}

void Coordinator::ApplyDeposit(const DeployTarget& target, const SwitchPlan& plan) {
  const ProcessId owner = world_.held_by();
  const ResourceIndex obj = *world_.held();
  obs_.OnMove(plan.moves.front(), now());
  kernel_.SetResourcePose(
      obj, Settle(owner, obj, target.pose, target.settled, true, now() + plan.deploy));
  world_.DepositHeld(target.slot);
  Ctx(owner).buried_noted = false;
  const std::size_t level = world_.stack(target.slot).size();
  Trace(owner, "deploy",
        fmt::format("{} -> {}[{}]{} ({} s)", Id(obj), sc_.deploy_areas[target.slot.first].id,
                    target.slot.second, level > 1 ? fmt::format(" level {}", level - 1) : "",
                    FormatSeconds(plan.deploy)));
}

void Coordinator::ApplyRegrasp(ProcessId p, ResourceIndex obj, const Pose& offset,
                               const SwitchPlan& plan) {
  for (const auto& m : plan.moves) {
    if (m.kind == MotionKind::kRegrasp) obs_.OnMove(m, now());
  }
  world_.Grasp(obj, p, offset);
}

void Coordinator::SwitchTo(ProcessId q) {
  ContextSwitch sw;
  sw.time = now();
  sw.from = last_dispatched_ == kNoProcess ? "" : kernel_.process(last_dispatched_).name;
  sw.to = kernel_.process(q).name;
  ProcessContext& c = Ctx(q);
  // What the switch must do: the deposit, the regrasp, the pose to restore.
  SwitchRequest req;
  req.tcp = world_.tcp();
  req.process = q;
  Notes notes;
  std::optional<DeployTarget> deposit;
  if (world_.held() && world_.held_by() != q) {
    deposit = ChooseDeposit(q);
    const ResourceIndex obj = *world_.held();
    const auto& stack = world_.stack(deposit->slot);
    std::vector<std::string> contacts;  // stacked: the object is set down on the one below
    if (!stack.empty()) contacts.push_back(Id(stack.back()));
    req.deposit = SwitchRequest::Deposit{world_.held_by(), Id(obj), deposit->pose,
                                         world_.grasp_offset(), contacts};
    if (trajectories_) {
      notes.emplace_back(
          obj, fmt::format("{}: in the gripper (held for {}; its deposit in "
                           "{}[{}] was not done)",
                           Id(obj), kernel_.process(world_.held_by()).name,
                           sc_.deploy_areas[deposit->slot.first].id, deposit->slot.second));
    }
  }
  const Deposit* own = world_.deposit(q);
  const bool from_slot = own != nullptr;  // (the pointer does not outlive the deposit below)
  std::optional<std::pair<ResourceIndex, Pose>> regrasp;
  if (from_slot) {
    Demand(!world_.Buried(q), "regrasp of a buried object");
    regrasp = std::make_pair(own->object, own->offset);
    if (trajectories_) {
      notes.emplace_back(
          own->object,
          fmt::format("{}: in deploy slot {}[{}] (its regrasp for {} was not done)",
                      Id(own->object), sc_.deploy_areas[own->area].id, own->slot, sw.to));
    }
  } else if (c.grasp_back) {
    // Rolled back while suspended: grasp the object again where it came to rest.
    regrasp = c.grasp_back;
    if (trajectories_) {
      notes.emplace_back(c.grasp_back->first,
                         fmt::format("{}: in the scene where it came to rest (its grasp again "
                                     "for {} was not done)",
                                     Id(c.grasp_back->first), sw.to));
    }
  }
  if (regrasp) {
    req.regrasp = SwitchRequest::Regrasp{q, Id(regrasp->first),
                                         kernel_.resources()[regrasp->first].pose, regrasp->second};
  }
  PreparePath(q);
  if (c.saved_pose) {
    req.target = *c.saved_pose;
  } else if (!c.path->abstract) {
    req.target = c.path->poses.front();
  }
  const SwitchPlan plan = planner_.Plan(req);
  sw.deploy = plan.deploy;
  sw.regrasp = plan.regrasp;
  sw.restore = plan.restore;

  // Apply it: 1. the deposit, 2. the activation and regrasp, 3. the restore.
  if (deposit) ApplyDeposit(*deposit, plan);
  SetStatus(q, ProcessStatus::kActive);
  active_ = q;
  obs_.OnActivated(q, now());
  Trace(q, "active");
  if (from_slot) {
    const Deposit d = world_.TakeDeposit(q);
    ApplyRegrasp(q, d.object, d.offset, plan);
    const std::size_t below = world_.stack({d.area, d.slot}).size();
    Trace(
        q, "regrasp",
        fmt::format("{} from {}[{}]{} ({} s)", Id(d.object), sc_.deploy_areas[d.area].id, d.slot,
                    below == 0 ? "" : fmt::format(" level {}", below), FormatSeconds(sw.regrasp)));
  } else if (regrasp) {
    c.grasp_back.reset();
    ApplyRegrasp(q, regrasp->first, regrasp->second, plan);
    Trace(q, "regrasp",
          fmt::format("{} where it came to rest ({} s)", Id(regrasp->first),
                      FormatSeconds(sw.regrasp)));
  }
  if (plan.restore > SimTime::Zero()) obs_.OnMove(plan.moves.back(), now());
  world_.set_tcp(plan.end);
  if (sw.restore > SimTime::Zero())
    Trace(q, "restore", fmt::format("{} s", FormatSeconds(sw.restore)));
  c.saved_pose.reset();
  const SimTime total = plan.total();
  const bool counted = last_dispatched_ != kNoProcess && last_dispatched_ != q;
  if (counted) Trace(q, "switch", fmt::format("from {} ({} s)", sw.from, FormatSeconds(total)));
  obs_.OnSwitch(sw, total, counted);
  last_dispatched_ = q;
  EndSlice();
  if (total > SimTime::Zero()) {
    mode_ = Mode::kSwitching;
    RobotCommand cmd = NewCommand(total);
    if (trajectories_) {
      cmd.label = fmt::format("switch {} -> {}", sw.from.empty() ? "(none)" : sw.from, sw.to);
      cmd.samples = plan.samples;
      cmd.gripper = plan.steps;
    }
    BeginCommand(std::move(cmd), std::move(notes));
  } else {
    StartAction();
  }
}

void Coordinator::BeginNext(ProcessId p) {
  ProcessContext& c = Ctx(p);
  SwitchRequest req;
  req.tcp = world_.tcp();
  req.process = p;
  req.last_kind = MotionKind::kConnect;
  Notes notes;
  const auto grasp_back = c.grasp_back;
  if (grasp_back) {
    // A rolled-back transition: first grasp the object again where it came to rest.
    const auto [obj, offset] = *grasp_back;
    c.grasp_back.reset();
    if (trajectories_) {
      notes.emplace_back(obj, fmt::format("{}: in the scene where it came to rest (its "
                                          "grasp again for {} was not done)",
                                          Id(obj), kernel_.process(p).name));
    }
    req.regrasp = SwitchRequest::Regrasp{p, Id(obj), kernel_.resources()[obj].pose, offset};
  }
  PreparePath(p);
  if (!c.path->abstract) req.target = c.path->poses.front();
  const SwitchPlan plan = planner_.Plan(req);
  if (grasp_back) {
    ApplyRegrasp(p, grasp_back->first, grasp_back->second, plan);
    Trace(p, "regrasp",
          fmt::format("{} where it came to rest ({} s)", Id(grasp_back->first),
                      FormatSeconds(plan.regrasp)));
  }
  if (plan.restore > SimTime::Zero()) obs_.OnMove(plan.moves.back(), now());
  world_.set_tcp(plan.end);
  const SimTime total = plan.total();
  if (total > SimTime::Zero()) {
    // A gap between consecutive segments (and a grasp after a rollback) is task motion.
    obs_.OnTaskMotion(total);
    mode_ = Mode::kSwitching;
    RobotCommand cmd = NewCommand(total);
    if (trajectories_) {
      cmd.label = fmt::format("connect {}", kernel_.process(p).name);
      cmd.samples = plan.samples;
      cmd.gripper = plan.steps;
    }
    BeginCommand(std::move(cmd), std::move(notes));
    return;
  }
  StartAction();
}

// ---- the end --------------------------------------------------------------------------------
void Coordinator::Finish(RunResult& result) {
  obs_.OnRunEnd();
  result.end_time = now();
  result.events = loop_.events();
  bool all_done = true;
  for (const auto& proc : kernel_.processes()) {
    if (proc.status == ProcessStatus::kTerminated) continue;
    all_done = false;
    SetStatus(proc.id, Ctx(proc.id).last_status);  // close the open interval
  }
  if (!all_done && outcome_ == RunOutcome::kCompleted) outcome_ = RunOutcome::kStuck;
  if (outcome_ == RunOutcome::kStuck || outcome_ == RunOutcome::kTimeLimit) {
    report_.push_back(
        outcome_ == RunOutcome::kStuck
            ? fmt::format("stuck at {} s: no process can ever run again", FormatSeconds(now()))
            : fmt::format("time limit reached at {} s", FormatSeconds(now())));
    for (const auto& proc : kernel_.processes()) {
      if (proc.status == ProcessStatus::kTerminated) continue;
      if (world_.Buried(proc.id)) {
        report_.push_back(world_.DescribeBuried(proc.id) + ": it cannot be regrasped first");
        continue;
      }
      for (auto& line : kernel_.DescribeWait(proc.id)) report_.push_back(line);
    }
    if (world_.held() && !world_.FreeSlot()) {
      report_.push_back(fmt::format("the gripper holds {} for {} and no deploy slot is free",
                                    Id(*world_.held()), kernel_.process(world_.held_by()).name));
    }
    for (const auto& line : report_) Trace(kNoProcess, "stuck", line);
  }
  result.outcome = outcome_;
  result.report = std::move(report_);
}

}  // namespace robosched::engine
