#pragma once
/// @file coordinator.hpp
/// The coordinator of the paper's executor: at each instant it asks the scheduler kernel for
/// the processes and their status, lets the policy decide, and carries the decision out:
/// dispatch, preemption (suspend), context switches (planned by the ContextSwitchPlanner and
/// applied here to the workcell state), task actions as robot commands, the robot's events
/// (done, faults, perception) and unstable placements (fail, retry, continue). It has no
/// geometry of its own: paths come from the process context, slots and stacks from the
/// workcell state, physics from the placement adapter. Part of the simulator engine
/// (docs/architecture.md).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "robosched/scheduler/kernel.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/engine/event_loop.hpp"
#include "robosched/sim/engine/head_queue.hpp"
#include "robosched/sim/engine/observer.hpp"
#include "robosched/sim/engine/placement_adapter.hpp"
#include "robosched/sim/engine/process_context.hpp"
#include "robosched/sim/engine/switch_planner.hpp"
#include "robosched/sim/engine/workcell_state.hpp"

namespace robosched::engine {

/// The parts the coordinator works with; all outlive it.
struct CoordinatorParts {
  const Scenario& scenario;
  const SchedulingPolicy& policy;
  const MotionModel& motion;
  Kernel& kernel;
  WorkcellState& world;
  const PlacementAdapter& physics;
  const ContextSwitchPlanner& planner;
  EventLoop& loop;
  RobotPort& robot;
  EngineObserver& observer;
};

/// One run. Not copyable. It works with its parts under their names in CoordinatorParts.
class Coordinator final : public InstantHandler, private CoordinatorParts {
 public:
  explicit Coordinator(const CoordinatorParts& parts);
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  /// Runs the episode; fills outcome, report, end time and event count of `result`.
  void Run(RunResult& result);
  /// Per process id (for the invariant checks).
  const std::vector<ProcessContext>& contexts() const { return ctx_; }

  // InstantHandler
  void OnArrival(std::size_t object) override;
  void OnRobotEvent(const RobotEvent& event) override;
  void OnSliceExpiry(std::uint64_t generation) override;
  bool Decide() override;

 private:
  enum class Mode { kIdle, kSwitching, kRunning };
  using Notes = std::vector<std::pair<ResourceIndex, std::string>>;

  /// Calls `hook(o)` with o the observer: as the ObserverList it is in a simulation run (its
  /// class is final, so the per-slice hooks inline), else through the base.
  template <typename Hook>
  void Observe(const Hook& hook) {
    if (list_ != nullptr) {
      hook(*list_);
    } else {
      hook(observer);
    }
  }
  /// Aborts on a broken invariant, saying which.
  static void Demand(bool ok, const char* what);
  SimTime now() const { return loop.now(); }
  ProcessContext& Ctx(ProcessId p) { return ctx_[static_cast<std::size_t>(p)]; }
  const std::string& Id(ResourceIndex r) const { return kernel.resources()[r].id; }
  /// A trace line. Callers that format its detail do so only when tracing_ is set; without
  /// tracing the call is a test of it, inline.
  void Trace(ProcessId p, const char* event, std::string_view detail = {}) {
    if (tracing_) WriteTrace(p, event, detail);
  }
  void WriteTrace(ProcessId p, const char* event, std::string_view detail);
  void SetStatus(ProcessId p, ProcessStatus s);
  void Stamp(ProcessId p) { Ctx(p).stamp = next_stamp_++; }

  // ---- the ready queue: the processes whose status is ready, ordered by the policy's rank
  // key, queue stamp and id (a binary heap; ranked by the stamp alone, a sorted HeadQueue, as
  // stamps mostly grow; entries of processes that left it are skipped)
  struct Queued {
    std::int64_t key;
    std::uint64_t stamp;
    ProcessId id;
    std::uint64_t token;  ///< Matches the process's queue_token while it is queued.
  };
  /// The heap's order, as a function object so that the heap algorithms inline it.
  struct Later {
    bool operator()(const Queued& a, const Queued& b) const {
      return std::tie(a.key, a.stamp, a.id) > std::tie(b.key, b.stamp, b.id);
    }
  };
  // (The members used in coordinator.cpp alone are defined inline there, so that they inline.)
  void Enqueue(ProcessId p);
  void Dequeue(ProcessId p);
  bool Current(const Queued& q) const {
    return ctx_[static_cast<std::size_t>(q.id)].queue_token == q.token;
  }
  /// The entry of the first queued process that is not buried (id kNoProcess: none).
  Queued BestQueued();
  /// Every queued process that is not buried, in id order (a policy without rank key).
  void AllQueued(std::vector<ProcessId>& out) const;
  /// The ready process's key for the policy's RankKey (its queue key while it waits).
  std::int64_t RankValue(ProcessId p);

  // ---- the decision (coordinator.cpp) -----------------------------------------------------
  void Dispatch();
  void Spawn();
  void Restamp();
  /// Whether the scenario's preempt_at lets the active process be preempted now; if not, and
  /// its gripper empties later in the running action, the loop wakes then.
  bool PreemptibleNow();
  /// `queued`: p's ready-queue entry, when it is the best queued one.
  Candidate MakeCandidate(ProcessId p, const Queued* queued = nullptr);
  void Suspend(ProcessId p, bool could_continue);
  void SwitchTo(ProcessId q);
  /// SwitchTo when nothing is deposited or regrasped and the robot wants no trajectory: at
  /// most the restore move, without a request to the planner (the same effects and records).
  void SwitchRestoreOnly(ProcessId q);
  /// motion.MoveDuration(from, to), remembered for the last poses asked (the motion model is
  /// immutable; a restore often repeats the one before, e.g. abstract jobs: home to home).
  SimTime RestoreDuration(const Pose& from, const Pose& to);
  void BeginNext(ProcessId p);
  /// Begins (or resumes) `p`'s transition and realises its path; `req` is the robot work
  /// before it (connect_from current: the arm refs of a first transition are anchored where
  /// that work leaves the TCP; nullptr: none, the TCP stays where it is).
  void PreparePath(ProcessId p, const SwitchRequest* req);
  /// The deposit of the held object for a switch to `q`: where it goes, after the scenario's
  /// `deploy`; `onward` is where the switch moves after the deposit (nullopt: it stays there).
  DeployTarget ChooseDeposit(ProcessId q, const std::optional<Pose>& onward) const;
  /// Applies the deposit of a plan: the object settles in its slot for its holder.
  void ApplyDeposit(const DeployTarget& target, const SwitchPlan& plan);
  /// Applies a regrasp of a plan: `obj` is in the gripper for `p`.
  void ApplyRegrasp(ProcessId p, ResourceIndex obj, const Pose& offset, const SwitchPlan& plan);
  /// For the robot: what the grasp of `obj` again where it came to rest means if not done.
  void NoteGraspBack(ResourceIndex obj, const std::string& for_process, Notes& notes) const;
  /// Applies the grasp again of a rolled-back object where it came to rest.
  void ApplyGraspBack(ProcessId p, const std::pair<ResourceIndex, Pose>& back,
                      const SwitchPlan& plan);
  /// Begins the robot command of a plan's moves; `label` is for robots that want trajectories.
  void BeginPlan(const SwitchPlan& plan, std::string label, Notes notes);
  void NewSlice() {
    slice_running_ = true;
    loop.Schedule(now() + SimTime::Nanoseconds(*quantum_),
                  Timer{Timer::Kind::kSliceExpiry, 0, ++slice_gen_});
  }
  void EndSlice() {
    slice_running_ = false;
    ++slice_gen_;
  }
  void Finish(RunResult& result);
  /// ProcessContext::ReleaseLive for a terminated process, its storage kept in spare_live_
  /// (unless kSpares are kept already).
  void ReleaseLive(ProcessContext& c) {
    if (spare_live_.size() < kSpares) {
      c.nominal.clear();
      spare_live_.push_back({c.frame_poses.TakeStorage(), std::move(c.nominal)});
    }
    c.ReleaseLive();
  }

  // ---- the robot's side (coordinator_actions.cpp) -----------------------------------------
  /// Begins `cmd` on the robot; `notes` (moved from): what each of its gripper steps means if
  /// not done (none: a command without such notes).
  void BeginCommand(const RobotCommand& cmd, Notes* notes = nullptr);
  RobotCommand NewCommand(SimTime duration);
  void StartAction();
  void FinishAction();
  void HaltRunning(ProcessId p);
  /// Applies the tool commands of p's path up to `upto` ns into it (inline: most paths have
  /// none left).
  void ApplyTools(ProcessId p, std::int64_t upto) {
    const ProcessContext& c = Ctx(p);
    if (c.path && c.next_tool < c.path->tools.size()) ApplyToolsUpTo(p, upto);
  }
  void ApplyToolsUpTo(ProcessId p, std::int64_t upto);
  void ApplyToolSteps(ProcessId p, std::size_t done);
  void ApplyTool(ProcessId p);
  void Fault(const RobotEvent& e);
  void Perceive(const RobotEvent& e);
  bool HandleUnstable(ProcessId p);
  std::string RollBack(ProcessId p);
  void FailProcess(ProcessId p, const std::string& why, const std::vector<ResourceIndex>& objects);
  /// Where a released object comes to rest; records the placement and reports instability.
  Pose Settle(ProcessId p, ResourceIndex obj, const Pose& released,
              std::optional<PlacementResult> known, bool deploy,
              std::optional<SimTime> at = std::nullopt);

  ObserverList* const list_;  ///< The observer, when it is an ObserverList (else nullptr).
  const bool trajectories_;   ///< The robot wants samples and gripper steps with commands.
  const bool tracing_;        ///< Someone wants trace lines.
  /// The policy reads Candidate::remaining_ns (RankKey kRemaining or kAll): only then are the
  /// nominal durations of a process's transitions computed.
  const bool needs_nominal_;

  std::vector<ProcessContext> ctx_;  ///< Per process id.
  Mode mode_ = Mode::kIdle;
  ProcessId active_ = kNoProcess;
  /// The process whose ready-queue stamp was renewed at this instant's slice expiry.
  ProcessId restamped_ = kNoProcess;
  ProcessId last_dispatched_ = kNoProcess;
  SimTime action_start_;
  std::int64_t run_from_ = 0;  ///< Path progress (ns) when the running action (re)started.
  std::uint64_t next_command_ = 1;
  std::uint64_t robot_cmd_ = 0;     ///< The command running on the robot (0: none).
  std::size_t cmd_first_tool_ = 0;  ///< Running task command: its first path tool.
  Notes switch_notes_;    ///< Running switch command: what each gripper step means if not done.
  bool stopped_ = false;  ///< A fault stopped the run.
  std::uint64_t slice_gen_ = 0;
  std::uint64_t next_stamp_ = 0;
  std::uint64_t head_stamp_ = 0;  ///< rr_new_process head: newcomers' stamps count down.
  bool deferred_ = false;         ///< A preemption waits for the point preempt_at allows.
  bool slice_running_ = false;
  bool slice_expired_ = false;
  std::optional<SimTime> trace_at_;  ///< Time of the trace events being written, if not now.
  const RankKey rank_;
  const bool stamp_order_;  ///< rank_ is kStamp: the queue is stamped_, not queue_.
  const std::optional<std::int64_t> quantum_;  ///< policy.quantum_ns() (a policy is immutable).
  std::vector<Queued> queue_;                  ///< A min-heap by Later.
  struct RestoreMemo {
    Pose from, to;
    SimTime duration;
  };
  std::optional<RestoreMemo> restore_memo_;  ///< RestoreDuration's last answer.
  /// At most this many spare paths and live storages are kept (a run that ends with many
  /// processes terminating and none created would otherwise keep them all, adding to its peak
  /// heap; a steady run creates as many as terminate).
  static constexpr std::size_t kSpares = 8;
  /// The paths of the actions done (emptied), kept for the next paths PreparePath realises
  /// (their boxes are reused, not allocated and freed per action).
  std::vector<Boxed<TimedPath>> spare_paths_;
  /// The storage of what only a live process needs, kept when one terminates (ReleaseLive)
  /// for the processes Spawn creates.
  struct LiveStorage {
    FramePoses::Storage frame_poses;
    std::vector<std::int64_t> nominal;  ///< Empty.
  };
  std::vector<LiveStorage> spare_live_;
  /// Sorted by Later, least first (only with stamp_order_).
  HeadQueue<Queued> stamped_;
  std::size_t queued_ = 0;  ///< Processes queued (entries with a current token).
  std::uint64_t next_token_ = 1;
  /// Dispatch's lists; pending_: the processes the next decision refreshes besides the kernel's
  /// new reports (an active process reported, the reports taken at a suspension).
  std::vector<ProcessId> visit_, pending_, scratch_;
  std::vector<Candidate> cands_;
  std::vector<Queued> skipped_;
  RunOutcome outcome_ = RunOutcome::kCompleted;
  std::vector<std::string> report_;
};

}  // namespace robosched::engine
