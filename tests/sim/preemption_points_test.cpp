// Where a process may be preempted (preempt_at) and where round robin queues a newcomer
// (rr_new_process), on small hand-worked scenarios; every expected schedule is worked out in
// the comment above it. The defaults (instant, tail) are today's model: the reference outputs
// check them on every shipped scenario.

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "../support/behavior_fixtures.hpp"
#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::ProcessNamed;
using testing::RunScenario;
using testing::S;
using testing::ScenarioFromText;
using testing::TempDir;

using Starts = std::vector<std::pair<std::string, double>>;

/// Who starts or resumes an action when, in trace order.
Starts StartsOf(const RunResult& r) {
  Starts out;
  for (const auto& e : r.trace) {
    if (e.event == "transition_start" || e.event == "resume")
      out.emplace_back(e.process.substr(0, e.process.find('#')), e.time.seconds());
  }
  return out;
}

int Count(const RunResult& r, const std::string& event) {
  int n = 0;
  for (const auto& e : r.trace) n += e.event == event ? 1 : 0;
  return n;
}

// ---- segment_end: two segments of 3 s each ------------------------------------------------

/// A behavior of two abstract segments (transitions) of 3 s each on a cube of `color`.
std::string TwoSegments(const std::string& name, const std::string& color) {
  return testing::BehaviorHead(name, {"start", "half", "done"}) +
         "  - from: start\n    to: half\n    conditions:\n      - {ref: part, " +
         testing::FreshCube(name, color) +
         "}\n      - {ref: arm, type: arm}\n    action: {duration_s: 3}\n"
         "  - from: half\n    to: done\n    conditions:\n      - {ref: part, type: cube}\n"
         "      - {ref: arm, type: arm}\n    action: {duration_s: 3}\n";
}

RunResult RunTwoSegments(const std::string& preempt_at) {
  TempDir dir;
  dir.Write("seg_a.yaml", TwoSegments("seg_a", "red"));
  dir.Write("seg_b.yaml", TwoSegments("seg_b", "blue"));
  const std::string text =
      testing::RobotBlock("0.5, 0, 0.025") +
      "behaviors:\n  - {file: seg_a.yaml}\n  - {file: seg_b.yaml}\nobjects:\n"
      "  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: red}}\n"
      "  - {id: cube_blue, type: cube, pose: {position: [0.3, 0.3, 0.025]}, features: {color: "
      "blue}}\nscheduler: rr\nquantum_s: 2\npreempt_at: " +
      preempt_at + "\n";
  return RunScenario(LoadScenario(dir.Write("two.yaml", text)), /*trace=*/true);
}

TEST(PreemptAt, InstantStopsTheSegmentWhereTheSliceExpires) {
  // RR(2), A and B of 3 s + 3 s, no switch cost (abstract actions, nothing held):
  // | A 0-2 | B 2-4 | A 4-6 (segment 1 ends at 5) | B 6-8 (at 7) | A 8-10 | B 10-12 |.
  const RunResult r = RunTwoSegments("instant");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(StartsOf(r), (Starts{{"seg_a", 0},
                                 {"seg_b", 2},
                                 {"seg_a", 4},
                                 {"seg_a", 5},
                                 {"seg_b", 6},
                                 {"seg_b", 7},
                                 {"seg_a", 8},
                                 {"seg_b", 10}}));
  EXPECT_EQ(ProcessNamed(r, "seg_a#1").terminated, S(10));
  EXPECT_EQ(ProcessNamed(r, "seg_b#1").terminated, S(12));
  EXPECT_EQ(r.context_switches(), 5);
}

TEST(PreemptAt, SegmentEndRunsOnToTheSegmentsEnd) {
  // The slice expires at 2 in A's first segment: A runs on to 3, then B's slice starts at the
  // switch (3) and expires at 5 in B's first segment: B runs on to 6.
  // | A 0-3 | B 3-6 | A 6-9 | B 9-12 |: three switches instead of five, each at a segment end.
  const RunResult r = RunTwoSegments("segment_end");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(StartsOf(r), (Starts{{"seg_a", 0}, {"seg_b", 3}, {"seg_a", 6}, {"seg_b", 9}}));
  EXPECT_EQ(ProcessNamed(r, "seg_a#1").terminated, S(9));
  EXPECT_EQ(ProcessNamed(r, "seg_b#1").terminated, S(12));
  EXPECT_EQ(ProcessNamed(r, "seg_a#1").preemptions, 1);
  EXPECT_EQ(ProcessNamed(r, "seg_b#1").preemptions, 1);
  EXPECT_EQ(r.context_switches(), 3);
  ASSERT_EQ(r.switches.size(), 3u);
  EXPECT_EQ(r.switches[0].time, S(3));
  EXPECT_EQ(r.switches[1].time, S(6));
  EXPECT_EQ(r.switches[2].time, S(9));
  // Deferred at 2 (A), 5 (B) and 8 (A's slice from 6); at 11 B is alone: a fresh slice.
  EXPECT_EQ(Count(r, "runs_on"), 3);
}

// ---- gripper_empty: a transfer that lets go halfway ----------------------------------------

// `long` closes on its cube at sample 0 (grasp 0.5 s) and opens at sample 5 (release 0.25 s):
// it holds the cube from 0.5 s to 5.75 s and ends at 10.75 s (11 samples 1 s apart). `urgent`
// (higher priority, 2 s, nothing held) is created at 4 s, when its cube arrives.
std::string LongSamples() {
  std::string s;
  for (int k = 0; k <= 10; ++k) {
    s += "        - [" + std::to_string(k) + ", " + std::to_string(0.5 + 0.01 * k) +
         ", 0, 0.025, 1, 0, 0, 0, " + (k < 5 ? "1" : "0") + "]\n";
  }
  return s + testing::CloseThenOpen(5);
}

RunResult RunHandOver(const std::string& preempt_at) {
  TempDir dir;
  dir.Write("long.yaml", testing::PickBehavior("long", "red", LongSamples()));
  dir.Write("urgent.yaml", testing::PickBehavior("urgent", "blue",
                                                 R"(        - [0, 0.30, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [1, 0.31, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [2, 0.32, 0.3, 0.025, 1, 0, 0, 0, 0]
)"));
  const std::string text =
      testing::RobotBlock("0.5, 0, 0.025") +
      "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, slots: 2, pitch_m: "
      "0.1}\nbehaviors:\n  - {file: long.yaml, priority: 2}\n  - {file: urgent.yaml, priority: "
      "1}\nobjects:\n"
      "  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: red}}\n"
      "  - {id: cube_blue, type: cube, pose: {position: [0.3, 0.3, 0.025]}, features: {color: "
      "blue}, arrival_s: 4}\nscheduler: ps\npreempt_at: " +
      preempt_at + "\n";
  return RunScenario(LoadScenario(dir.Write("hand_over.yaml", text)), /*trace=*/true);
}

TEST(PreemptAt, InstantDeploysTheHeldObject) {
  // At 4 s long holds its cube: it is preempted there and the cube goes to the deploy slot.
  const RunResult r = RunHandOver("instant");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(ProcessNamed(r, "urgent#1").first_active, S(4));
  EXPECT_EQ(Count(r, "deploy"), 1);
  EXPECT_EQ(Count(r, "regrasp"), 1);
}

TEST(PreemptAt, GripperEmptyRunsOnToTheRelease) {
  // long runs on from 4 s until its release takes effect at 5.75 s and is preempted there,
  // with nothing in the gripper: no deploy and no regrasp, ever.
  const RunResult r = RunHandOver("gripper_empty");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const ProcessMetrics& lng = ProcessNamed(r, "long#1");
  EXPECT_EQ(lng.preemptions, 1);
  EXPECT_EQ(ProcessNamed(r, "urgent#1").first_active, S(5.75));
  EXPECT_EQ(Count(r, "deploy"), 0);
  EXPECT_EQ(Count(r, "regrasp"), 0);
  for (const auto& sw : r.switches) EXPECT_EQ(sw.deploy, SimTime::Zero());
  EXPECT_LT(lng.terminated, SimTime::Seconds(30));
}

TEST(PreemptAt, SegmentEndRunsTheOneSegmentToItsEnd) {
  // long's action is one segment: urgent waits for its end at 10.75 s.
  const RunResult r = RunHandOver("segment_end");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(ProcessNamed(r, "long#1").preemptions, 0);
  EXPECT_EQ(ProcessNamed(r, "long#1").terminated, S(10.75));
  EXPECT_EQ(ProcessNamed(r, "urgent#1").first_active, S(10.75));
  EXPECT_EQ(Count(r, "deploy"), 0);
}

// ---- rr_new_process -----------------------------------------------------------------------

// A (0, 6), B (0, 6), C created at 3 (1 s), RR(2). At 3 the queue is [A]; C joins it.
const char* kNewcomer = R"(jobs:
  - {id: A, arrival_s: 0, burst_s: 6}
  - {id: B, arrival_s: 0, burst_s: 6}
  - {id: C, arrival_s: 3, burst_s: 1}
scheduler: rr
quantum_s: 2
)";

TEST(RrNewProcess, TailQueuesTheNewcomerBehindTheWaiting) {
  // Queue [A, C] at 3; B expires at 4 behind them:
  // | A 0-2 | B 2-4 | A 4-6 | C 6-7 | B 7-9 | A 9-11 | B 11-13 |.
  const RunResult r =
      RunScenario(ScenarioFromText(std::string(kNewcomer) + "rr_new_process: tail\n"), true);
  EXPECT_EQ(StartsOf(r),
            (Starts{{"A", 0}, {"B", 2}, {"A", 4}, {"C", 6}, {"B", 7}, {"A", 9}, {"B", 11}}));
  EXPECT_EQ(ProcessNamed(r, "C#1").terminated, S(7));
}

TEST(RrNewProcess, HeadServesTheNewcomerAtTheNextSliceEnd) {
  // Queue [C, A] at 3: | A 0-2 | B 2-4 | C 4-5 | A 5-7 | B 7-9 | A 9-11 | B 11-13 |.
  const RunResult r =
      RunScenario(ScenarioFromText(std::string(kNewcomer) + "rr_new_process: head\n"), true);
  EXPECT_EQ(StartsOf(r),
            (Starts{{"A", 0}, {"B", 2}, {"C", 4}, {"A", 5}, {"B", 7}, {"A", 9}, {"B", 11}}));
  EXPECT_EQ(ProcessNamed(r, "C#1").terminated, S(5));
}

TEST(RrNewProcess, NewcomersOfOneInstantKeepTheirOrderAtTheHead) {
  // C and D created together at 3 go ahead of A in creation order:
  // | A 0-2 | B 2-4 | C 4-5 | D 5-6 | A 6-8 | ...
  const RunResult r = RunScenario(ScenarioFromText(R"(jobs:
  - {id: A, arrival_s: 0, burst_s: 6}
  - {id: B, arrival_s: 0, burst_s: 6}
  - {id: C, arrival_s: 3, burst_s: 1}
  - {id: D, arrival_s: 3, burst_s: 1}
scheduler: rr
quantum_s: 2
rr_new_process: head
)"),
                                  true);
  const Starts starts = StartsOf(r);
  ASSERT_GE(starts.size(), 5u);
  EXPECT_EQ(Starts(starts.begin(), starts.begin() + 5),
            (Starts{{"A", 0}, {"B", 2}, {"C", 4}, {"D", 5}, {"A", 6}}));
}

TEST(RrNewProcess, OtherSchedulersIgnoreIt) {
  // FCFS serves in arrival order whatever rr_new_process says.
  const std::string jobs =
      "jobs:\n  - {id: A, burst_s: 2}\n  - {id: B, arrival_s: 1, burst_s: "
      "1}\n  - {id: C, arrival_s: 1.5, burst_s: 1}\nscheduler: fcfs\n";
  const RunResult tail = RunScenario(ScenarioFromText(jobs), true);
  const RunResult head = RunScenario(ScenarioFromText(jobs + "rr_new_process: head\n"), true);
  EXPECT_EQ(StartsOf(head), StartsOf(tail));
  EXPECT_EQ(StartsOf(head), (Starts{{"A", 0}, {"B", 2}, {"C", 3}}));
}

TEST(PreemptAt, OptionsAreRead) {
  const Scenario s = ScenarioFromText(
      "jobs:\n  - {id: A, burst_s: 1}\npreempt_at: gripper_empty\nrr_new_process: head\n");
  EXPECT_EQ(s.preempt_at, PreemptAt::kGripperEmpty);
  EXPECT_EQ(s.rr_new_process, RrNewProcess::kHead);
  const Scenario d = ScenarioFromText("jobs:\n  - {id: A, burst_s: 1}\n");
  EXPECT_EQ(d.preempt_at, PreemptAt::kInstant);
  EXPECT_EQ(d.rr_new_process, RrNewProcess::kTail);
  for (const PreemptAt v : {PreemptAt::kInstant, PreemptAt::kSegmentEnd, PreemptAt::kGripperEmpty})
    EXPECT_EQ(PreemptAtNamed(ToString(v)), v);
  for (const RrNewProcess v : {RrNewProcess::kTail, RrNewProcess::kHead})
    EXPECT_EQ(RrNewProcessNamed(ToString(v)), v);
  EXPECT_FALSE(PreemptAtNamed("Instant"));
}

}  // namespace
}  // namespace robosched
