#include "robosched/sim/engine/observer.hpp"

#include <algorithm>
#include <iterator>

namespace robosched::engine {

void ObserverList::Add(EngineObserver& observer) {
  all_.push_back(&observer);
  if (observer.wants_trace()) tracers_.push_back(&observer);
}

void ObserverList::OnTrace(const TraceEvent& event) {
  for (auto* o : tracers_) o->OnTrace(event);
}
void ObserverList::OnCreated(ProcessId p, const std::string& name, const std::string& behavior,
                             SimTime now) {
  if (metrics_) metrics_->OnCreated(p, name, behavior, now);
  for (auto* o : all_) o->OnCreated(p, name, behavior, now);
}
void ObserverList::OnRetry(ProcessId p) {
  if (metrics_) metrics_->OnRetry(p);
  for (auto* o : all_) o->OnRetry(p);
}
void ObserverList::OnTerminated(ProcessId p, SimTime now) {
  if (metrics_) metrics_->OnTerminated(p, now);
  for (auto* o : all_) o->OnTerminated(p, now);
}
void ObserverList::OnFailed(ProcessId p, SimTime now, const std::string& why) {
  if (metrics_) metrics_->OnFailed(p, now, why);
  for (auto* o : all_) o->OnFailed(p, now, why);
}
void ObserverList::OnPlacement(const PlacementRecord& placement) {
  if (metrics_) metrics_->OnPlacement(placement);
  for (auto* o : all_) o->OnPlacement(placement);
}
void ObserverList::OnMove(const PlannedMove& move, SimTime plan_start) {
  for (auto* o : all_) o->OnMove(move, plan_start);
}
void ObserverList::OnTool(std::int64_t at_ns, bool close, const std::string& object) {
  for (auto* o : all_) o->OnTool(at_ns, close, object);
}
void ObserverList::OnRunEnd() {
  for (auto* o : all_) o->OnRunEnd();
}

void TraceRecorder::OnTrace(const TraceEvent& event) {
  trace_.push_back(event);
  if (on_trace_) on_trace_(trace_.back());
}

void TraceRecorder::OnRunEnd() {
  std::stable_sort(trace_.begin(), trace_.end(),
                   [](const TraceEvent& a, const TraceEvent& b) { return a.time < b.time; });
}

void MetricsRecorder::OnCreated(ProcessId p, const std::string& name, const std::string& behavior,
                                SimTime now) {
  if (processes_.size() <= static_cast<std::size_t>(p))
    processes_.resize(static_cast<std::size_t>(p) + 1);
  ProcessMetrics& m = At(p);
  m.process = name;
  m.behavior = behavior;
  m.ready = now;
  m.first_active = SimTime::Nanoseconds(-1);
}

void MetricsRecorder::OnRetry(ProcessId p) { ++At(p).retries; }

void MetricsRecorder::OnTerminated(ProcessId p, SimTime now) {
  At(p).terminated = now;
  At(p).finished = true;
}

void MetricsRecorder::OnFailed(ProcessId p, SimTime now, const std::string& why) {
  ProcessMetrics& m = At(p);
  m.terminated = now;
  m.failed = true;
  m.failure = why;
}

void MetricsRecorder::OnPlacement(const PlacementRecord& placement) {
  placements_.push_back(placement);
}

void MetricsRecorder::Finish(SimTime now, RunResult& result) {
  SimTime first_ready = SimTime::Nanoseconds(-1);
  SimTime last = SimTime::Zero();
  bool any = false;
  // The switches first: they take the names of their processes.
  result.switches.reserve(result.switches.size() + switches_.size());
  for (const SwitchRecord& s : switches_) {
    ContextSwitch& out = result.switches.emplace_back();
    out.time = s.time;
    // (Ids of switches are ids of created processes: no bounds checks.)
    if (s.from != kNoProcess) out.from = processes_[static_cast<std::size_t>(s.from)].process;
    out.to = processes_[static_cast<std::size_t>(s.to)].process;
    out.deploy = s.deploy;
    out.regrasp = s.regrasp;
    out.restore = s.restore;
  }
  std::vector<SwitchRecord>().swap(switches_);
  for (auto& m : processes_) {
    if (!any || m.ready < first_ready) first_ready = m.ready;
    any = true;
    if (m.finished || m.failed) last = std::max(last, m.terminated);
    if (m.first_active < SimTime::Zero()) m.first_active = m.finished ? m.ready : now;
    if (!m.finished && !m.failed) m.terminated = now;
  }
  if (result.processes.empty()) {
    result.processes = std::move(processes_);  // the usual case: no copy of each
  } else {
    result.processes.insert(result.processes.end(), std::make_move_iterator(processes_.begin()),
                            std::make_move_iterator(processes_.end()));
  }
  result.total = any ? last - first_ready : SimTime::Zero();
  result.placements = std::move(placements_);
  result.task_motion = task_motion_;
  result.switch_motion = switch_motion_;
}

}  // namespace robosched::engine
