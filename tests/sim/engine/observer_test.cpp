#include "robosched/sim/engine/observer.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace robosched::engine {
namespace {

SimTime S(double s) { return SimTime::Seconds(s); }

TraceEvent Line(double t, const std::string& event) {
  TraceEvent e;
  e.time = S(t);
  e.event = event;
  return e;
}

class Counting final : public EngineObserver {
 public:
  void OnPreempted(ProcessId p) override { preempted.push_back(p); }
  void OnInstantEnd(ProcessId active, bool running) override {
    instants.emplace_back(active, running);
  }
  std::vector<ProcessId> preempted;
  std::vector<std::pair<ProcessId, bool>> instants;
};

TEST(ObserverList, ForwardsToEveryObserverAndTracesOnlyToTracers) {
  ObserverList list;
  EXPECT_FALSE(list.wants_trace());
  Counting a, b;
  list.Add(a);
  EXPECT_FALSE(list.wants_trace());
  std::vector<std::string> live;
  TraceRecorder trace([&](const TraceEvent& e) { live.push_back(e.event); });
  list.Add(trace);
  list.Add(b);
  EXPECT_TRUE(list.wants_trace());
  list.OnPreempted(3);
  list.OnInstantEnd(3, true);
  list.OnTrace(Line(1, "ready"));
  EXPECT_EQ(a.preempted, std::vector<ProcessId>{3});
  EXPECT_EQ(b.preempted, std::vector<ProcessId>{3});
  EXPECT_EQ(b.instants.size(), 1u);
  EXPECT_EQ(live, std::vector<std::string>{"ready"});
}

TEST(ObserverList, MetricsRecorderGetsEveryMetricsHookBeforeTheOthers) {
  ObserverList list;
  MetricsRecorder metrics;
  list.SetMetrics(metrics);
  // Another observer sees what the metrics recorder already counted.
  class After final : public EngineObserver {
   public:
    explicit After(const MetricsRecorder& m) : m_(m) {}
    void OnPreempted(ProcessId p) override { seen = m_.of(p).preemptions; }
    int seen = -1;

   private:
    const MetricsRecorder& m_;
  } after(metrics);
  list.Add(after);
  list.OnCreated(0, "A#1", "A", S(1));
  list.OnStatusSpent(0, ProcessStatus::kReady, S(2));
  list.OnActivated(0, S(3));
  list.OnPreempted(0);
  EXPECT_EQ(after.seen, 1);
  list.OnRetry(0);
  list.OnTaskMotion(S(4));
  SwitchRecord sw;
  sw.to = 0;
  list.OnSwitch(sw, S(0.5), /*counted=*/false);
  PlacementRecord placed;
  placed.object = "cube";
  list.OnPlacement(placed);
  list.OnTerminated(0, S(9));
  RunResult r;
  metrics.Finish(S(10), r);
  ASSERT_EQ(r.processes.size(), 1u);
  EXPECT_EQ(r.processes[0].process, "A#1");
  EXPECT_EQ(r.processes[0].ready_total, S(2));
  EXPECT_EQ(r.processes[0].first_active, S(3));
  EXPECT_EQ(r.processes[0].preemptions, 1);
  EXPECT_EQ(r.processes[0].retries, 1);
  EXPECT_TRUE(r.processes[0].finished);
  EXPECT_EQ(r.processes[0].terminated, S(9));
  EXPECT_EQ(r.task_motion, S(4));
  EXPECT_EQ(r.switch_motion, S(0.5));
  ASSERT_EQ(r.placements.size(), 1u);
  EXPECT_EQ(r.placements[0].object, "cube");
}

TEST(TraceRecorder, TimeOrderAtTheEndKeepsWritingOrderOfEqualTimes) {
  TraceRecorder trace;
  trace.OnTrace(Line(2, "transition_done"));
  trace.OnTrace(Line(1, "grasp"));  // a gripper event applied late, with its own time
  trace.OnTrace(Line(2, "active"));
  trace.OnRunEnd();
  trace.OnTrace(Line(2, "stuck"));
  std::vector<std::string> events;
  for (const auto& e : trace.Take()) events.push_back(e.event);
  EXPECT_EQ(events, (std::vector<std::string>{"grasp", "transition_done", "active", "stuck"}));
}

TEST(MetricsRecorder, ReserveIsOnlyAHint) {
  // Room for one process; three are created (ids out of order), and each keeps its own times.
  MetricsRecorder m;
  m.Reserve(1);
  m.OnCreated(1, "B#1", "B", S(2));
  m.OnCreated(0, "A#1", "A", S(1));
  m.OnCreated(2, "C#1", "C", S(3));
  m.OnStatusSpent(2, ProcessStatus::kReady, S(0.5));
  m.OnTerminated(1, S(4));
  RunResult r;
  m.Finish(S(10), r);
  ASSERT_EQ(r.processes.size(), 3u);
  EXPECT_EQ(r.processes[0].process, "A#1");
  EXPECT_EQ(r.processes[1].process, "B#1");
  EXPECT_EQ(r.processes[2].process, "C#1");
  EXPECT_EQ(r.processes[2].behavior, "C");
  EXPECT_EQ(r.processes[2].ready_total, S(0.5));
  EXPECT_TRUE(r.processes[1].finished);
  EXPECT_EQ(r.processes[1].terminated, S(4));
  EXPECT_EQ(r.processes[0].terminated, S(10));  // unfinished: ends now
}

TEST(MetricsRecorder, PerProcessTimesAndRunTotals) {
  MetricsRecorder m;
  m.OnCreated(0, "A#1", "A", S(1));
  m.OnCreated(1, "B#1", "B", S(2));
  m.OnStatusSpent(0, ProcessStatus::kReady, S(0.5));
  m.OnActivated(0, S(1.5));
  m.OnActivated(0, S(9));  // only the first activation counts
  m.OnStatusSpent(0, ProcessStatus::kActive, S(3));
  m.OnPreempted(0);
  m.OnTerminated(0, S(7));
  m.OnTaskMotion(S(3));
  SwitchRecord first;  // the first dispatch: from no process
  first.time = S(1.5);
  first.to = 0;
  m.OnSwitch(first, S(0.25), /*counted=*/false);
  SwitchRecord sw;
  sw.time = S(4.5);
  sw.from = 1;
  sw.to = 0;
  sw.deploy = S(0.5);
  sw.regrasp = S(0.25);
  sw.restore = S(0.125);
  m.OnSwitch(sw, S(1.0), /*counted=*/true);
  m.OnFailed(1, S(8), "unstable placement");
  RunResult r;
  m.Finish(S(10), r);
  ASSERT_EQ(r.processes.size(), 2u);
  const ProcessMetrics& a = r.processes[0];
  EXPECT_EQ(a.ready_total, S(0.5));
  EXPECT_EQ(a.active_total, S(3));
  EXPECT_EQ(a.first_active, S(1.5));
  EXPECT_EQ(a.preemptions, 1);
  EXPECT_TRUE(a.finished);
  const ProcessMetrics& b = r.processes[1];
  EXPECT_TRUE(b.failed);
  EXPECT_EQ(b.failure, "unstable placement");
  EXPECT_EQ(b.first_active, S(10));  // never ran: counted as active when the run ended
  EXPECT_EQ(b.terminated, S(8));
  EXPECT_EQ(r.total, S(7));  // first ready (1 s) to the last end (8 s)
  EXPECT_EQ(r.task_motion, S(3));
  EXPECT_EQ(r.switch_motion, S(1.25));
  EXPECT_EQ(r.context_switches(), 1);
  // The counted switch, its processes named when the result is assembled.
  ASSERT_EQ(r.switches.size(), 1u);
  EXPECT_EQ(r.switches[0].time, S(4.5));
  EXPECT_EQ(r.switches[0].from, "B#1");
  EXPECT_EQ(r.switches[0].to, "A#1");
  EXPECT_EQ(r.switches[0].deploy, S(0.5));
  EXPECT_EQ(r.switches[0].regrasp, S(0.25));
  EXPECT_EQ(r.switches[0].restore, S(0.125));
}

TEST(MetricsRecorder, FinishAppendsToTheProcessesAResultHasAlready) {
  MetricsRecorder m;
  m.OnCreated(0, "A#1", "A", S(1));
  m.OnActivated(0, S(2));
  m.OnTerminated(0, S(3));
  RunResult r;
  r.processes.emplace_back().process = "earlier";
  m.Finish(S(4), r);
  ASSERT_EQ(r.processes.size(), 2u);
  EXPECT_EQ(r.processes[0].process, "earlier");
  EXPECT_EQ(r.processes[1].process, "A#1");
  EXPECT_EQ(r.processes[1].first_active, S(2));
  EXPECT_EQ(r.processes[1].terminated, S(3));
  EXPECT_TRUE(r.processes[1].finished);
  EXPECT_EQ(r.total, S(2));
}

}  // namespace
}  // namespace robosched::engine
