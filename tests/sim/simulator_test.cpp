// The simulator on small hand-built scenarios: mid-action preemption with exact resume and
// deploy/regrasp costs, stuck runs with a report, determinism.

#include "robosched/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../support/behavior_fixtures.hpp"
#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::BehaviorHead;
using testing::FreshCube;
using testing::PickBehavior;
using testing::ProcessNamed;
using testing::RunScenario;
using testing::S;
using testing::SourceDir;
using testing::TempDir;

// Samples and tools of a world-frame action: 11 samples 1 s apart from x = 0.5 m along +x, 1 cm
// per step; closes on `part` at sample 0 and opens at sample `open_at` (the gripper column says
// so too; the simulator acts on the tool commands).
std::string StraightSamples(int open_at) {
  std::string s;
  for (int k = 0; k <= 10; ++k) {
    const bool closed = k < open_at;
    s += "        - [" + std::to_string(k) + ", " + std::to_string(0.5 + 0.01 * k) +
         ", 0, 0.025, 1, 0, 0, 0, " + (closed ? "1" : "0") + "]\n";
  }
  return s + testing::CloseThenOpen(open_at);
}

// One long world-frame trajectory: 11 samples 1 s apart along +x, 1 cm per step (at 0.1 m/s
// that takes 0.1 s, so the demonstration timing governs). Closes on the cube at sample 0 and
// opens at sample 10: nominal duration 10 s + grasp 0.5 s + release 0.25 s = 10.75 s.
std::string LongBehavior() { return PickBehavior("long", "red", StraightSamples(10)); }

// A short trajectory elsewhere in the cell (2 s), no tool commands.
const std::string kUrgent =
    PickBehavior("urgent", "blue", R"(        - [0, 0.30, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [1, 0.31, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [2, 0.32, 0.3, 0.025, 1, 0, 0, 0, 0]
)");

std::string PreemptScenario(bool with_blue, bool with_deploy = true) {
  std::string s = testing::RobotBlock("0.5, 0, 0.025");
  if (with_deploy)
    s += "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, slots: 2, pitch_m: "
         "0.1}\n";
  s += R"(behaviors:
  - {file: long.yaml, priority: 2}
  - {file: urgent.yaml, priority: 1}
objects:
  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: red}}
)";
  if (with_blue)
    s += "  - {id: cube_blue, type: cube, pose: {position: [0.3, 0.3, 0.025]}, features: {color: "
         "blue}, arrival_s: 4}\n";
  s += "scheduler: ps\n";
  return s;
}

Scenario LoadPreempt(const TempDir& dir, bool with_blue, bool with_deploy = true) {
  dir.Write("long.yaml", LongBehavior());
  dir.Write("urgent.yaml", kUrgent);
  return LoadScenario(dir.Write("preempt.yaml", PreemptScenario(with_blue, with_deploy)));
}

// Straight-line move time at 0.1 m/s between two points (all orientations are identity).
SimTime Move(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return SimTime::Seconds((a - b).norm() / 0.1);
}

void ExpectWithinOneNs(SimTime actual, SimTime expected, const char* what) {
  EXPECT_LE(std::llabs(actual.ns() - expected.ns()), 1)
      << what << ": " << FormatSeconds(actual) << " vs " << FormatSeconds(expected);
}

// Sum of the intervals in which the process's action was running, from the trace.
SimTime RunningTime(const RunResult& r, const std::string& process) {
  SimTime total, started;
  bool running = false;
  for (const auto& e : r.trace) {
    if (e.process != process) continue;
    if (e.event == "transition_start" || e.event == "resume") {
      EXPECT_FALSE(running);
      started = e.time;
      running = true;
    } else if (running && (e.event == "preempted" || e.event == "transition_done" ||
                           e.event == "terminated")) {
      total += e.time - started;
      running = false;
    }
  }
  EXPECT_FALSE(running);
  return total;
}

TEST(Simulator, UnpreemptedLongActionTakesItsNominalTime) {
  TempDir dir;
  const RunResult r = RunScenario(LoadPreempt(dir, false), true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(r.processes.size(), 1u);
  const ProcessMetrics& m = r.processes[0];
  EXPECT_EQ(m.active_total, S(10.75));  // home is the first pose: no approach move
  EXPECT_EQ(m.terminated, S(10.75));
  EXPECT_EQ(RunningTime(r, "long#1"), S(10.75));
  EXPECT_EQ(r.context_switches(), 0);  // the first activation is not a context switch
  EXPECT_EQ(r.switch_motion, SimTime::Zero());
}

TEST(Simulator, MidTrajectoryPreemptionDeploysRegraspsAndResumesExactly) {
  TempDir dir;
  const RunResult r = RunScenario(LoadPreempt(dir, true), true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(r.processes.size(), 2u);
  const ProcessMetrics& lng = ProcessNamed(r, "long#1");
  const ProcessMetrics& urg = ProcessNamed(r, "urgent#1");
  EXPECT_EQ(lng.preemptions, 1);
  EXPECT_EQ(urg.preemptions, 0);
  EXPECT_EQ(urg.first_active, S(4));  // PS reacts at once to the important stimulus

  // Where the robot was at t = 4 s: sample 0 is left at 0.5 s (after the grasp), samples are
  // reached at 0.5 + k s, so 4 s is half-way between samples 3 and 4: x = 0.535.
  const Eigen::Vector3d at_preempt(0.535, 0, 0.025), slot0(0.2, -0.3, 0.025),
      urgent_first(0.30, 0.3, 0.025), urgent_last(0.32, 0.3, 0.025);
  ASSERT_EQ(r.context_switches(), 2);
  const ContextSwitch& away = r.switches[0];
  const ContextSwitch& back = r.switches[1];
  EXPECT_EQ(away.from, "long#1");
  EXPECT_EQ(away.to, "urgent#1");
  EXPECT_EQ(away.time, S(4));
  // Deploy: carry the cube to slot 0 and open; then move to urgent's first pose.
  ExpectWithinOneNs(away.deploy, Move(at_preempt, slot0) + S(0.25), "deploy");
  EXPECT_EQ(away.regrasp, SimTime::Zero());
  ExpectWithinOneNs(away.restore, Move(slot0, urgent_first), "restore to urgent");
  // Back: fetch the deployed cube (move + grasp), then restore the saved pose.
  EXPECT_EQ(back.from, "urgent#1");
  EXPECT_EQ(back.to, "long#1");
  EXPECT_EQ(back.deploy, SimTime::Zero());
  ExpectWithinOneNs(back.regrasp, Move(urgent_last, slot0) + S(0.5), "regrasp");
  ExpectWithinOneNs(back.restore, Move(slot0, at_preempt), "restore to long");
  EXPECT_EQ(back.time, S(4) + away.deploy + away.restore + S(2));
  EXPECT_GT(away.deploy, S(0.25));
  EXPECT_GT(back.regrasp, S(0.5));

  // Exact resume: the task time of the preempted process is the un-preempted 10.75 s.
  EXPECT_EQ(RunningTime(r, "long#1"), S(10.75));
  EXPECT_EQ(lng.active_total, S(10.75) + back.regrasp + back.restore);
  EXPECT_EQ(lng.terminated, back.time + back.regrasp + back.restore + S(6.75));
  EXPECT_EQ(lng.ready_total, back.time - S(4));
  EXPECT_EQ(r.switch_motion, away.deploy + away.restore + back.regrasp + back.restore);
  EXPECT_EQ(r.task_motion, S(10.75) + S(2));

  bool deploy = false, regrasp = false, resume = false;
  for (const auto& e : r.trace) {
    if (e.process != "long#1") continue;
    if (e.event == "deploy") {
      deploy = true;
      EXPECT_EQ(e.time, S(4));
      EXPECT_NE(e.detail.find("cube_red -> deploy[0]"), std::string::npos) << e.detail;
    }
    if (e.event == "regrasp") {
      regrasp = true;
      EXPECT_EQ(e.time, back.time);
      EXPECT_NE(e.detail.find("cube_red from deploy[0]"), std::string::npos) << e.detail;
    }
    if (e.event == "resume") {
      resume = true;
      EXPECT_EQ(e.time, back.time + back.regrasp + back.restore);
      EXPECT_NE(e.detail.find("at 4.000000000 s of 10.750000000 s"), std::string::npos) << e.detail;
    }
  }
  EXPECT_TRUE(deploy);
  EXPECT_TRUE(regrasp);
  EXPECT_TRUE(resume);
}

TEST(Simulator, SlowerRobotMakesSwitchesCostlier) {
  TempDir dir;
  Scenario fast = LoadPreempt(dir, true);
  Scenario slow = fast;
  slow.limits.linear_speed_m_per_s = 0.05;
  const RunResult a = RunScenario(fast), b = RunScenario(slow);
  ASSERT_EQ(a.context_switches(), 2);
  ASSERT_EQ(b.context_switches(), 2);
  // Half the speed: the move parts double, the release time stays.
  EXPECT_LE(
      std::llabs((b.switches[0].deploy - S(0.25)).ns() - 2 * (a.switches[0].deploy - S(0.25)).ns()),
      2);
}

TEST(Simulator, NoFreeDeploySlotRefusesPreemption) {
  // Without a deploy area the cube in the gripper cannot be set down: the holder keeps the
  // robot and the urgent process waits for it.
  TempDir dir;
  const RunResult r = RunScenario(LoadPreempt(dir, true, /*with_deploy=*/false), true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const ProcessMetrics& lng = ProcessNamed(r, "long#1");
  const ProcessMetrics& urg = ProcessNamed(r, "urgent#1");
  EXPECT_EQ(lng.preemptions, 0);
  EXPECT_EQ(lng.terminated, S(10.75));
  EXPECT_EQ(urg.first_active, S(10.75));
  bool refused = false;
  for (const auto& e : r.trace) refused = refused || e.event == "no_deploy_slot";
  EXPECT_TRUE(refused);
}

// ---- stuck runs ----------------------------------------------------------------------------

std::string TwoStep(const std::string& name, const std::string& second_conditions) {
  return "behavior: " + name +
         "\nstates: [start, holding, done]\ninitial: start\nfinal: [done]\ntransitions:\n"
         "  - from: start\n    to: holding\n    conditions:\n"
         "      - {ref: mine, type: cube, features: {color: " +
         (name == "grab_b" ? std::string("blue") : std::string("red")) + "}, applied: {" + name +
         ": {at_most: 0}}}\n      - {ref: arm, type: arm}\n    action: {duration_s: 1}\n"
         "  - from: holding\n    to: done\n    conditions:\n      - {ref: mine, type: cube}\n" +
         second_conditions + "      - {ref: arm, type: arm}\n    action: {duration_s: 1}\n";
}

bool ReportHas(const RunResult& r, const std::vector<std::string>& parts) {
  for (const auto& line : r.report) {
    bool all = true;
    for (const auto& p : parts) all = all && line.find(p) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string Report(const RunResult& r) {
  std::string s;
  for (const auto& l : r.report) s += l + "\n";
  return s;
}

// hold_a keeps the bin for its whole (long) action but lets go of its cube early; hold_b
// grasps a cube and then needs that bin. When hold_b preempts hold_a and then waits for the
// bin with its cube in the gripper, only a deploy slot lets hold_a finish.
const char* kBinCondition = "      - {ref: bin, type: bin}\n";

std::string HoldA() { return PickBehavior("hold_a", "red", StraightSamples(2), kBinCondition); }

const std::string kHoldB =
    BehaviorHead("hold_b", {"start", "grasped", "done"}) +
    testing::WorldTransition("start", "grasped", FreshCube("hold_b", "blue"),
                             R"(        - [0, 0.30, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [1, 0.31, 0.3, 0.025, 1, 0, 0, 0, 1]
      tools:
        - {sample: 0, command: close, object: part}
)") +
    testing::WorldTransition("grasped", "done", "type: cube",
                             R"(        - [0, 0.31, 0.3, 0.025, 1, 0, 0, 0, 1]
        - [1, 0.32, 0.3, 0.025, 1, 0, 0, 0, 0]
      tools:
        - {sample: 1, command: open}
)",
                             kBinCondition);

Scenario LoadHold(const TempDir& dir, bool with_deploy) {
  dir.Write("hold_a.yaml", HoldA());
  dir.Write("hold_b.yaml", kHoldB);
  std::string s =
      "robot:\n  home: {position: [0.5, 0, 0.025]}\n  linear_speed_m_per_s: 0.1\n  grasp_s: 0.5\n"
      "  release_s: 0.25\n";
  if (with_deploy)
    s += "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, slots: 1}\n";
  s += "behaviors:\n  - {file: hold_a.yaml, priority: 2}\n  - {file: hold_b.yaml, priority: "
       "1}\nobjects:\n"
       "  - {id: bin, type: bin, pose: {position: [0.7, 0, 0.05]}}\n"
       "  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: red}}\n"
       "  - {id: cube_blue, type: cube, pose: {position: [0.3, 0.3, 0.025]}, features: {color: "
       "blue}, arrival_s: 5}\n"
       "scheduler: ps\n";
  return LoadScenario(dir.Write("hold.yaml", s));
}

TEST(Simulator, BlockedHolderDeploysItsObjectSoTheOtherCanFinish) {
  TempDir dir;
  const RunResult r = RunScenario(LoadHold(dir, true), true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted) << r.report.size();
  const ProcessMetrics& a = ProcessNamed(r, "hold_a#1");
  const ProcessMetrics& b = ProcessNamed(r, "hold_b#1");
  EXPECT_EQ(a.preemptions, 1);
  EXPECT_EQ(RunningTime(r, "hold_a#1"), S(10.75));
  EXPECT_LT(a.terminated, b.terminated);
  EXPECT_GT(b.blocked_total, SimTime::Zero());
  bool deployed_blue = false;
  for (const auto& e : r.trace) {
    deployed_blue = deployed_blue || (e.event == "deploy" && e.process == "hold_b#1" &&
                                      e.detail.find("cube_blue") != std::string::npos);
  }
  EXPECT_TRUE(deployed_blue);
}

TEST(Simulator, BlockedHolderWithoutDeploySlotEndsStuckNotAborted) {
  // Regression: the simulator used to abort ("no free deploy slot") here.
  TempDir dir;
  const RunResult r = RunScenario(LoadHold(dir, false), true);
  EXPECT_EQ(r.outcome, RunOutcome::kStuck);
  EXPECT_TRUE(ReportHas(r, {"hold_b#1", "'grasped'", "bin (held by hold_a#1)"})) << Report(r);
  EXPECT_TRUE(ReportHas(r, {"the gripper holds cube_blue for hold_b#1", "no deploy slot is free"}))
      << Report(r);
  EXPECT_FALSE(ProcessNamed(r, "hold_a#1").finished);
}

TEST(Simulator, UnmatchableConditionEndsStuckWithAReport) {
  TempDir dir;
  dir.Write("needs.yaml",
            TwoStep("needs", "      - {ref: bin, type: bin, features: {color: purple}}\n"));
  const Scenario sc = LoadScenario(dir.Write(
      "s.yaml",
      "behaviors:\n  - {file: needs.yaml}\nobjects:\n"
      "  - {id: cube_red, type: cube, pose: {position: [0, 0, 0]}, features: {color: red}}\n"
      "  - {id: bin_grey, type: bin, pose: {position: [1, 0, 0]}, features: {color: grey}}\n"));
  const RunResult r = RunScenario(sc, true);
  EXPECT_EQ(r.outcome, RunOutcome::kStuck);
  ASSERT_EQ(r.processes.size(), 1u);
  EXPECT_FALSE(r.processes[0].finished);
  EXPECT_EQ(r.end_time, S(1));
  ASSERT_FALSE(r.report.empty());
  EXPECT_NE(r.report[0].find("stuck"), std::string::npos) << Report(r);
  EXPECT_TRUE(
      ReportHas(r, {"needs#1", "'holding'", "bin:bin{color=purple}", "no resource matches"}))
      << Report(r);
  bool traced = false;
  for (const auto& e : r.trace) traced = traced || e.event == "stuck";
  EXPECT_TRUE(traced);
}

TEST(Simulator, DeadlockOverTwoObjectsEndsStuckNamingBoth) {
  TempDir dir;
  dir.Write("grab_a.yaml",
            TwoStep("grab_a", "      - {ref: theirs, type: cube, features: {color: blue}}\n"));
  dir.Write("grab_b.yaml",
            TwoStep("grab_b", "      - {ref: theirs, type: cube, features: {color: red}}\n"));
  const Scenario sc = LoadScenario(dir.Write(
      "s.yaml",
      "behaviors:\n  - {file: grab_a.yaml}\n  - {file: grab_b.yaml}\nobjects:\n"
      "  - {id: cube_red, type: cube, pose: {position: [0, 0, 0]}, features: {color: red}}\n"
      "  - {id: cube_blue, type: cube, pose: {position: [1, 0, 0]}, features: {color: blue}}\n"));
  for (const char* sched : {"fcfs", "ps", "sjf", "srtf"}) {
    SCOPED_TRACE(sched);
    const auto policy = MakePolicy(sched);
    SimOptions opt;
    opt.check_invariants = true;
    const RunResult r = Simulate(sc, *policy, opt);
    EXPECT_EQ(r.outcome, RunOutcome::kStuck);
    ASSERT_EQ(r.processes.size(), 2u);
    EXPECT_EQ(r.end_time, S(2));  // both first steps ran, one after the other
    EXPECT_TRUE(
        ReportHas(r, {"grab_a#1", "'holding'", "color=blue", "cube_blue (held by grab_b#1)"}))
        << Report(r);
    EXPECT_TRUE(ReportHas(r, {"grab_b#1", "'holding'", "color=red", "cube_red (held by grab_a#1)"}))
        << Report(r);
  }
}

TEST(Simulator, TimeLimitEndsTheRunWithAReport) {
  Scenario sc = testing::ScenarioFromText("jobs:\n  - {id: A, burst_s: 100}\nmax_time_s: 10\n");
  const RunResult r = RunScenario(sc);
  EXPECT_EQ(r.outcome, RunOutcome::kTimeLimit);
  ASSERT_FALSE(r.report.empty());
  EXPECT_NE(r.report[0].find("time limit"), std::string::npos);
  EXPECT_FALSE(r.processes[0].finished);
}

// ---- determinism ---------------------------------------------------------------------------

TEST(Simulator, SameScenarioTwiceGivesByteIdenticalTraces) {
  for (const char* file : {"paper_setting1.yaml", "paper_setting2.yaml"}) {
    const Scenario sc = LoadScenario((SourceDir() / "experiments/scenarios" / file).string());
    for (const auto& [sched, q] :
         std::vector<std::pair<std::string, double>>{{"rr", 40}, {"ps", 0}, {"srtf", 0}}) {
      SCOPED_TRACE(std::string(file) + " " + sched);
      const auto policy = MakePolicy(sched, q);
      SimOptions opt;
      opt.record_trace = true;
      const std::string a = TraceToCsv(Simulate(sc, *policy, opt).trace);
      const std::string b = TraceToCsv(Simulate(sc, *policy, opt).trace);
      opt.check_invariants = true;
      const std::string c = TraceToCsv(Simulate(sc, *policy, opt).trace);
      EXPECT_GT(a.size(), 1000u);
      EXPECT_EQ(a, b);
      EXPECT_EQ(a, c);  // checking invariants does not change the run
    }
  }
}

TEST(Simulator, TraceCsvQuotesDetails) {
  std::vector<TraceEvent> t(1);
  t[0].time = S(1.25);
  t[0].process = "p#1";
  t[0].behavior = "p";
  t[0].event = "created";
  t[0].detail = "a, \"b\"";
  EXPECT_EQ(TraceToCsv(t),
            "time_s,process,behavior,event,detail\n1.250000000,p#1,p,created,\"a, \"\"b\"\"\"\n");
}

}  // namespace
}  // namespace robosched
