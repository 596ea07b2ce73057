// Unstable placements as scheduler events (policy fail, retry, continue) and deploy slots that
// stack objects of different sizes, with and without the Bullet model.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/placement.hpp"
#include "support/behavior_fixtures.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::PickBehavior;
using testing::ProcessNamed;
using testing::TempDir;

int Count(const RunResult& r, const std::string& process, const std::string& event) {
  return static_cast<int>(std::count_if(r.trace.begin(), r.trace.end(), [&](const TraceEvent& e) {
    return e.event == event && (process.empty() || e.process == process);
  }));
}

RunResult RunWith(const Scenario& sc, const PlacementModel* placement) {
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions o;
  o.placement = placement;
  o.record_trace = true;
  o.record_motions = true;
  o.check_invariants = true;
  return Simulate(sc, *policy, o);
}

// ---- a tall box released tilted by 30 degrees: it topples --------------------------------

// Grasps the 0.04 x 0.04 x 0.20 m box upright, carries it and opens with the gripper (and the
// box) tilted 30 degrees about x, its lowest edge 28 mm above the table: it falls on its side.
std::string PlaceTall(const std::string& policy_lines) {
  return testing::BehaviorHead("place_tall", {"start", "held", "placed"}, policy_lines) +
         testing::WorldTransition("start", "held", "type: box, applied: {place_tall: {at_most: 0}}",
                                  R"(        - [0, 0.3, 0.2, 0.15, 1, 0, 0, 0, 0]
        - [1, 0.3, 0.2, 0.1, 1, 0, 0, 0, 1]
      tools:
        - {sample: 1, command: close, object: part}
)") +
         testing::WorldTransition("held", "placed", "type: box",
                                  R"(        - [0, 0.3, 0.2, 0.1, 1, 0, 0, 0, 1]
        - [2, 0.3, 0.0, 0.15, 1, 0, 0, 0, 1]
        - [4, 0.3, 0.0, 0.125, 0.96592582628906831, 0.25881904510252074, 0, 0, 1]
      tools:
        - {sample: 2, command: open}
)");
}

// Carries the blue cube across the table and sets it down 2 mm above the table: stable.
const std::string kMoveBlue = PickBehavior("move_blue", "blue",
                                           R"(        - [0, 0.6, 0.3, 0.025, 1, 0, 0, 0, 1]
        - [2, 0.6, 0.1, 0.045, 1, 0, 0, 0, 1]
        - [4, 0.6, -0.2, 0.027, 1, 0, 0, 0, 1]
)" + testing::CloseThenOpen(2));

// The cell of the tall box and the blue cube: place_tall.yaml (`tall_entry`: its entry after
// the file name), move_blue.yaml (`blue_entry`), the blue cube (`blue_extra`: after its
// features) and `scheduler`. The place_tall entry is on line 10.
std::string ToppleCell(const std::string& tall_entry, const std::string& blue_entry,
                       const std::string& blue_extra, const std::string& scheduler) {
  std::string s = testing::RobotBlock("0.3, 0.2, 0.3");
  s += R"(deploy_areas:
  - {id: deploy, pose: {position: [0.2, -0.4, 0.025]}, slots: 1}
behaviors:
  - {file: place_tall.yaml, )";
  s += tall_entry;
  s += "}\n  - {file: move_blue.yaml, ";
  s += blue_entry;
  s += R"(}
objects:
  - {id: tall, type: box, size: [0.04, 0.04, 0.2], pose: {position: [0.3, 0.2, 0.1]}}
  - {id: cube_blue, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.6, 0.3, 0.025]},
     features: {color: blue})";
  s += blue_extra;
  s += "}\nscheduler: ";
  s += scheduler;
  s += '\n';
  return s;
}

Scenario ToppleScenario(const TempDir& dir, const std::string& policy_lines,
                        const std::string& entry = "") {
  dir.Write("place_tall.yaml", PlaceTall(policy_lines));
  dir.Write("move_blue.yaml", kMoveBlue);
  return LoadScenario(
      dir.Write("topple.yaml", ToppleCell("priority: 1" + entry, "priority: 2", "", "fcfs")));
}

/// The last placement of `object`.
const PlacementRecord& LastPlacement(const RunResult& r, const std::string& object) {
  for (auto it = r.placements.rbegin(); it != r.placements.rend(); ++it) {
    if (it->object == object) return *it;
  }
  ADD_FAILURE() << "no placement of " << object;
  static const PlacementRecord kNone;
  return kNone;
}

/// The tall box as the last motion that starts after `after` sees it.
std::optional<ObjectState> SeenAfter(const RunResult& r, SimTime after, const std::string& id) {
  std::optional<ObjectState> seen;
  for (const auto& m : r.motions) {
    if (m.start <= after) continue;
    for (const auto& o : m.world) {
      if (o.id == id) seen = o;
    }
  }
  return seen;
}

TEST(UnstablePlacementPolicy, FailEndsTheProcessKeepsTheObjectAndTheRunCompletes) {
  TempDir dir;
  const Scenario sc = ToppleScenario(dir, "");  // default policy: fail
  ASSERT_EQ(sc.behaviors[0].behavior->placement_policy().on_unstable,
            UnstablePlacementPolicy::kFail);
  const BulletPlacementModel bullet;
  const RunResult r = RunWith(sc, &bullet);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(r.processes.size(), 2u);  // place_tall is not started again on the box
  const ProcessMetrics& tall = ProcessNamed(r, "place_tall#1");
  EXPECT_TRUE(tall.failed);
  EXPECT_FALSE(tall.finished);
  EXPECT_NE(tall.failure.find("unstable placement in transition 1"), std::string::npos)
      << tall.failure;
  EXPECT_NE(tall.failure.find("tall: up axis tilted"), std::string::npos) << tall.failure;
  EXPECT_EQ(r.failed_processes(), 1);
  EXPECT_EQ(Count(r, "place_tall#1", "failed"), 1);
  EXPECT_EQ(Count(r, "place_tall#1", "terminated"), 0);
  EXPECT_EQ(Count(r, "", "retry"), 0);
  // The other process runs after it and completes.
  const ProcessMetrics& blue = ProcessNamed(r, "move_blue#1");
  EXPECT_TRUE(blue.finished);
  EXPECT_FALSE(blue.failed);
  EXPECT_GE(blue.first_active, tall.terminated);
  // The box lies on its side where it came to rest, and later motions see it there.
  const PlacementRecord& p = LastPlacement(r, "tall");
  EXPECT_FALSE(p.stable);
  EXPECT_LT(p.pose.position.z(), 0.03);
  EXPECT_GT(p.pose.position.z(), 0.0);
  const auto seen = SeenAfter(r, tall.terminated, "tall");
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->pose.position, p.pose.position);
  EXPECT_EQ(seen->pose.orientation.coeffs(), p.pose.orientation.coeffs());
}

TEST(UnstablePlacementPolicy, RetryRollsBackAndRunsTheTransitionAgainThenFails) {
  TempDir dir;
  const Scenario sc = ToppleScenario(dir, "on_unstable_placement: retry\nmax_retries: 2\n");
  const BulletPlacementModel bullet;
  const RunResult r = RunWith(sc, &bullet);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(r.processes.size(), 2u);
  const ProcessMetrics& tall = ProcessNamed(r, "place_tall#1");
  // The same release topples every time: two retries, then the process fails.
  EXPECT_EQ(tall.retries, 2);
  EXPECT_TRUE(tall.failed);
  EXPECT_NE(tall.failure.find("after 2 retries"), std::string::npos) << tall.failure;
  EXPECT_EQ(Count(r, "place_tall#1", "retry"), 2);
  EXPECT_EQ(Count(r, "place_tall#1", "unstable_placement"), 3);
  EXPECT_EQ(Count(r, "place_tall#1", "failed"), 1);
  // Each retry grasps the box again where it came to rest and runs transition 1 from its
  // start (transition 0 ran once).
  EXPECT_EQ(Count(r, "place_tall#1", "regrasp"), 2);
  int starts1 = 0, starts0 = 0;
  for (const auto& e : r.trace) {
    if (e.process != "place_tall#1" || e.event != "transition_start") continue;
    starts0 += e.detail.rfind("transition 0 ", 0) == 0 ? 1 : 0;
    starts1 += e.detail.rfind("transition 1 ", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(starts0, 1);
  EXPECT_EQ(starts1, 3);
  int regrasps = 0;
  for (const auto& m : r.motions) {
    if (m.kind != MotionKind::kRegrasp || m.process != "place_tall#1") continue;
    ++regrasps;
    ASSERT_EQ(m.tools.size(), 1u);
    EXPECT_TRUE(m.tools[0].close);
    EXPECT_EQ(m.tools[0].object, "tall");
    // The gripper goes to the box lying on the table.
    const Pose obj = m.poses.back() * m.tools[0].offset;
    EXPECT_LT(obj.position.z(), 0.03);
  }
  EXPECT_EQ(regrasps, 2);
  // Deterministic: every attempt ends in the same pose.
  std::vector<Pose> poses;
  for (const auto& p : r.placements) {
    if (p.object == "tall") poses.push_back(p.pose);
  }
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].position, poses[2].position);
  EXPECT_TRUE(ProcessNamed(r, "move_blue#1").finished);
  const auto seen = SeenAfter(r, tall.terminated, "tall");
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->pose.position, poses.back().position);
}

TEST(UnstablePlacementPolicy, ContinueOnlyReports) {
  TempDir dir;
  const Scenario sc = ToppleScenario(dir, "on_unstable_placement: continue\n");
  const BulletPlacementModel bullet;
  const RunResult r = RunWith(sc, &bullet);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const ProcessMetrics& tall = ProcessNamed(r, "place_tall#1");
  EXPECT_TRUE(tall.finished);
  EXPECT_FALSE(tall.failed);
  EXPECT_EQ(tall.retries, 0);
  EXPECT_EQ(r.unstable_placements(), 1);
  EXPECT_EQ(r.failed_processes(), 0);
  EXPECT_EQ(Count(r, "place_tall#1", "unstable_placement"), 1);
  EXPECT_EQ(Count(r, "place_tall#1", "terminated"), 1);
  EXPECT_TRUE(ProcessNamed(r, "move_blue#1").finished);
  EXPECT_FALSE(LastPlacement(r, "tall").stable);
}

TEST(UnstablePlacementPolicy, TheScenarioEntryOverridesTheBehaviorFile) {
  TempDir dir;
  const Scenario sc = ToppleScenario(dir, "on_unstable_placement: continue\n",
                                     ", on_unstable_placement: retry, max_retries: 3");
  const PlacementPolicy& policy = sc.behaviors[0].behavior->placement_policy();
  EXPECT_EQ(policy.on_unstable, UnstablePlacementPolicy::kRetry);
  EXPECT_EQ(policy.max_retries, 3);
  EXPECT_EQ(sc.behaviors[1].behavior->placement_policy().on_unstable,
            UnstablePlacementPolicy::kFail);
  const BulletPlacementModel bullet;
  const RunResult r = RunWith(sc, &bullet);
  EXPECT_EQ(ProcessNamed(r, "place_tall#1").retries, 3);
  EXPECT_TRUE(ProcessNamed(r, "place_tall#1").failed);
  try {
    (void)ToppleScenario(dir, "", ", on_unstable_placement: sometimes");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "behaviors[0].on_unstable_placement");
    EXPECT_EQ(e.line(), 10);
  }
  try {
    (void)ToppleScenario(dir, "", ", max_retries: 2");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "behaviors[0].max_retries");
  }
}

TEST(UnstablePlacementPolicy, WithoutPhysicsEveryPolicyFinishes) {
  TempDir dir;
  for (const char* lines : {"", "on_unstable_placement: retry\nmax_retries: 2\n"}) {
    const RunResult r = RunWith(ToppleScenario(dir, lines), nullptr);
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    EXPECT_EQ(r.failed_processes(), 0);
    EXPECT_EQ(r.unstable_placements(), 0);
    EXPECT_TRUE(ProcessNamed(r, "place_tall#1").finished);
  }
}

TEST(UnstablePlacementPolicy, SameInputsGiveIdenticalRuns) {
  TempDir dir;
  const Scenario sc = ToppleScenario(dir, "on_unstable_placement: retry\nmax_retries: 1\n");
  const BulletPlacementModel bullet;
  const RunResult a = RunWith(sc, &bullet);
  const RunResult b = RunWith(sc, &bullet);
  EXPECT_EQ(TraceToCsv(a.trace), TraceToCsv(b.trace));
  ASSERT_EQ(a.placements.size(), b.placements.size());
  for (std::size_t i = 0; i < a.placements.size(); ++i) {
    EXPECT_EQ(a.placements[i].pose.position, b.placements[i].pose.position);
    EXPECT_EQ(a.placements[i].pose.orientation.coeffs(), b.placements[i].pose.orientation.coeffs());
  }
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(ProcessNamed(a, "place_tall#1").failure, ProcessNamed(b, "place_tall#1").failure);
}

// A higher-priority job arrives while place_tall carries the box on after the release (the
// release is at sample 2 of 4): the preemption brings the lazily applied release up to date and
// the unstable placement is acted on at the suspension.
Scenario ToppleThenPreempt(const TempDir& dir, const std::string& policy_lines) {
  std::string tall = PlaceTall(policy_lines);
  const std::string from = "      tools:\n        - {sample: 2, command: open}\n";
  tall.replace(tall.find(from), from.size(),
               "        - [8, 0.3, -0.1, 0.3, 1, 0, 0, 0, 0]\n"
               "        - [12, 0.3, -0.2, 0.3, 1, 0, 0, 0, 0]\n" +
                   from);
  dir.Write("place_tall.yaml", tall);
  dir.Write("move_blue.yaml", kMoveBlue);
  return LoadScenario(
      dir.Write("topple.yaml", ToppleCell("priority: 2", "priority: 1", ", arrival_s: 9", "ps")));
}

TEST(UnstablePlacementPolicy, ActedOnWhenTheProcessIsSuspendedAfterTheRelease) {
  TempDir dir;
  const BulletPlacementModel bullet;
  {
    const RunResult r = RunWith(ToppleThenPreempt(dir, ""), &bullet);
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    const ProcessMetrics& tall = ProcessNamed(r, "place_tall#1");
    const ProcessMetrics& blue = ProcessNamed(r, "move_blue#1");
    EXPECT_TRUE(tall.failed);
    EXPECT_TRUE(blue.finished);
    // It fails when move_blue takes the robot, not when its own action would have ended.
    EXPECT_EQ(tall.terminated, blue.first_active);
    EXPECT_EQ(Count(r, "place_tall#1", "preempted"), 1);
  }
  {
    const RunResult r =
        RunWith(ToppleThenPreempt(dir, "on_unstable_placement: retry\nmax_retries: 1\n"), &bullet);
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    const ProcessMetrics& tall = ProcessNamed(r, "place_tall#1");
    EXPECT_EQ(tall.retries, 1);
    EXPECT_TRUE(tall.failed);
    EXPECT_TRUE(ProcessNamed(r, "move_blue#1").finished);
    // Rolled back at the suspension; the switch back grasps the box again where it lies and
    // restores to the start of transition 1 (not to the pose saved at the preemption).
    EXPECT_EQ(Count(r, "place_tall#1", "retry"), 1);
    EXPECT_EQ(Count(r, "place_tall#1", "regrasp"), 1);
    EXPECT_EQ(Count(r, "place_tall#1", "resume"), 0);
    bool regrasp_in_switch = false;
    for (const auto& sw : r.switches)
      regrasp_in_switch =
          regrasp_in_switch || (sw.to == "place_tall#1" && sw.regrasp > SimTime::Zero());
    EXPECT_TRUE(regrasp_in_switch);
  }
}

// ---- stacking in deploy slots ----------------------------------------------------------------

// Grasps a part at (0.5, y) and carries it 10 cm along +x in 10 s (1 cm per second), opening at
// the end: the part is held for the whole action.
std::string Long(const std::string& name, const std::string& color, double y, double z) {
  std::string samples;
  for (int i = 0; i <= 10; ++i) {
    samples += fmt::format("        - [{}, {}, {}, {}, 1, 0, 0, 0, 1]\n", i, 0.5 + 0.01 * i, y, z);
  }
  return PickBehavior(name, color, samples + testing::CloseThenOpen(10));
}

// A 4 s trajectory elsewhere, no tool commands.
const std::string kShort =
    PickBehavior("short", "blue", R"(        - [0, 0.30, 0.35, 0.1, 1, 0, 0, 0, 0]
        - [2, 0.32, 0.35, 0.1, 1, 0, 0, 0, 0]
        - [4, 0.34, 0.35, 0.1, 1, 0, 0, 0, 0]
)");

// Round robin (2 s slices) over a red cube (5 cm), a flat green box (3 cm high) and a
// tool-free job, with one deploy slot of stack 2 on the table. The slot pose's z (4 cm) fits
// neither part: with the surface at the table top, each part rests on the surface or on the
// part below.
Scenario StackScenario(const TempDir& dir, bool surface) {
  dir.Write("long_red.yaml", Long("long_red", "red", 0.0, 0.025));
  dir.Write("long_green.yaml", Long("long_green", "green", 0.2, 0.015));
  dir.Write("short.yaml", kShort);
  std::string s = testing::RobotBlock("0.5, 0, 0.1");
  s += R"(deploy_areas:
  - {id: deploy, pose: {position: [0.2, -0.4, 0.04]}, slots: 1, stack: 2)";
  s += surface ? ", surface_z_m: 0.0}\n" : "}\n";
  s += R"(behaviors:
  - {file: long_red.yaml}
  - {file: long_green.yaml}
  - {file: short.yaml}
objects:
  - {id: cube_red, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.5, 0, 0.025]},
     features: {color: red}}
  - {id: box_green, type: cube, size: [0.05, 0.05, 0.03], pose: {position: [0.5, 0.2, 0.015]},
     features: {color: green}}
  - {id: cube_blue, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.3, 0.35, 0.025]},
     features: {color: blue}}
scheduler: rr
quantum_s: 2
)";
  return LoadScenario(dir.Write("stack.yaml", s));
}

struct Deposit {
  std::string object;
  SimTime time;
  Pose pose;
};

std::vector<Deposit> Deposits(const RunResult& r) {
  std::vector<Deposit> out;
  for (const auto& p : r.placements) {
    if (p.deploy) out.push_back({p.object, p.time, p.pose});
  }
  return out;
}

void ExpectStacked(const RunResult& r, double tolerance) {
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted) << fmt::format("{}", fmt::join(r.report, "\n"));
  for (const auto& p : r.processes) EXPECT_TRUE(p.finished) << p.process;
  for (const auto& p : r.placements) EXPECT_TRUE(p.stable) << p.object << ": " << p.reason;
  // The red cube goes into the empty slot, onto the surface (z 0.025, not the slot's 0.04);
  // the green box is stacked on it: its bottom on the cube's top (0.05 + 0.015).
  bool green_on_red = false, red_on_surface = false;
  for (const auto& e : r.trace) {
    if (e.event != "deploy") continue;
    if (e.detail.rfind("box_green -> deploy[0] level 1", 0) == 0) green_on_red = true;
    if (e.detail.rfind("cube_red -> deploy[0] (", 0) == 0) red_on_surface = true;
  }
  EXPECT_TRUE(green_on_red);
  EXPECT_TRUE(red_on_surface);
  int red = 0, green = 0;
  for (const auto& d : Deposits(r)) {
    if (d.object == "cube_red") {
      ++red;
      EXPECT_NEAR(d.pose.position.z(), 0.025, tolerance);
    } else if (d.object == "box_green") {
      ++green;
      // Always on the red cube: the slot's stack only ever holds it under the green box.
      EXPECT_NEAR(d.pose.position.z(), 0.065, tolerance);
    }
    EXPECT_NEAR(d.pose.position.x(), 0.2, tolerance);
    EXPECT_NEAR(d.pose.position.y(), -0.4, tolerance);
  }
  EXPECT_GE(red, 1);
  EXPECT_GE(green, 1);
  // The red cube was buried under the green box: its process waited until it was on top.
  EXPECT_GE(Count(r, "long_red#1", "buried"), 1);
  // Every regrasp goes to where the object was deposited last.
  int regrasps = 0;
  const std::vector<Deposit> deposits = Deposits(r);
  for (const auto& m : r.motions) {
    if (m.kind != MotionKind::kRegrasp) continue;
    ++regrasps;
    ASSERT_EQ(m.tools.size(), 1u);
    const Deposit* last = nullptr;
    for (const auto& d : deposits) {
      if (d.object == m.tools[0].object && d.time <= m.start) last = &d;
    }
    ASSERT_NE(last, nullptr) << m.tools[0].object;
    const Pose obj = m.poses.back() * m.tools[0].offset;
    EXPECT_LT(TranslationDistance(obj, last->pose), 1e-9) << m.tools[0].object;
    // The object below is in the regrasp's world; the regrasped one is its contact.
    EXPECT_EQ(m.contacts, std::vector<std::string>{m.tools[0].object});
  }
  EXPECT_EQ(regrasps, static_cast<int>(deposits.size()));
  // Deposits on top of another object list it as a contact of the deploy motion.
  int stacked_deploys = 0;
  for (const auto& m : r.motions) {
    if (m.kind == MotionKind::kDeploy && !m.contacts.empty()) {
      ++stacked_deploys;
      EXPECT_EQ(m.held, "box_green");
      EXPECT_EQ(m.contacts, std::vector<std::string>{"cube_red"});
    }
  }
  EXPECT_GE(stacked_deploys, 1);
}

TEST(DeployStacking, TwoObjectsShareOneSlotWithoutPhysics) {
  TempDir dir;
  const RunResult r = RunWith(StackScenario(dir, true), nullptr);
  ExpectStacked(r, 1e-12);
}

TEST(DeployStacking, TwoObjectsShareOneSlotWithBullet) {
  TempDir dir;
  const BulletPlacementModel bullet;
  // With a placement model the surface defaults to the table top (here 0 as well).
  for (bool surface : {true, false}) {
    const RunResult r = RunWith(StackScenario(dir, surface), &bullet);
    ExpectStacked(r, 0.003);
  }
}

TEST(DeployStacking, WithoutSurfaceAndPhysicsTheEmptySlotKeepsItsPose) {
  TempDir dir;
  const RunResult r = RunWith(StackScenario(dir, false), nullptr);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  for (const auto& d : Deposits(r)) {
    // The red cube at the slot pose; the green box on its top (0.04 + 0.025 + 0.015).
    EXPECT_NEAR(d.pose.position.z(), d.object == "cube_red" ? 0.04 : 0.08, 1e-12) << d.object;
  }
}

TEST(DeployStacking, StackOneNeverStacks) {
  TempDir dir;
  Scenario sc = StackScenario(dir, true);
  sc.deploy_areas[0].stack = 1;
  const RunResult r = RunWith(sc, nullptr);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  for (const auto& e : r.trace) EXPECT_EQ(e.detail.find("level 1"), std::string::npos) << e.detail;
  EXPECT_EQ(Count(r, "", "buried"), 0);
}

TEST(DeployStacking, InvariantsHoldOverQuantaStacksAndSlots) {
  TempDir dir;
  const BulletPlacementModel bullet;
  int stacked = 0;
  for (const PlacementModel* model :
       {static_cast<const PlacementModel*>(nullptr), static_cast<const PlacementModel*>(&bullet)}) {
    for (double quantum : {0.5, 1.0, 2.0, 3.0, 5.0}) {
      for (int stack : {1, 2, 3}) {
        for (int slots : {1, 2}) {
          Scenario sc = StackScenario(dir, stack != 3);
          sc.quantum_s = quantum;
          sc.deploy_areas[0].stack = stack;
          sc.deploy_areas[0].slots = slots;
          SCOPED_TRACE(fmt::format("physics {} quantum {} stack {} slots {}", model != nullptr,
                                   quantum, stack, slots));
          RunResult r;
          try {
            r = RunWith(sc, model);
          } catch (const InvariantViolation& e) {
            ADD_FAILURE() << e.what();
            continue;
          }
          ASSERT_EQ(r.outcome, RunOutcome::kCompleted)
              << fmt::format("{}", fmt::join(r.report, "\n"));
          for (const auto& p : r.processes) EXPECT_TRUE(p.finished) << p.process;
          for (const auto& p : r.placements) EXPECT_TRUE(p.stable) << p.object << ": " << p.reason;
          for (const auto& e : r.trace) {
            if (e.event == "deploy" && e.detail.find(" level ") != std::string::npos) ++stacked;
          }
          // Every deposit is regrasped once, by the same process.
          int deploys = Count(r, "", "deploy"), regrasps = Count(r, "", "regrasp");
          EXPECT_EQ(deploys, regrasps);
        }
      }
    }
  }
  EXPECT_GT(stacked, 0);
}

// With physics, every release of the paper's settings rests stably under every scheduler of
// the table: no process fails.
TEST(PaperWithPhysicsPolicies, EveryTableRunIsStableAndNothingFails) {
  const BulletPlacementModel bullet;
  for (int setting : {1, 2}) {
    const Scenario sc = LoadScenario((testing::SourceDir() / "experiments/scenarios" /
                                      ("paper_setting" + std::to_string(setting) + ".yaml"))
                                         .string());
    for (const auto& [name, quantum] : std::vector<std::pair<std::string, double>>{
             {"ps", 0}, {"sjf", 0}, {"rr", 20}, {"rr", 40}, {"rr", 60}, {"rr", 80}, {"rr", 160}}) {
      SCOPED_TRACE(fmt::format("setting {} {} {}", setting, name, quantum));
      const auto policy = MakePolicy(name, quantum);
      SimOptions o;
      o.placement = &bullet;
      o.check_invariants = true;
      const RunResult r = Simulate(sc, *policy, o);
      ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
      EXPECT_FALSE(r.placements.empty());
      EXPECT_EQ(r.unstable_placements(), 0);
      EXPECT_EQ(r.failed_processes(), 0);
      for (const auto& p : r.processes) EXPECT_TRUE(p.finished) << p.process;
    }
  }
}

TEST(DeployStacking, ReportSaysWhoWaitsUnderWhom) {
  TempDir dir;
  Scenario sc = StackScenario(dir, true);
  sc.max_time_s = 30.0;  // the green box lies on the red cube from 16.8 s to 33.4 s
  const RunResult r = RunWith(sc, nullptr);
  ASSERT_EQ(r.outcome, RunOutcome::kTimeLimit);
  bool said = false;
  for (const auto& line : r.report) {
    said = said || line ==
                       "long_red#1 waits for its cube_red in deploy[0] under box_green "
                       "(deployed by long_green#1): it cannot be regrasped first";
  }
  EXPECT_TRUE(said) << fmt::format("{}", fmt::join(r.report, "\n"));
}

TEST(DeployStacking, SameInputsGiveIdenticalRuns) {
  TempDir dir;
  const BulletPlacementModel bullet;
  const Scenario sc = StackScenario(dir, true);
  const RunResult a = RunWith(sc, &bullet);
  const RunResult b = RunWith(sc, &bullet);
  EXPECT_EQ(TraceToCsv(a.trace), TraceToCsv(b.trace));
  ASSERT_EQ(a.placements.size(), b.placements.size());
  for (std::size_t i = 0; i < a.placements.size(); ++i)
    EXPECT_EQ(a.placements[i].pose.position, b.placements[i].pose.position);
}

}  // namespace
}  // namespace robosched
