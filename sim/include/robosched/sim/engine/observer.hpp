#pragma once
/// @file observer.hpp
/// What the engine tells the outside while it runs: trace lines, process lifecycle and robot
/// time (the paper's metrics), placements, robot motions (for validation) and the end of each
/// instant (invariant checks). Observers only watch; the coordinator never asks them anything.
/// Which observers run is chosen once per run (SimOptions), not at every event. Part of the
/// simulator engine (docs/architecture.md).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "robosched/scheduler/status.hpp"
#include "robosched/sim/engine/process_context.hpp"
#include "robosched/sim/engine/switch_planner.hpp"
#include "robosched/sim/simulator.hpp"

namespace robosched::engine {

/// A context switch as the engine reports it: the processes by id (MetricsRecorder names them
/// when it assembles the result's ContextSwitch list). Copyable value.
struct SwitchRecord {
  SimTime time;
  ProcessId from = kNoProcess;  ///< The process dispatched before (kNoProcess: none).
  ProcessId to = kNoProcess;
  SimTime deploy, regrasp, restore;  ///< As in ContextSwitch.
};

/// Every hook has a no-op default. Not copyable through the base.
class EngineObserver {
 public:
  virtual ~EngineObserver() = default;

  /// True when the observer wants trace lines (they are only built when someone does).
  virtual bool wants_trace() const { return false; }
  virtual void OnTrace(const TraceEvent& /*event*/) {}

  // ---- process lifecycle ------------------------------------------------------------------
  virtual void OnCreated(ProcessId /*p*/, const std::string& /*name*/,
                         const std::string& /*behavior*/, SimTime /*now*/) {}
  /// `p` leaves status `from` after `spent` in it.
  virtual void OnStatusSpent(ProcessId /*p*/, ProcessStatus /*from*/, SimTime /*spent*/) {}
  virtual void OnActivated(ProcessId /*p*/, SimTime /*now*/) {}
  virtual void OnPreempted(ProcessId /*p*/) {}
  virtual void OnRetry(ProcessId /*p*/) {}
  virtual void OnTerminated(ProcessId /*p*/, SimTime /*now*/) {}
  virtual void OnFailed(ProcessId /*p*/, SimTime /*now*/, const std::string& /*why*/) {}

  // ---- robot time and the world -----------------------------------------------------------
  virtual void OnTaskMotion(SimTime /*duration*/) {}
  /// A context switch's robot work of `total`; `counted`: a change of the active process.
  virtual void OnSwitch(const SwitchRecord& /*sw*/, SimTime /*total*/, bool /*counted*/) {}
  virtual void OnPlacement(const PlacementRecord& /*placement*/) {}

  // ---- robot motions ----------------------------------------------------------------------
  /// A free move of a plan that starts at `plan_start` (before the world changes by it).
  virtual void OnMove(const PlannedMove& /*move*/, SimTime /*plan_start*/) {}
  /// A task action of `p` starts (or resumes) at `start`, `from_ns` into its path.
  virtual void OnTaskBegin(ProcessId /*p*/, std::int64_t /*from_ns*/, SimTime /*start*/) {}
  /// The gripper closes on or opens from `object` `at_ns` into the running path.
  virtual void OnTool(std::int64_t /*at_ns*/, bool /*close*/, const std::string& /*object*/) {}
  /// The running task action stops `to_ns` into `path` (done or halted); `tcp` is the TCP
  /// pose before the action's end moves it.
  virtual void OnTaskEnd(ProcessId /*p*/, const TimedPath& /*path*/, std::int64_t /*to_ns*/,
                         const Pose& /*tcp*/) {}

  /// The run ended; only the end report (stuck, time limit) follows.
  virtual void OnRunEnd() {}

  // ---- checks -----------------------------------------------------------------------------
  /// The instant is over (after the decision); `running`: the active process's action runs.
  virtual void OnInstantEnd(ProcessId /*active*/, bool /*running*/) {}
};

/// The event trace (SimOptions::record_trace), passed on live to `on_trace` when given.
class TraceRecorder final : public EngineObserver {
 public:
  explicit TraceRecorder(std::function<void(const TraceEvent&)> on_trace = {})
      : on_trace_(std::move(on_trace)) {}
  bool wants_trace() const override { return true; }
  void OnTrace(const TraceEvent& event) override;
  /// Puts the trace in time order (gripper events applied late were written with earlier
  /// times); the end report comes after it.
  void OnRunEnd() override;
  std::vector<TraceEvent> Take() { return std::move(trace_); }

 private:
  std::function<void(const TraceEvent&)> on_trace_;
  std::vector<TraceEvent> trace_;
};

/// The paper's metrics: per-process times, switches, robot time, placements. Always on.
class MetricsRecorder final : public EngineObserver {
 public:
  /// Room for the metrics of `processes` processes (a hint: more may be created).
  void Reserve(std::size_t processes) { processes_.reserve(processes); }
  // The times of each process: created (ready from then), in each status, first active, end.
  void OnCreated(ProcessId p, const std::string& name, const std::string& behavior,
                 SimTime now) override;
  // (The hooks of every slice are defined here: ObserverList calls them directly, inline.)
  void OnStatusSpent(ProcessId p, ProcessStatus from, SimTime spent) override {
    ProcessMetrics& m = At(p);
    switch (from) {
      case ProcessStatus::kReady:
        m.ready_total += spent;
        break;
      case ProcessStatus::kActive:
        m.active_total += spent;
        break;
      case ProcessStatus::kBlocked:
        m.blocked_total += spent;
        break;
      case ProcessStatus::kTerminated:
        break;
    }
  }
  void OnActivated(ProcessId p, SimTime now) override {
    ProcessMetrics& m = At(p);
    if (m.first_active < SimTime::Zero()) m.first_active = now;
  }
  void OnTerminated(ProcessId p, SimTime now) override;
  void OnFailed(ProcessId p, SimTime now, const std::string& why) override;
  // What interrupted it.
  void OnPreempted(ProcessId p) override { ++At(p).preemptions; }
  void OnRetry(ProcessId p) override;
  // Robot time (task motion, context switches) and where objects came to rest.
  void OnTaskMotion(SimTime duration) override { task_motion_ += duration; }
  void OnSwitch(const SwitchRecord& sw, SimTime total, bool counted) override {
    switch_motion_ += total;
    if (counted) switches_.push_back(sw);
  }
  void OnPlacement(const PlacementRecord& placement) override;

  const ProcessMetrics& of(ProcessId p) const { return processes_.at(static_cast<size_t>(p)); }
  /// Fills the metrics of `result` at the end of the run at `now`: processes that never ran
  /// count as active at their creation (finished) or now; unfinished ones end now.
  void Finish(SimTime now, RunResult& result);

 private:
  ProcessMetrics& At(ProcessId p) { return processes_.at(static_cast<std::size_t>(p)); }
  std::vector<ProcessMetrics> processes_;  ///< Per process id.
  std::vector<SwitchRecord> switches_;     ///< The counted ones.
  std::vector<PlacementRecord> placements_;
  SimTime task_motion_, switch_motion_;
};

/// Forwards every hook to each observer: the metrics recorder first (SetMetrics; called
/// directly, it is the one observer of most runs), then the others in the order they were
/// added. Not copyable.
class ObserverList final : public EngineObserver {
 public:
  ObserverList() = default;
  ObserverList(const ObserverList&) = delete;
  ObserverList& operator=(const ObserverList&) = delete;
  /// The run's metrics recorder (at most one).
  void SetMetrics(MetricsRecorder& metrics) { metrics_ = &metrics; }
  void Add(EngineObserver& observer);

  bool wants_trace() const override { return !tracers_.empty(); }
  void OnTrace(const TraceEvent& event) override;
  void OnCreated(ProcessId p, const std::string& name, const std::string& behavior,
                 SimTime now) override;
  // (The hooks of every slice are inline: the coordinator calls them on the list directly.)
  void OnStatusSpent(ProcessId p, ProcessStatus from, SimTime spent) override {
    if (metrics_) metrics_->OnStatusSpent(p, from, spent);
    for (auto* o : all_) o->OnStatusSpent(p, from, spent);
  }
  void OnActivated(ProcessId p, SimTime now) override {
    if (metrics_) metrics_->OnActivated(p, now);
    for (auto* o : all_) o->OnActivated(p, now);
  }
  void OnPreempted(ProcessId p) override {
    if (metrics_) metrics_->OnPreempted(p);
    for (auto* o : all_) o->OnPreempted(p);
  }
  void OnRetry(ProcessId p) override;
  void OnTerminated(ProcessId p, SimTime now) override;
  void OnFailed(ProcessId p, SimTime now, const std::string& why) override;
  void OnTaskMotion(SimTime duration) override {
    if (metrics_) metrics_->OnTaskMotion(duration);
    for (auto* o : all_) o->OnTaskMotion(duration);
  }
  void OnSwitch(const SwitchRecord& sw, SimTime total, bool counted) override {
    if (metrics_) metrics_->OnSwitch(sw, total, counted);
    for (auto* o : all_) o->OnSwitch(sw, total, counted);
  }
  void OnPlacement(const PlacementRecord& placement) override;
  void OnMove(const PlannedMove& move, SimTime plan_start) override;
  void OnTaskBegin(ProcessId p, std::int64_t from_ns, SimTime start) override {
    for (auto* o : all_) o->OnTaskBegin(p, from_ns, start);
  }
  void OnTool(std::int64_t at_ns, bool close, const std::string& object) override;
  void OnTaskEnd(ProcessId p, const TimedPath& path, std::int64_t to_ns, const Pose& tcp) override {
    for (auto* o : all_) o->OnTaskEnd(p, path, to_ns, tcp);
  }
  void OnRunEnd() override;
  void OnInstantEnd(ProcessId active, bool running) override {
    for (auto* o : all_) o->OnInstantEnd(active, running);
  }

 private:
  MetricsRecorder* metrics_ = nullptr;
  std::vector<EngineObserver*> all_;  ///< Besides the metrics recorder.
  std::vector<EngineObserver*> tracers_;
};

}  // namespace robosched::engine
