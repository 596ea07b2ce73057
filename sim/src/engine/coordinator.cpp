// The coordinator's decision: processes created, statuses refreshed, the policy asked, and the
// choice carried out (suspend, context switch, the next transition). The robot's side of the
// coordinator (actions, tools, faults, placements) is in coordinator_actions.cpp.
#include "robosched/sim/engine/coordinator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdlib>

namespace robosched::engine {

void Coordinator::Demand(bool ok, const char* what) {
  if (!ok) {
    fmt::print(stderr, "robosched: broken invariant: {}\n", what);
    std::abort();
  }
}

Coordinator::Coordinator(const CoordinatorParts& parts)
    : CoordinatorParts(parts),
      list_(dynamic_cast<ObserverList*>(&parts.observer)),
      trajectories_(parts.robot.wants_trajectories()),
      tracing_(parts.observer.wants_trace()),
      needs_nominal_(parts.policy.rank_key() == RankKey::kRemaining ||
                     parts.policy.rank_key() == RankKey::kAll),
      rank_(parts.policy.rank_key()),
      stamp_order_(rank_ == RankKey::kStamp),
      quantum_(parts.policy.quantum_ns()) {
  ctx_.reserve(parts.kernel.behaviors().size());  // about one process per behavior
  if (scenario.rr_new_process == RrNewProcess::kHead && policy.quantum_ns()) {
    // Room below the tail's stamps for the newcomers queued at the head.
    next_stamp_ = head_stamp_ = std::uint64_t{1} << 62;
  }
}

void Coordinator::Run(RunResult& result) {
  std::vector<SimTime> arrivals;
  arrivals.reserve(scenario.objects.size());
  for (const ScenarioObject& o : scenario.objects)
    arrivals.push_back(SimTime::Seconds(o.arrival_s));
  loop.ScheduleArrivals(arrivals);
  if (loop.Run(*this) == LoopEnd::kTimeLimit) outcome_ = RunOutcome::kTimeLimit;
  Finish(result);
}

void Coordinator::WriteTrace(ProcessId p, const char* event, std::string_view detail) {
  TraceEvent e;
  e.time = trace_at_ ? *trace_at_ : now();
  if (p != kNoProcess) {
    e.process = kernel.process(p).name;
    e.behavior = kernel.behavior_of(p).name();
  }
  e.event = event;
  e.detail = std::string(detail);
  observer.OnTrace(e);
}

void Coordinator::SetStatus(ProcessId p, ProcessStatus s) {
  ProcessContext& c = Ctx(p);
  Observe([&](auto& o) { o.OnStatusSpent(p, c.last_status, now() - c.since); });
  c.since = now();
  if (s != c.last_status && s != ProcessStatus::kActive && s != ProcessStatus::kTerminated) {
    Trace(p, s == ProcessStatus::kReady ? "ready" : "blocked");
  }
  if (s == ProcessStatus::kReady && c.last_status != ProcessStatus::kReady && !c.restamped)
    Stamp(p);
  c.last_status = s;
  if (s == ProcessStatus::kReady) {
    if (c.queue_token == 0) Enqueue(p);
  } else if (c.queue_token != 0) {
    Dequeue(p);
  }
  if (s != ProcessStatus::kTerminated) kernel.SetStatus(p, s);
}

// ---- the ready queue ------------------------------------------------------------------------
std::int64_t Coordinator::RankValue(ProcessId p) {
  switch (rank_) {
    case RankKey::kPriority:
      return kernel.behaviors()[kernel.process(p).behavior].priority;
    case RankKey::kRemaining:
      // A process waits with its action stopped: its remaining time is fixed until it runs.
      return RemainingNominal(kernel, p, Ctx(p), 0);
    case RankKey::kStamp:
    case RankKey::kAll:
      break;
  }
  return 0;
}

[[gnu::always_inline]] inline void Coordinator::Enqueue(ProcessId p) {
  ProcessContext& c = Ctx(p);
  c.queue_token = next_token_++;
  ++queued_;
  if (stamp_order_) {
    // Stamps mostly grow: the entry goes at the back (rr_new_process head: the front).
    auto& stamped = stamped_;
    const Queued e{0, c.stamp, p, c.queue_token};
    if (stamped.empty() || Later{}(e, stamped.back())) {
      stamped.push_back(e);
    } else if (Later{}(stamped.front(), e)) {
      stamped.push_front(e);
    } else {
      stamped.insert(
          std::upper_bound(stamped.begin(), stamped.end(), e,
                           [](const Queued& a, const Queued& b) { return Later{}(b, a); }),
          e);
    }
    return;
  }
  queue_.push_back({RankValue(p), c.stamp, p, c.queue_token});
  std::push_heap(queue_.begin(), queue_.end(), Later{});
}

inline void Coordinator::Dequeue(ProcessId p) {
  Ctx(p).queue_token = 0;
  --queued_;
  const auto stale = [&](const Queued& q) { return !Current(q); };
  if (stamp_order_) {
    if (stamped_.size() > 2 * queued_ + 64) stamped_.erase_if(stale);  // keeps the order
    return;
  }
  if (queue_.size() > 2 * queued_ + 64) {  // mostly entries that left: rebuild
    std::erase_if(queue_, stale);
    std::make_heap(queue_.begin(), queue_.end(), Later{});
  }
}

[[gnu::always_inline]] inline Coordinator::Queued Coordinator::BestQueued() {
  Queued best{0, 0, kNoProcess, 0};
  if (stamp_order_) {
    auto& stamped = stamped_;
    while (!stamped.empty() && !Current(stamped.front())) stamped.pop_front();
    for (const Queued& q : stamped) {
      if (Current(q) && !world.Buried(q.id)) return q;  // (buried: it stays queued)
    }
    return best;
  }
  skipped_.clear();
  while (!queue_.empty()) {
    const Queued top = queue_.front();
    const bool current = Current(top);
    if (current && !world.Buried(top.id)) {
      best = top;
      break;
    }
    std::pop_heap(queue_.begin(), queue_.end(), Later{});
    queue_.pop_back();
    if (current) skipped_.push_back(top);  // buried: it stays queued
  }
  for (const Queued& q : skipped_) {
    queue_.push_back(q);
    std::push_heap(queue_.begin(), queue_.end(), Later{});
  }
  return best;
}

void Coordinator::AllQueued(std::vector<ProcessId>& out) const {
  out.clear();
  for (const Queued& q : queue_) {
    if (Current(q) && !world.Buried(q.id)) out.push_back(q.id);
  }
  std::sort(out.begin(), out.end());
}

// ---- the phases of one instant --------------------------------------------------------------
void Coordinator::OnArrival(std::size_t object) {
  const ScenarioObject& o = scenario.objects[object];
  const ResourceIndex r = kernel.AddResource(o.resource);
  world.SetPlace(r, Place::kScene);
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
  Observe([&](auto& o) { o.OnInstantEnd(active_, mode_ == Mode::kRunning); });
  return true;
}

// ---- dispatch -------------------------------------------------------------------------------
void Coordinator::Spawn() {
  const std::vector<ProcessId> created = kernel.SpawnProcesses();
  // rr_new_process head: this instant's newcomers ahead of every waiting process, in order.
  const bool head = head_stamp_ != 0;
  if (head) head_stamp_ -= created.size();
  std::uint64_t head_next = head_stamp_;
  for (ProcessId p : created) {
    ctx_.emplace_back();
    ProcessContext& c = Ctx(p);
    c.since = now();
    observer.OnCreated(p, kernel.process(p).name, kernel.behavior_of(p).name(), now());
    const auto& bindings = kernel.process(p).bindings;
    if (!spare_live_.empty()) {  // the storage of a terminated process
      c.frame_poses.Adopt(std::move(spare_live_.back().frame_poses));
      c.nominal = std::move(spare_live_.back().nominal);
      spare_live_.pop_back();
    }
    c.frame_poses.Reserve(bindings.size());
    for (const auto& [ref, r] : bindings) c.frame_poses.Set(ref, kernel.resources()[r].pose);
    // Every bound ref is in frame_poses already: it records nothing here, so a policy that
    // never reads remaining_ns can do without it.
    if (needs_nominal_)
      NominalDurations(kernel, p, c, motion, scenario.limits, scenario.home, c.nominal);
    if (head) {
      c.stamp = head_next++;
    } else {
      Stamp(p);
    }
    Enqueue(p);  // ready, until its status is evaluated
    if (tracing_) {
      std::vector<std::string> objs;
      for (const auto& [ref, r] : kernel.process(p).bindings) objs.push_back(ref + "=" + Id(r));
      Trace(p, "created", fmt::format("{}", fmt::join(objs, " ")));
    }
  }
}

void Coordinator::Restamp() {
  if (active_ == kNoProcess) return;
  Stamp(active_);
  Ctx(active_).restamped = true;
  restamped_ = active_;
}

bool Coordinator::PreemptibleNow() {
  if (scenario.preempt_at == PreemptAt::kInstant || mode_ != Mode::kRunning) {
    return scenario.preempt_at != PreemptAt::kGripperEmpty || !world.Holds(active_);
  }
  if (scenario.preempt_at == PreemptAt::kSegmentEnd) return false;  // the action's end wakes
  // gripper_empty: what the gripper holds now per the running action's tool commands (they
  // take effect lazily), and when the next release empties it.
  const ProcessContext& c = Ctx(active_);
  const std::int64_t at = c.progress + (now() - action_start_).ns();
  bool holds = world.Holds(active_);
  for (std::size_t k = c.next_tool; k < c.path->tools.size(); ++k) {
    const TimedPath::Tool& tool = c.path->tools[k];
    if (tool.at > at) {
      if (holds && tool.kind == ToolCommand::Kind::kOpen) {
        loop.Schedule(action_start_ + SimTime::Nanoseconds(tool.at - run_from_),
                      Timer{Timer::Kind::kWake, 0, 0});
        break;
      }
      continue;
    }
    if (tool.kind == ToolCommand::Kind::kOpen) {
      holds = false;
    } else if (tool.object && !world.held()) {
      holds = true;
    }
  }
  return !holds;
}

[[gnu::always_inline]] inline Candidate Coordinator::MakeCandidate(ProcessId p,
                                                                   const Queued* queued) {
  Candidate c;
  c.id = p;
  c.priority = kernel.behaviors()[kernel.process(p).behavior].priority;
  // Only a policy ranking by it or without a rank key reads remaining_ns (RankKey); a queued
  // process's is its queue key (fixed while it waits, see RankValue).
  if (rank_ == RankKey::kRemaining && queued != nullptr && p != active_) {
    c.remaining_ns = queued->key;
  } else if (rank_ == RankKey::kRemaining || rank_ == RankKey::kAll) {
    const std::int64_t running =
        p == active_ && mode_ == Mode::kRunning ? (now() - action_start_).ns() : 0;
    c.remaining_ns = RemainingNominal(kernel, p, Ctx(p), running);
  }
  c.queue_stamp = Ctx(p).stamp;
  return c;
}

void Coordinator::Dispatch() {
  const bool after = scenario.rr_arrival_order == RrArrivalOrder::kAfterPreempted;
  if (slice_expired_ && after) Restamp();
  Spawn();
  if (slice_expired_ && !after) Restamp();
  if (mode_ == Mode::kSwitching) return;

  // Refresh the lists of the processes that are not active: those whose status may have
  // changed (the kernel reports them) and those with a deposit (buried or not), in id order as
  // a scan of every live process would meet them; for the others nothing changed. So the cost
  // of an instant follows what happened in it, not the processes alive.
  visit_.swap(pending_);
  pending_.clear();
  kernel.TakeStatusChanges(visit_);
  const auto& depositors = world.depositors();
  if (!depositors.empty()) visit_.insert(visit_.end(), depositors.begin(), depositors.end());
  if (visit_.size() > 1) {  // (the usual instant reports at most one)
    std::sort(visit_.begin(), visit_.end());
    visit_.erase(std::unique(visit_.begin(), visit_.end()), visit_.end());
  }
  for (const ProcessId id : visit_) {
    if (kernel.process(id).status == ProcessStatus::kTerminated) continue;
    if (id == active_) {
      pending_.push_back(id);  // evaluated once it is no longer active
      continue;
    }
    const ProcessStatus s = kernel.EvaluateStatus(id);
    if (s != Ctx(id).last_status) SetStatus(id, s);
    if (s == ProcessStatus::kReady && world.Buried(id)) {
      // Its deployed object has others on top: not dispatchable until it is on top again.
      if (!Ctx(id).buried_noted && tracing_) Trace(id, "buried", world.DescribeBuried(id));
      Ctx(id).buried_noted = true;
    }
  }
  // The runnable processes the policy needs to see: with a rank key, the best of the ready
  // queue (it cannot choose another of them); else all of it. Then the active process.
  cands_.clear();
  if (rank_ == RankKey::kAll) {
    AllQueued(scratch_);
    for (const ProcessId id : scratch_) cands_.push_back(MakeCandidate(id));
  } else if (const Queued best = BestQueued(); best.id != kNoProcess) {
    cands_.push_back(MakeCandidate(best.id, &best));
  }
  bool active_can_continue = false;
  if (active_ != kNoProcess) {
    active_can_continue = mode_ == Mode::kRunning || kernel.CanRun(active_);
    if (active_can_continue) cands_.push_back(MakeCandidate(active_));
  }
  // In id order: with a rank key there are at most two (the best queued one, the active one).
  if (cands_.size() == 2) {
    if (cands_[1].id < cands_[0].id) std::swap(cands_[0], cands_[1]);
  } else if (cands_.size() > 2) {
    std::sort(cands_.begin(), cands_.end(),
              [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
  }
  SchedulingInput in{cands_, active_can_continue ? active_ : kNoProcess, slice_expired_};
  ProcessId chosen = policy.Select(in);
  const bool expired = slice_expired_;
  slice_expired_ = false;
  if (chosen != kNoProcess && chosen != active_ && active_can_continue && !PreemptibleNow()) {
    // Not a preemption point: the active process runs on and the decision is taken again at
    // the next instant (an expired slice stays expired until the switch).
    if (!deferred_ && tracing_)
      Trace(active_, "runs_on", fmt::format("preempt_at {}", ToString(scenario.preempt_at)));
    deferred_ = true;
    slice_expired_ = expired;
    if (mode_ == Mode::kIdle) {
      BeginNext(active_);
      if (mode_ == Mode::kRunning) PreemptibleNow();  // begun at once: the wake at its release
    }
    return;
  }
  deferred_ = false;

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
  const auto& held = world.held();
  if (chosen != kNoProcess && held && world.held_by() != chosen && !world.FreeSlot(chosen)) {
    // Nowhere to set the held object down: only its holder may use the robot.
    const ProcessId holder = world.held_by();
    const bool holder_runnable = holder == active_
                                     ? active_can_continue
                                     : Ctx(holder).queue_token != 0 && !world.Buried(holder);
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
        if (tracing_)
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

void Coordinator::Suspend(ProcessId p, bool could_continue) {
  ProcessContext& c = Ctx(p);
  if (mode_ == Mode::kRunning) HaltRunning(p);
  if (could_continue) {
    Observe([&](auto& o) { o.OnPreempted(p); });
    if (tracing_) {
      Trace(p, "preempted",
            fmt::format("at {} s of the action", FormatSeconds(SimTime::Nanoseconds(c.progress))));
    }
  }
  c.saved_pose = world.tcp();
  kernel.WithdrawPreemptive(p);
  EndSlice();
  active_ = kNoProcess;
  // An unstable release of the interrupted action is acted on at suspension.
  if (c.HasUnstable() && HandleUnstable(p)) return;
  // The status evaluated now is current: the kernel's reports of changes up to here need not
  // be evaluated again for `p` at the next decision (its suspension is one of them). The
  // reports of the others wait for that decision in pending_, as they would in the kernel.
  kernel.TakeStatusChanges(pending_);
  std::erase(pending_, p);
  SetStatus(p, kernel.EvaluateStatus(p));
}

void Coordinator::PreparePath(ProcessId p, const SwitchRequest* req) {
  ProcessContext& c = Ctx(p);
  if (kernel.process(p).current_transition && c.path) {
    // Interrupted: resume it, re-acquiring the preemptive resources withdrawn at suspension.
    kernel.BeginTransition(p);
    return;
  }
  const std::size_t t = kernel.BeginTransition(p);
  if (scenario.connect_from == ConnectFrom::kCurrent && !c.arm_anchored) {
    // The first transition: the arm frame is where the TCP is once the robot work before it
    // (a deposit) is done, not home; the nominal durations follow.
    AnchorArm(kernel, p, c, req != nullptr ? planner.Plan(*req).end : world.tcp());
    // (Also without needs_nominal_: it records the poses of the refs bound now, as it did.)
    NominalDurations(kernel, p, c, motion, scenario.limits, scenario.home, c.nominal);
  }
  const auto& tr = kernel.behavior_of(p).transitions()[t];
  // The resolver captures one reference: std::function keeps it in place, not on the heap.
  const struct {
    const Kernel& kernel;
    ProcessId p;
    ProcessContext& c;
  } env{kernel, p, c};
  const std::function<Pose(const std::string&)> resolve = [&env](const std::string& ref) {
    return RefPose(env.kernel, env.p, env.c, ref);
  };
  if (!c.path && !spare_paths_.empty()) {  // a done action's path, set in place
    c.path = std::move(spare_paths_.back());
    spare_paths_.pop_back();
  }
  c.path = BuildTimedPath(tr, resolve, &kernel.process(p).bindings, motion, scenario.limits);
  c.progress = 0;
  c.next_tool = 0;
}

// ---- context switches -----------------------------------------------------------------------
DeployTarget Coordinator::ChooseDeposit(ProcessId q, const std::optional<Pose>& onward) const {
  const auto order = world.DepositOrder(
      q, motion, onward, [this](const DeployArea& a) { return physics.SurfaceOf(a); });
  const auto slot = world.FirstWithRoom(order, q);
  Demand(slot.has_value(), "no free deploy slot");
  return physics.ChooseSlot(*world.held(), *slot, q, order);
}

void Coordinator::ApplyDeposit(const DeployTarget& target, const SwitchPlan& plan) {
  const ProcessId owner = world.held_by();
  const ResourceIndex obj = *world.held();
  observer.OnMove(plan.moves.front(), now());
  kernel.SetResourcePose(
      obj, Settle(owner, obj, target.pose, target.settled, true, now() + plan.deploy));
  world.DepositHeld(target.slot);
  Ctx(owner).buried_noted = false;
  if (!tracing_) return;
  const std::size_t level = world.stack(target.slot).size();
  Trace(owner, "deploy",
        fmt::format("{} -> {}[{}]{} ({} s)", Id(obj), scenario.deploy_areas[target.slot.first].id,
                    target.slot.second, level > 1 ? fmt::format(" level {}", level - 1) : "",
                    FormatSeconds(plan.deploy)));
}

void Coordinator::NoteGraspBack(ResourceIndex obj, const std::string& for_process,
                                Notes& notes) const {
  if (!trajectories_) return;
  notes.emplace_back(obj, fmt::format("{}: in the scene where it came to rest (its grasp again "
                                      "for {} was not done)",
                                      Id(obj), for_process));
}

void Coordinator::ApplyGraspBack(ProcessId p, const std::pair<ResourceIndex, Pose>& back,
                                 const SwitchPlan& plan) {
  ApplyRegrasp(p, back.first, back.second, plan);
  if (tracing_) {
    Trace(p, "regrasp",
          fmt::format("{} where it came to rest ({} s)", Id(back.first),
                      FormatSeconds(plan.regrasp)));
  }
}

void Coordinator::BeginPlan(const SwitchPlan& plan, std::string label, Notes notes) {
  mode_ = Mode::kSwitching;
  RobotCommand cmd = NewCommand(plan.total());
  if (trajectories_) {
    cmd.label = std::move(label);
    cmd.samples = plan.samples;
    cmd.gripper = plan.steps;
  }
  BeginCommand(cmd, &notes);
}

void Coordinator::ApplyRegrasp(ProcessId p, ResourceIndex obj, const Pose& offset,
                               const SwitchPlan& plan) {
  for (const auto& m : plan.moves) {
    if (m.kind == MotionKind::kRegrasp) observer.OnMove(m, now());
  }
  world.Grasp(obj, p, offset);
}

void Coordinator::SwitchTo(ProcessId q) {
  if (!trajectories_ && world.deposit(q) == nullptr && !Ctx(q).grasp_back() &&
      (!world.held() || world.held_by() == q)) {
    SwitchRestoreOnly(q);
    return;
  }
  // The record names the processes by id; their names are looked up only where needed.
  SwitchRecord sw;
  sw.time = now();
  sw.from = last_dispatched_;
  sw.to = q;
  const std::string& to_name = kernel.process(q).name;
  ProcessContext& c = Ctx(q);
  // What the switch must do: the deposit, the regrasp, the pose to restore.
  SwitchRequest req;
  req.tcp = world.tcp();
  req.process = q;
  Notes notes;
  const Deposit* own = world.deposit(q);
  const bool from_slot = own != nullptr;  // (the pointer does not outlive the deposit below)
  std::optional<std::pair<ResourceIndex, Pose>> regrasp;
  if (from_slot) {
    Demand(!world.Buried(q), "regrasp of a buried object");
    regrasp = std::make_pair(own->object, own->offset);
    if (trajectories_) {
      notes.emplace_back(
          own->object,
          fmt::format("{}: in deploy slot {}[{}] (its regrasp for {} was not done)",
                      Id(own->object), scenario.deploy_areas[own->area].id, own->slot, to_name));
    }
  } else if (c.grasp_back()) {
    // Rolled back while suspended: grasp the object again where it came to rest.
    regrasp = c.grasp_back();
    NoteGraspBack(regrasp->first, to_name, notes);
  }
  if (regrasp) {
    req.regrasp = SwitchRequest::Regrasp{q, Id(regrasp->first),
                                         kernel.resources()[regrasp->first].pose, regrasp->second};
  }
  std::optional<DeployTarget> deposit;
  const auto choose_deposit = [&](const std::optional<Pose>& onward) {
    if (!world.held() || world.held_by() == q) return;
    deposit = ChooseDeposit(q, onward);
    const ResourceIndex obj = *world.held();
    const auto& stack = world.stack(deposit->slot);
    std::vector<std::string> contacts;  // stacked: the object is set down on the one below
    if (!stack.empty()) contacts.push_back(Id(stack.back()));
    req.deposit = SwitchRequest::Deposit{world.held_by(), Id(obj), deposit->pose,
                                         world.grasp_offset(), contacts};
    if (trajectories_) {
      notes.emplace(
          notes.begin(), obj,
          fmt::format("{}: in the gripper (held for {}; its deposit in "
                      "{}[{}] was not done)",
                      Id(obj), kernel.process(world.held_by()).name,
                      scenario.deploy_areas[deposit->slot.first].id, deposit->slot.second));
    }
  };
  // With connect_from current a first transition is anchored where the deposit leaves the TCP,
  // so its slot is chosen before the path exists (by the deposit move alone); otherwise once
  // the switch's next pose is known: the regrasp, else the target.
  const bool anchored_here = scenario.connect_from == ConnectFrom::kCurrent && !c.arm_anchored &&
                             !(kernel.process(q).current_transition && c.path);
  if (anchored_here) choose_deposit(std::nullopt);
  PreparePath(q, &req);
  if (c.saved_pose) {
    req.target = *c.saved_pose;
  } else if (!c.path->abstract) {
    req.target = c.path->poses.front();
  }
  if (!anchored_here) {
    std::optional<Pose> onward = req.target;
    if (req.regrasp) onward = req.regrasp->object_pose * req.regrasp->offset.Inverse();
    choose_deposit(onward);
  }
  const SwitchPlan plan = planner.Plan(req);
  sw.deploy = plan.deploy;
  sw.regrasp = plan.regrasp;
  sw.restore = plan.restore;

  // Apply it: 1. the deposit, 2. the activation and regrasp, 3. the restore.
  if (deposit) ApplyDeposit(*deposit, plan);
  SetStatus(q, ProcessStatus::kActive);
  active_ = q;
  Observe([&](auto& o) { o.OnActivated(q, now()); });
  Trace(q, "active");
  if (from_slot) {
    const Deposit d = world.TakeDeposit(q);
    ApplyRegrasp(q, d.object, d.offset, plan);
    if (tracing_) {
      const std::size_t below = world.stack({d.area, d.slot}).size();
      Trace(q, "regrasp",
            fmt::format("{} from {}[{}]{} ({} s)", Id(d.object), scenario.deploy_areas[d.area].id,
                        d.slot, below == 0 ? "" : fmt::format(" level {}", below),
                        FormatSeconds(sw.regrasp)));
    }
  } else if (regrasp) {
    c.rollback->grasp_back.reset();
    ApplyGraspBack(q, *regrasp, plan);
  }
  if (plan.restore > SimTime::Zero()) observer.OnMove(plan.moves.back(), now());
  world.set_tcp(plan.end);
  if (sw.restore > SimTime::Zero() && tracing_)
    Trace(q, "restore", fmt::format("{} s", FormatSeconds(sw.restore)));
  c.saved_pose.reset();
  const SimTime total = plan.total();
  const bool counted = last_dispatched_ != kNoProcess && last_dispatched_ != q;
  if (counted && tracing_) {
    const std::string& from = kernel.process(last_dispatched_).name;
    Trace(q, "switch",
          plan.overhead > SimTime::Zero()
              ? fmt::format("from {} ({} s, overhead {} s)", from, FormatSeconds(total),
                            FormatSeconds(plan.overhead))
              : fmt::format("from {} ({} s)", from, FormatSeconds(total)));
  }
  Observe([&](auto& o) { o.OnSwitch(sw, total, counted); });
  last_dispatched_ = q;
  EndSlice();
  if (total > SimTime::Zero()) {
    BeginPlan(plan,
              trajectories_ ? fmt::format("switch {} -> {}",
                                          sw.from == kNoProcess
                                              ? std::string_view("(none)")
                                              : std::string_view(kernel.process(sw.from).name),
                                          to_name)
                            : std::string(),
              std::move(notes));
  } else {
    StartAction();
  }
}

namespace {
/// Bitwise the same pose (a motion model is a function of the bits it is given).
bool SamePose(const Pose& a, const Pose& b) {
  const auto same = [](double x, double y) {
    return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
  };
  for (int i = 0; i < 3; ++i) {
    if (!same(a.position[i], b.position[i])) return false;
  }
  for (int i = 0; i < 4; ++i) {
    if (!same(a.orientation.coeffs()[i], b.orientation.coeffs()[i])) return false;
  }
  return true;
}
}  // namespace

inline SimTime Coordinator::RestoreDuration(const Pose& from, const Pose& to) {
  if (restore_memo_ && SamePose(restore_memo_->from, from) && SamePose(restore_memo_->to, to))
    return restore_memo_->duration;
  const SimTime d = motion.MoveDuration(from, to);
  restore_memo_ = RestoreMemo{from, to, d};
  return d;
}

void Coordinator::SwitchRestoreOnly(ProcessId q) {
  ProcessContext& c = Ctx(q);
  PreparePath(q, nullptr);  // nothing to deposit or regrasp before it
  // The plan of such a request (ContextSwitchPlanner::Plan): no overhead, deploy or regrasp;
  // the restore move to the saved pose, else the path's first pose, else none.
  const Pose& tcp = world.tcp();  // (not used once set below)
  const Pose end = c.saved_pose ? *c.saved_pose : !c.path->abstract ? c.path->poses.front() : tcp;
  const SimTime restore = RestoreDuration(tcp, end);
  SetStatus(q, ProcessStatus::kActive);
  active_ = q;
  Observe([&](auto& o) { o.OnActivated(q, now()); });
  Trace(q, "active");
  if (restore > SimTime::Zero()) {
    observer.OnMove(
        ContextSwitchPlanner::LastMove(tcp, end, q, MotionKind::kRestore, SimTime::Zero(), restore),
        now());
  }
  world.set_tcp(end);
  if (restore > SimTime::Zero() && tracing_)
    Trace(q, "restore", fmt::format("{} s", FormatSeconds(restore)));
  c.saved_pose.reset();
  const bool counted = last_dispatched_ != kNoProcess && last_dispatched_ != q;
  if (counted && tracing_) {
    Trace(q, "switch",
          fmt::format("from {} ({} s)", kernel.process(last_dispatched_).name,
                      FormatSeconds(restore)));
  }
  SwitchRecord sw;
  sw.time = now();
  sw.from = last_dispatched_;
  sw.to = q;
  sw.restore = restore;
  Observe([&](auto& o) { o.OnSwitch(sw, restore, counted); });
  last_dispatched_ = q;
  EndSlice();
  if (restore > SimTime::Zero()) {
    mode_ = Mode::kSwitching;
    BeginCommand(NewCommand(restore));
  } else {
    StartAction();
  }
}

void Coordinator::BeginNext(ProcessId p) {
  ProcessContext& c = Ctx(p);
  SwitchRequest req;
  req.tcp = world.tcp();
  req.process = p;
  req.last_kind = MotionKind::kConnect;
  Notes notes;
  const auto grasp_back = c.grasp_back();
  if (grasp_back) {
    // A rolled-back transition: first grasp the object again where it came to rest.
    const auto [obj, offset] = *grasp_back;
    c.rollback->grasp_back.reset();
    NoteGraspBack(obj, kernel.process(p).name, notes);
    req.regrasp = SwitchRequest::Regrasp{p, Id(obj), kernel.resources()[obj].pose, offset};
  }
  PreparePath(p, &req);
  if (!c.path->abstract) req.target = c.path->poses.front();
  const SwitchPlan plan = planner.Plan(req);
  if (grasp_back) ApplyGraspBack(p, *grasp_back, plan);
  if (plan.restore > SimTime::Zero()) observer.OnMove(plan.moves.back(), now());
  world.set_tcp(plan.end);
  const SimTime total = plan.total();
  if (total > SimTime::Zero()) {
    // A gap between consecutive segments (and a grasp after a rollback) is task motion.
    Observe([&](auto& o) { o.OnTaskMotion(total); });
    BeginPlan(plan,
              trajectories_ ? fmt::format("connect {}", kernel.process(p).name) : std::string(),
              std::move(notes));
    return;
  }
  StartAction();
}

// ---- the end --------------------------------------------------------------------------------
void Coordinator::Finish(RunResult& result) {
  observer.OnRunEnd();
  result.end_time = now();
  result.events = loop.events();
  bool all_done = true;
  for (const auto& proc : kernel.processes()) {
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
    for (const auto& proc : kernel.processes()) {
      if (proc.status == ProcessStatus::kTerminated) continue;
      if (world.Buried(proc.id)) {
        report_.push_back(world.DescribeBuried(proc.id) + ": it cannot be regrasped first");
        continue;
      }
      for (auto& line : kernel.DescribeWait(proc.id)) report_.push_back(line);
    }
    if (world.held() && !world.FreeSlot()) {
      report_.push_back(fmt::format("the gripper holds {} for {} and no deploy slot is free",
                                    Id(*world.held()), kernel.process(world.held_by()).name));
    }
    for (const auto& line : report_) Trace(kNoProcess, "stuck", line);
  }
  result.outcome = outcome_;
  result.report = std::move(report_);
}

}  // namespace robosched::engine
