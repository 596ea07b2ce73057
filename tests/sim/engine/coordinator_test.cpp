#include "robosched/sim/engine/coordinator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace robosched::engine {
namespace {

/// The coordinator's decisions as its observer sees them: "t name what".
class Decisions final : public EngineObserver {
 public:
  explicit Decisions(const EventLoop& loop) : loop_(loop) {}
  void OnCreated(ProcessId p, const std::string& name, const std::string&, SimTime) override {
    names_.resize(static_cast<std::size_t>(p) + 1);
    names_[static_cast<std::size_t>(p)] = name;
    Log(p, "created");
  }
  void OnActivated(ProcessId p, SimTime) override { Log(p, "active"); }
  void OnPreempted(ProcessId p) override { Log(p, "preempted"); }
  void OnTerminated(ProcessId p, SimTime) override { Log(p, "terminated"); }
  void OnSwitch(const SwitchRecord& sw, SimTime, bool counted) override {
    if (counted)
      log.push_back(FormatSeconds(loop_.now()) + " switch " + Name(sw.from) + "->" + Name(sw.to));
  }
  std::vector<std::string> log;

 private:
  const std::string& Name(ProcessId p) const { return names_.at(static_cast<std::size_t>(p)); }
  void Log(ProcessId p, const char* what) {
    log.push_back(FormatSeconds(loop_.now()) + " " + Name(p) + " " + what);
  }
  const EventLoop& loop_;
  std::vector<std::string> names_;
};

std::vector<BehaviorEntry> Entries(const Scenario& sc) {
  std::vector<BehaviorEntry> out;
  for (const auto& b : sc.behaviors)
    out.push_back({b.behavior.get(), b.priority, b.instance_limit});
  return out;
}

std::vector<Resource> Robot(const Scenario& sc) {
  Resource arm;
  arm.id = arm.type = "arm";
  arm.kind = ResourceKind::kRobotComponent;
  arm.preemptive = true;
  arm.pose = sc.home;
  Resource gripper = arm;
  gripper.id = gripper.type = "gripper";
  return {arm, gripper};
}

/// Runs `text` under `policy` with the coordinator wired by hand; `nominal` (optional) gets
/// each process context's nominal durations when the run ends.
std::pair<RunResult, std::vector<std::string>> RunWired(
    const std::string& text, const SchedulingPolicy& policy,
    std::vector<std::vector<std::int64_t>>* nominal = nullptr) {
  const Scenario sc = testing::ScenarioFromText(text);
  const StraightLineMotionModel motion(sc.limits);
  Kernel kernel(Entries(sc), Robot(sc));
  WorkcellState world(sc, kernel);
  const PlacementAdapter physics(sc, nullptr, kernel, world);
  SimulatedRobot robot;
  const ContextSwitchPlanner planner(motion, sc.limits, robot.wants_trajectories());
  EventLoop loop(robot, SimTime::Seconds(sc.max_time_s));
  Decisions decisions(loop);
  Coordinator coordinator(
      {sc, policy, motion, kernel, world, physics, planner, loop, robot, decisions});
  RunResult r;
  coordinator.Run(r);
  if (nominal) {
    for (const ProcessContext& c : coordinator.contexts()) nominal->push_back(c.nominal);
  }
  return {r, decisions.log};
}

TEST(Coordinator, RoundRobinDispatchAndPreemption) {
  // A (0, 3), B (0, 2), RR(2): | A 0-2 | B 2-4 | A 4-5 |.
  const auto policy = MakePolicy("rr", 2.0);
  const auto [r, log] =
      RunWired("jobs:\n  - {id: A, burst_s: 3}\n  - {id: B, burst_s: 2}\n", *policy);
  EXPECT_EQ(r.outcome, RunOutcome::kCompleted);
  // The loop runs until its last timer: A's slice from 4 s expires, void, at 6 s.
  EXPECT_EQ(r.end_time, SimTime::Seconds(6));
  EXPECT_EQ(
      log, (std::vector<std::string>{"0.000000000 A#1 created", "0.000000000 B#1 created",
                                     "0.000000000 A#1 active", "2.000000000 A#1 preempted",
                                     "2.000000000 B#1 active", "2.000000000 switch A#1->B#1",
                                     "4.000000000 B#1 terminated", "4.000000000 A#1 active",
                                     "4.000000000 switch B#1->A#1", "5.000000000 A#1 terminated"}));
}

/// The "active" lines of a log, as "t name".
std::vector<std::string> Activations(const std::vector<std::string>& log) {
  std::vector<std::string> out;
  for (const std::string& l : log) {
    if (l.ends_with(" active")) out.push_back(l.substr(0, l.size() - 7));
  }
  return out;
}

TEST(Coordinator, RoundRobinQueueTakesStampsOutOfOrder) {
  // RR ranks by queue stamp alone: the ready queue is kept in stamp order. A (0, 4), B (1, 4),
  // C (4, 1), RR(2). At 4 B's slice expires as C arrives, with A waiting since 2.
  const std::string jobs =
      "jobs:\n  - {id: A, burst_s: 4}\n  - {id: B, arrival_s: 1, burst_s: 4}\n"
      "  - {id: C, arrival_s: 4, burst_s: 1}\n";
  const auto policy = MakePolicy("rr", 2.0);
  // after_preempted: B is stamped before C is created, after A: it goes between them.
  EXPECT_EQ(Activations(RunWired(jobs + "rr_arrival_order: after_preempted\n", *policy).second),
            (std::vector<std::string>{"0.000000000 A#1", "2.000000000 B#1", "4.000000000 A#1",
                                      "6.000000000 B#1", "8.000000000 C#1"}));
  // rr_new_process head: C goes to the front, ahead of A (and of B, stamped at the tail).
  EXPECT_EQ(Activations(RunWired(jobs + "rr_new_process: head\n", *policy).second),
            (std::vector<std::string>{"0.000000000 A#1", "2.000000000 B#1", "4.000000000 C#1",
                                      "5.000000000 A#1", "7.000000000 B#1"}));
}

TEST(Coordinator, NonPreemptiveKeepsTheActiveProcess) {
  // Under FCFS B waits for A however long A takes.
  const auto policy = MakePolicy("fcfs");
  const auto [r, log] =
      RunWired("jobs:\n  - {id: A, burst_s: 3}\n  - {id: B, arrival_s: 1, burst_s: 1}\n", *policy);
  EXPECT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(std::count_if(log.begin(), log.end(),
                          [](const std::string& l) { return l.find("preempted") != l.npos; }),
            0);
  EXPECT_EQ(log.back(), "4.000000000 B#1 terminated");
}

TEST(Coordinator, NominalDurationsOnlyForAPolicyThatReadsRemainingTime) {
  // A live process (the run ends at its time limit) keeps its nominal durations: computed at
  // creation under SRTF (it ranks by remaining_ns), not under FCFS or RR (they never read it).
  const std::string text = "jobs:\n  - {id: A, burst_s: 1}\nmax_time_s: 0.5\n";
  std::vector<std::vector<std::int64_t>> srtf, fcfs, rr;
  RunWired(text, *MakePolicy("srtf"), &srtf);
  RunWired(text, *MakePolicy("fcfs"), &fcfs);
  RunWired(text, *MakePolicy("rr", 2.0), &rr);
  ASSERT_EQ(srtf.size(), 1u);
  EXPECT_EQ(srtf[0], (std::vector<std::int64_t>{1'000'000'000}));
  ASSERT_EQ(fcfs.size(), 1u);
  EXPECT_TRUE(fcfs[0].empty());
  ASSERT_EQ(rr.size(), 1u);
  EXPECT_TRUE(rr[0].empty());
}

TEST(Coordinator, AProcessCreatedAfterATerminationStartsWithItsOwnNominalDurations) {
  // A terminates at 1 s; B, created at 2 s, gets the storage A no longer needs: only its own
  // durations in it (B is live when the time limit ends the run).
  const std::string text =
      "jobs:\n  - {id: A, burst_s: 1}\n  - {id: B, arrival_s: 2, burst_s: 3}\nmax_time_s: 2.5\n";
  std::vector<std::vector<std::int64_t>> srtf;
  const auto [r, log] = RunWired(text, *MakePolicy("srtf"), &srtf);
  EXPECT_EQ(r.outcome, RunOutcome::kTimeLimit);
  ASSERT_EQ(srtf.size(), 2u);
  EXPECT_TRUE(srtf[0].empty());  // released at A's end
  EXPECT_EQ(srtf[1], (std::vector<std::int64_t>{3'000'000'000}));
}

TEST(Coordinator, ARunPastItsTimeLimitEndsWithAReport) {
  const auto policy = MakePolicy("fcfs");
  const auto [r, log] = RunWired("jobs:\n  - {id: A, burst_s: 1}\nmax_time_s: 0.5\n", *policy);
  // The job is created at 0 and needs 1 s; the limit is half a second.
  EXPECT_EQ(r.outcome, RunOutcome::kTimeLimit);
  ASSERT_FALSE(r.report.empty());
  EXPECT_EQ(r.report.front().rfind("time limit reached", 0), 0u) << r.report.front();
}

}  // namespace
}  // namespace robosched::engine
