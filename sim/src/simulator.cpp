#include "robosched/sim/simulator.hpp"

#include <fmt/format.h>

#include <optional>

#include "robosched/common/csv_writer.hpp"
#include "robosched/scheduler/kernel.hpp"
#include "robosched/sim/engine/coordinator.hpp"
#include "robosched/sim/engine/event_loop.hpp"
#include "robosched/sim/engine/invariant_checker.hpp"
#include "robosched/sim/engine/motion_recorder.hpp"
#include "robosched/sim/engine/observer.hpp"
#include "robosched/sim/engine/placement_adapter.hpp"
#include "robosched/sim/engine/switch_planner.hpp"
#include "robosched/sim/engine/workcell_state.hpp"

// The simulator engine is wired here from its parts (docs/architecture.md): the event loop
// (clock and phases), the coordinator (kernel, policy, dispatch and preemption), process
// contexts, the workcell state, the context-switch planner, the placement adapter, and the
// observers (trace, metrics, motion records, invariant checks) this run asks for.

namespace robosched {
namespace {

std::vector<BehaviorEntry> Entries(const Scenario& sc) {
  std::vector<BehaviorEntry> out;
  for (const auto& b : sc.behaviors)
    out.push_back({b.behavior.get(), b.priority, b.instance_limit});
  return out;
}

/// The robot components every scenario has: resources 0 (arm) and 1 (gripper), preemptive.
std::vector<Resource> RobotResources(const Scenario& sc) {
  Resource arm;
  arm.id = "arm";
  arm.type = "arm";
  arm.kind = ResourceKind::kRobotComponent;
  arm.preemptive = true;
  arm.pose = sc.home;
  Resource gripper = arm;
  gripper.id = "gripper";
  gripper.type = "gripper";
  return {arm, gripper};
}

/// SimOptions::progress: processes ended of processes created.
class ProgressObserver final : public engine::EngineObserver {
 public:
  explicit ProgressObserver(const std::function<void(std::size_t, std::size_t)>& report)
      : report_(report) {}
  void OnCreated(ProcessId, const std::string&, const std::string&, SimTime) override {
    ++created_;
  }
  void OnTerminated(ProcessId, SimTime) override { Ended(); }
  void OnFailed(ProcessId, SimTime, const std::string&) override { Ended(); }

 private:
  void Ended() { report_(++ended_, created_); }
  const std::function<void(std::size_t, std::size_t)>& report_;
  std::size_t created_ = 0, ended_ = 0;
};

}  // namespace

double RunResult::mean_flow_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.flow().seconds();
  return s / static_cast<double>(processes.size());
}

int RunResult::failed_processes() const {
  int n = 0;
  for (const auto& p : processes) n += p.failed ? 1 : 0;
  return n;
}

int RunResult::unstable_placements() const {
  int n = 0;
  for (const auto& p : placements) n += p.stable ? 0 : 1;
  return n;
}

double RunResult::mean_wait_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.wait().seconds();
  return s / static_cast<double>(processes.size());
}

double RunResult::mean_ready_total_s() const {
  if (processes.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : processes) s += p.ready_total.seconds();
  return s / static_cast<double>(processes.size());
}

const char* ToString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kCompleted:
      return "completed";
    case RunOutcome::kStuck:
      return "stuck";
    case RunOutcome::kTimeLimit:
      return "time_limit";
    case RunOutcome::kFault:
      return "fault";
  }
  return "?";
}

const char* MotionKindName(MotionKind kind) {
  switch (kind) {
    case MotionKind::kTask:
      return "task";
    case MotionKind::kTransfer:
      return "transfer";
    case MotionKind::kConnect:
      return "connect";
    case MotionKind::kDeploy:
      return "deploy";
    case MotionKind::kRegrasp:
      return "regrasp";
    case MotionKind::kRestore:
      return "restore";
  }
  return "?";
}

std::string TraceToCsv(const std::vector<TraceEvent>& trace) {
  CsvWriter csv;
  csv.Row({"time_s", "process", "behavior", "event", "detail"});
  for (const auto& e : trace) {
    csv.Field(FormatSeconds(e.time)).Field(e.process).Field(e.behavior).Field(e.event);
    csv.Field(e.detail).EndRow();
  }
  return csv.Take();
}

RunResult Simulate(const Scenario& scenario, const SchedulingPolicy& policy,
                   const SimOptions& options) {
  SimulatedRobot robot;
  return RunEpisode(scenario, policy, robot, options);
}

RunResult RunEpisode(const Scenario& scenario, const SchedulingPolicy& policy, RobotPort& robot,
                     const SimOptions& options) {
  using namespace engine;  // NOLINT(build/namespaces): the engine's parts, wired for one run
  const StraightLineMotionModel default_motion(scenario.limits);
  const MotionModel& motion = options.motion ? *options.motion : default_motion;
  Kernel kernel(Entries(scenario), RobotResources(scenario));
  WorkcellState world(scenario, kernel);
  const PlacementAdapter physics(scenario, options.placement, kernel, world);
  const ContextSwitchPlanner planner(motion, scenario.limits, robot.wants_trajectories());
  EventLoop loop(robot, SimTime::Seconds(scenario.max_time_s));

  // The observers this run asks for.
  ObserverList observers;
  MetricsRecorder metrics;
  metrics.Reserve(kernel.behaviors().size());  // about one process per behavior
  observers.SetMetrics(metrics);
  std::optional<TraceRecorder> trace;
  if (options.record_trace) observers.Add(trace.emplace(options.on_trace));
  std::optional<MotionRecorder> motions;
  if (options.record_motions) observers.Add(motions.emplace(kernel, world));
  std::optional<ProgressObserver> progress;
  if (options.progress) observers.Add(progress.emplace(options.progress));

  Coordinator coordinator(
      {scenario, policy, motion, kernel, world, physics, planner, loop, robot, observers});
  std::optional<InvariantChecker> checker;
  if (options.check_invariants) {
    observers.Add(checker.emplace(scenario, kernel, world, coordinator.contexts(), metrics,
                                  physics.enabled()));
  }

  RunResult result;
  result.scheduler = policy.name();
  coordinator.Run(result);
  metrics.Finish(loop.now(), result);
  if (trace) result.trace = trace->Take();
  if (motions) result.motions = motions->Take();
  return result;
}

}  // namespace robosched
