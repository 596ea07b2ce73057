// The kernel: process creation and binding, transitions, applied counts, withdrawal.

#include "robosched/scheduler/kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "../support/resource_builders.hpp"

namespace robosched {
namespace {

using testing::Cond;
using testing::Object;
using testing::Robot;

// pick: start --(part: fresh red cube, arm)--> carried --(part, bin, arm)--> done.
Behavior Pick(const std::string& name, const std::string& color) {
  BehaviorBuilder b(name);
  const auto s0 = b.AddState("start");
  const auto s1 = b.AddState("carried");
  const auto s2 = b.AddState("done", true);
  b.SetInitial(s0);
  Condition part = Cond("cube", color, "part");
  part.applied = {{name, 0, 0}};
  Transition t0;
  t0.from = s0;
  t0.to = s1;
  t0.conditions = {part, Cond("arm", "", "arm")};
  t0.action.fixed_duration_s = 1.0;
  Transition t1;
  t1.from = s1;
  t1.to = s2;
  t1.conditions = {part, Cond("bin", "", "bin"), Cond("arm", "", "arm")};
  t1.action.fixed_duration_s = 2.0;
  b.AddTransition(t0);
  b.AddTransition(t1);
  return std::move(b).Build();
}

std::vector<Resource> Scene() {
  return {Robot("arm"), Object("red1", "cube", "red"), Object("red2", "cube", "red"),
          Object("bin", "bin", "grey")};
}

TEST(Kernel, SpawnsOneProcessPerMatchingObjectAndBindsIt) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, -1}}, Scene());
  const auto ids = k.SpawnProcesses();
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(k.process(ids[0]).name, "pick#1");
  EXPECT_EQ(k.process(ids[1]).name, "pick#2");
  const auto a = k.Bound(ids[0], "part"), b = k.Bound(ids[1], "part");
  ASSERT_TRUE(a && b);
  EXPECT_NE(*a, *b);  // never two processes for the same object
  EXPECT_EQ(k.owner(*a), ids[0]);
  EXPECT_EQ(k.owner(*b), ids[1]);
  EXPECT_EQ(k.owner(0), kNoProcess);  // the arm is not bound at creation
  EXPECT_FALSE(k.Bound(ids[0], "arm"));
  EXPECT_TRUE(k.SpawnProcesses().empty());  // nothing left to bind
  EXPECT_EQ(k.process(ids[0]).status, ProcessStatus::kReady);
}

TEST(Kernel, BindingsReadAsAMapOfTheBoundRefsInRefOrder) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  k.SpawnProcesses();
  const ProcessId p = 0;
  const Bindings& b = k.process(p).bindings;
  // One slot per distinct ref of the behavior, in string order, bound or not.
  ASSERT_EQ(b.slots(), 3u);
  EXPECT_EQ(b.ref(0), "arm");
  EXPECT_EQ(b.ref(1), "bin");
  EXPECT_EQ(b.ref(2), "part");
  EXPECT_EQ(b.SlotOf("part"), 2u);
  EXPECT_EQ(b.SlotOf("nothing"), 3u);
  const ResourceIndex part = *k.Bound(p, "part");
  EXPECT_EQ(b.ToMap(), (std::map<std::string, ResourceIndex>{{"part", part}}));
  EXPECT_EQ(b.size(), 1u);
  EXPECT_EQ(b.count("arm"), 0u);
  EXPECT_THROW((void)b.at("arm"), std::out_of_range);
  k.SetStatus(p, ProcessStatus::kActive);
  k.BeginTransition(p);
  k.CompleteTransition(p);
  k.BeginTransition(p);
  std::vector<std::pair<std::string, ResourceIndex>> seen;
  for (const auto& [ref, r] : b) seen.emplace_back(ref, r);
  EXPECT_EQ(seen, (std::vector<std::pair<std::string, ResourceIndex>>{
                      {"arm", 0}, {"bin", 3}, {"part", part}}));
  EXPECT_EQ(b.find("bin")->second, 3u);
  EXPECT_EQ(b.at("arm"), 0u);
  // A copy is equal and independent; withdrawing the arm unbinds its slot only.
  Bindings copy = b;
  EXPECT_TRUE(copy == b);
  k.WithdrawPreemptive(p);
  EXPECT_EQ(b.slots(), 3u);
  EXPECT_EQ(b.slot(0), kUnassigned);
  EXPECT_EQ(b.ToMap(), (std::map<std::string, ResourceIndex>{{"bin", 3}, {"part", part}}));
  EXPECT_FALSE(copy == b);
  EXPECT_EQ(copy.at("arm"), 0u);
  const Bindings moved = std::move(copy);
  EXPECT_EQ(moved.size(), 3u);
  EXPECT_TRUE(copy.empty());  // NOLINT(bugprone-use-after-move): documented to have no slots
  EXPECT_EQ(copy.slots(), 0u);
}

TEST(Kernel, InstanceLimitDefersTheSecondProcess) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  ASSERT_EQ(k.SpawnProcesses().size(), 1u);
  EXPECT_TRUE(k.SpawnProcesses().empty());
  EXPECT_EQ(k.LiveInstances(0), 1);
  // Run the first process to the end; then the second one appears.
  const ProcessId p = 0;
  k.SetStatus(p, ProcessStatus::kActive);
  EXPECT_EQ(k.BeginTransition(p), 0u);
  EXPECT_FALSE(k.CompleteTransition(p));
  EXPECT_EQ(k.BeginTransition(p), 1u);
  EXPECT_TRUE(k.CompleteTransition(p));
  EXPECT_EQ(k.process(p).status, ProcessStatus::kTerminated);
  const auto next = k.SpawnProcesses();
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(k.process(next[0]).name, "pick#2");
  EXPECT_NE(*k.Bound(next[0], "part"), *k.Bound(p, "part"));
}

TEST(Kernel, TerminationReleasesAndCountsApplications) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  k.SpawnProcesses();
  const ProcessId p = 0;
  const ResourceIndex part = *k.Bound(p, "part");
  k.SetStatus(p, ProcessStatus::kActive);
  k.BeginTransition(p);
  EXPECT_EQ(k.owner(0), p);  // the arm is acquired with the transition
  k.CompleteTransition(p);
  k.BeginTransition(p);
  const ResourceIndex bin = *k.Bound(p, "bin");
  EXPECT_EQ(k.owner(bin), p);
  std::vector<ResourceIndex> held = k.Held(p);
  EXPECT_EQ(held, (std::vector<ResourceIndex>{0, part, bin}));
  k.CompleteTransition(p);
  EXPECT_TRUE(k.Held(p).empty());
  EXPECT_EQ(k.resources()[part].AppliedCount("pick"), 1);
  EXPECT_EQ(k.resources()[bin].AppliedCount("pick"), 1);
  EXPECT_EQ(k.resources()[0].AppliedCount("pick"), 0);  // robot components are not counted
  // The finished cube is not picked again: only the other one spawns.
  const auto next = k.SpawnProcesses();
  ASSERT_EQ(next.size(), 1u);
  EXPECT_NE(*k.Bound(next[0], "part"), part);
  EXPECT_FALSE(k.AllTerminated());
}

TEST(Kernel, AbortTransitionKeepsStateAndResources) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  ASSERT_EQ(k.SpawnProcesses().size(), 1u);
  const ProcessId p = 0;
  k.SetStatus(p, ProcessStatus::kActive);
  EXPECT_EQ(k.BeginTransition(p), 0u);
  EXPECT_FALSE(k.CompleteTransition(p));
  EXPECT_EQ(k.BeginTransition(p), 1u);  // acquires the bin
  const std::size_t state = k.process(p).state;
  k.AbortTransition(p);
  EXPECT_FALSE(k.process(p).current_transition.has_value());
  EXPECT_EQ(k.process(p).state, state);
  EXPECT_EQ(k.owner(3), p);  // still holds the bin and its cube
  EXPECT_EQ(k.owner(*k.Bound(p, "part")), p);
  // The same transition begins again and completes.
  EXPECT_EQ(k.BeginTransition(p), 1u);
  EXPECT_TRUE(k.CompleteTransition(p));
}

TEST(Kernel, FailProcessReleasesWithoutCountingAndDoesNotRestartOnTheFailedObject) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  ASSERT_EQ(k.SpawnProcesses().size(), 1u);
  const ProcessId p = 0;
  const ResourceIndex part = *k.Bound(p, "part");
  k.SetStatus(p, ProcessStatus::kActive);
  EXPECT_EQ(k.BeginTransition(p), 0u);
  EXPECT_FALSE(k.CompleteTransition(p));
  EXPECT_EQ(k.BeginTransition(p), 1u);
  k.FailProcess(p, {part});
  EXPECT_EQ(k.process(p).status, ProcessStatus::kTerminated);
  EXPECT_TRUE(k.process(p).failed);
  EXPECT_FALSE(k.process(p).current_transition.has_value());
  for (ResourceIndex r = 0; r < k.resources().size(); ++r) {
    EXPECT_EQ(k.owner(r), kNoProcess) << k.resources()[r].id;
    EXPECT_EQ(k.resources()[r].applied.count("pick"), 0u) << k.resources()[r].id;
  }
  // The next pick process takes the other red cube, never the failed one; once that one is
  // done, nothing is left for pick.
  const auto next = k.SpawnProcesses();
  ASSERT_EQ(next.size(), 1u);
  const ResourceIndex other = *k.Bound(next[0], "part");
  EXPECT_NE(other, part);
  EXPECT_EQ(k.owner(part), kNoProcess);  // free for other behaviors
  k.SetStatus(next[0], ProcessStatus::kActive);
  k.BeginTransition(next[0]);
  k.CompleteTransition(next[0]);
  k.BeginTransition(next[0]);
  EXPECT_TRUE(k.CompleteTransition(next[0]));
  EXPECT_TRUE(k.SpawnProcesses().empty());
  EXPECT_EQ(k.owner(part), kNoProcess);
  EXPECT_TRUE(k.AllTerminated());
}

TEST(Kernel, StatusFollowsWhoHoldsWhat) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, -1}}, Scene());
  k.SpawnProcesses();
  k.SetStatus(0, ProcessStatus::kActive);
  k.BeginTransition(0);  // 0 holds the arm
  // Process 1 needs the arm held by 0: it is ready (the arm can be withdrawn), not runnable.
  const auto n1 = k.Next(1);
  EXPECT_FALSE(n1.check.can_run);
  EXPECT_TRUE(n1.check.ready);
  EXPECT_EQ(k.EvaluateStatus(1), ProcessStatus::kReady);
  k.WithdrawPreemptive(0);
  EXPECT_EQ(k.owner(0), kNoProcess);
  EXPECT_TRUE(k.Next(1).check.can_run);
  // The interrupted transition of 0 is still the one it resumes.
  EXPECT_EQ(k.Next(0).transition, 0u);
}

// A begun transition keeps its assignment: it is ready (Eq. 2) through withdrawals and with
// the arm taken by another process, as the full check (Next) finds; EvaluateStatus says so
// without checking when each condition has its own ref.
TEST(Kernel, BegunTransitionStaysReadyThroughWithdrawals) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, -1}}, Scene());
  ASSERT_EQ(k.SpawnProcesses().size(), 2u);
  k.SetStatus(0, ProcessStatus::kActive);
  EXPECT_EQ(k.BeginTransition(0), 0u);
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kReady);
  k.WithdrawPreemptive(0);
  k.SetStatus(0, ProcessStatus::kReady);
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kReady);
  EXPECT_TRUE(k.Next(0).check.ready);
  // Process 1 takes the arm: 0 is still ready (the arm can be withdrawn), not runnable.
  k.SetStatus(1, ProcessStatus::kActive);
  EXPECT_EQ(k.BeginTransition(1), 0u);
  EXPECT_EQ(k.owner(0), 1);
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kReady);
  EXPECT_TRUE(k.Next(0).check.ready);
  EXPECT_FALSE(k.CanRun(0));
  k.WithdrawPreemptive(1);
  k.SetStatus(1, ProcessStatus::kReady);
  EXPECT_TRUE(k.CanRun(0));
  k.SetStatus(0, ProcessStatus::kActive);
  const ResourceIndex part = *k.Bound(0, "part");
  EXPECT_FALSE(k.Bound(0, "arm").has_value());  // withdrawn: unbound
  EXPECT_EQ(k.BeginTransition(0), 0u);          // resumes the interrupted transition
  EXPECT_EQ(k.owner(0), 0);                     // the arm taken again and bound
  EXPECT_EQ(k.Bound(0, "arm"), std::optional<ResourceIndex>(0));
  EXPECT_EQ(k.Bound(0, "part"), std::optional<ResourceIndex>(part));
  EXPECT_EQ(k.Held(0), (std::vector<ResourceIndex>{0, part}));
  EXPECT_EQ(k.Held(1), std::vector<ResourceIndex>{*k.Bound(1, "part")});
  EXPECT_FALSE(k.CompleteTransition(0));
  EXPECT_EQ(k.BeginTransition(0), 1u);
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kReady);
}

// EvaluateStatus takes a begun transition as ready because each of its conditions has its own
// ref (slot); a machine naming a ref twice in one transition is refused when built.
TEST(Kernel, ATransitionNamesEachRefOnce) {
  BehaviorBuilder b("pair");
  const auto s0 = b.AddState("start");
  const auto s1 = b.AddState("done", true);
  b.SetInitial(s0);
  Transition t;
  t.from = s0;
  t.to = s1;
  t.conditions = {Cond("cube", "red", "part"), Cond("cube", "red", "part"), Cond("arm", "", "arm")};
  t.action.fixed_duration_s = 1.0;
  b.AddTransition(t);
  EXPECT_THROW(std::move(b).Build(), std::invalid_argument);
}

// Without an instance limit, a process's end wakes its behavior only through what it frees:
// a used-up object (pruned from its pool) starts nothing, one that may be used again does.
TEST(Kernel, EndingProcessesRestartOnlyOnObjectsStillUsable) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, -1}},
           {Robot("arm"), Object("red1", "cube", "red"), Object("bin", "bin", "grey")});
  ASSERT_EQ(k.SpawnProcesses().size(), 1u);
  k.SetStatus(0, ProcessStatus::kActive);
  k.BeginTransition(0);
  k.CompleteTransition(0);
  k.BeginTransition(0);
  EXPECT_TRUE(k.CompleteTransition(0));
  EXPECT_TRUE(k.SpawnProcesses().empty());  // red1 is done, the bin is no start object
  // A behavior that may apply twice to a cube starts again on it after its first end.
  BehaviorBuilder b("twice");
  const auto s0 = b.AddState("start");
  const auto s1 = b.AddState("done", true);
  b.SetInitial(s0);
  Condition part = Cond("cube", "red", "part");
  part.applied = {{"twice", 0, 1}};
  Transition t;
  t.from = s0;
  t.to = s1;
  t.conditions = {part, Cond("arm", "", "arm")};
  t.action.fixed_duration_s = 1.0;
  b.AddTransition(t);
  const Behavior twice = std::move(b).Build();
  Kernel k2({{&twice, 0, -1}}, {Robot("arm"), Object("red1", "cube", "red")});
  for (int round = 1; round <= 2; ++round) {
    const auto ids = k2.SpawnProcesses();
    ASSERT_EQ(ids.size(), 1u) << round;
    k2.SetStatus(ids[0], ProcessStatus::kActive);
    k2.BeginTransition(ids[0]);
    EXPECT_TRUE(k2.CompleteTransition(ids[0]));
  }
  EXPECT_EQ(k2.resources()[1].AppliedCount("twice"), 2);
  EXPECT_TRUE(k2.SpawnProcesses().empty());
}

TEST(Kernel, BlockedOnMissingBinAndDescribeWait) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, -1}}, {Robot("arm"), Object("red1", "cube", "red")});
  k.SpawnProcesses();
  k.SetStatus(0, ProcessStatus::kActive);
  k.BeginTransition(0);
  k.CompleteTransition(0);
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kBlocked);  // no bin in the scene
  const auto lines = k.DescribeWait(0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("pick#1"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("carried"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("bin"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("no resource matches"), std::string::npos) << lines[0];
  // An observer reports a bin: the process can go on.
  k.AddResource(Object("bin", "bin", "grey"));
  EXPECT_EQ(k.EvaluateStatus(0), ProcessStatus::kReady);
}

TEST(Kernel, FirstRunnableOutgoingTransitionInDeclaredOrder) {
  // s0 --(part, arm)--> s1; s1 has two outgoing transitions: to a (needs a bin) and to b
  // (needs only the arm). Start conditions are those of s0's first transition.
  BehaviorBuilder b("choice");
  const auto s0 = b.AddState("s0"), s1 = b.AddState("s1"), sa = b.AddState("a", true),
             sb = b.AddState("b", true);
  b.SetInitial(s0);
  Condition part = Cond("cube", "", "part");
  part.applied = {{"choice", 0, 0}};
  Transition t0{s0, s1, {part, Cond("arm", "", "arm")}, {}};
  t0.action.fixed_duration_s = 1;
  Transition ta{s1, sa, {part, Cond("bin", "", "bin"), Cond("arm", "", "arm")}, {}};
  ta.action.fixed_duration_s = 1;
  Transition tb{s1, sb, {part, Cond("arm", "", "arm")}, {}};
  tb.action.fixed_duration_s = 1;
  b.AddTransition(t0);
  b.AddTransition(ta);
  b.AddTransition(tb);
  const Behavior choice = std::move(b).Build();
  auto after_first_step = [&](Kernel& k) {
    ASSERT_EQ(k.SpawnProcesses().size(), 1u);
    k.SetStatus(0, ProcessStatus::kActive);
    ASSERT_EQ(k.BeginTransition(0), 0u);
    ASSERT_FALSE(k.CompleteTransition(0));
  };
  {
    Kernel k({{&choice, 0, -1}}, {Robot("arm"), Object("c", "cube", "red")});
    after_first_step(k);
    EXPECT_EQ(k.Next(0).transition, 2u);  // the first can-run one, not the first declared
  }
  {
    Kernel k({{&choice, 0, -1}},
             {Robot("arm"), Object("c", "cube", "red"), Object("bin", "bin", "x")});
    after_first_step(k);
    EXPECT_EQ(k.Next(0).transition, 1u);  // both can run: declared order wins
  }
  {
    // Neither can run (the arm is held by another process): the first ready one is reported.
    Kernel k({{&choice, 0, -1}},
             {Robot("arm"), Object("c", "cube", "red"), Object("d", "cube", "blue")});
    ASSERT_EQ(k.SpawnProcesses().size(), 2u);
    k.SetStatus(0, ProcessStatus::kActive);
    k.BeginTransition(0);
    k.CompleteTransition(0);
    k.WithdrawPreemptive(0);
    k.SetStatus(0, ProcessStatus::kReady);
    k.SetStatus(1, ProcessStatus::kActive);
    k.BeginTransition(1);  // 1 holds the arm now
    const auto nt = k.Next(0);
    EXPECT_EQ(nt.transition, 2u);  // transition 1 needs a bin nobody has: blocked, not ready
    EXPECT_TRUE(nt.check.ready);
    EXPECT_FALSE(nt.check.can_run);
  }
}

TEST(Kernel, RobotOnlyBehaviorSpawnsOnce) {
  BehaviorBuilder b("wave");
  const auto s0 = b.AddState("s0"), s1 = b.AddState("s1", true);
  b.SetInitial(s0);
  Transition t{s0, s1, {Cond("arm", "", "arm")}, {}};
  t.action.fixed_duration_s = 1;
  b.AddTransition(t);
  const Behavior wave = std::move(b).Build();
  Kernel k({{&wave, 0, -1}}, {Robot("arm")});
  EXPECT_EQ(k.SpawnProcesses().size(), 1u);
  EXPECT_TRUE(k.SpawnProcesses().empty());
}

// A resumed transition takes each withdrawn (unbound) condition's first candidate as the full
// check would: a resource it holds before any free one, else the first free one, never one
// another process holds.
TEST(Kernel, ResumeTakesWhatItHoldsElseTheFirstFreeCandidate) {
  // Two arms: the resumed process takes the free one when the other is held.
  {
    const Behavior pick = Pick("pick", "red");
    Resource arm_b = Robot("arm");
    arm_b.id = "arm_b";
    Kernel k({{&pick, 0, -1}}, {Robot("arm"), arm_b, Object("red1", "cube", "red"),
                                Object("red2", "cube", "red"), Object("bin", "bin", "grey")});
    ASSERT_EQ(k.SpawnProcesses().size(), 2u);
    k.SetStatus(0, ProcessStatus::kActive);
    EXPECT_EQ(k.BeginTransition(0), 0u);
    EXPECT_EQ(k.Bound(0, "arm"), std::optional<ResourceIndex>(0));
    k.WithdrawPreemptive(0);
    k.SetStatus(0, ProcessStatus::kReady);
    k.SetStatus(1, ProcessStatus::kActive);
    EXPECT_EQ(k.BeginTransition(1), 0u);
    EXPECT_EQ(k.owner(0), 1);               // the first arm, free again
    k.SetStatus(1, ProcessStatus::kReady);  // keeps it
    k.SetStatus(0, ProcessStatus::kActive);
    EXPECT_EQ(k.BeginTransition(0), 0u);  // resumed on the second arm
    EXPECT_EQ(k.owner(1), 0);
    EXPECT_EQ(k.Bound(0, "arm"), std::optional<ResourceIndex>(1));
    EXPECT_EQ(k.Held(0), (std::vector<ResourceIndex>{1, *k.Bound(0, "part")}));
    EXPECT_EQ(k.Held(1), (std::vector<ResourceIndex>{0, *k.Bound(1, "part")}));
  }
  // A condition without a ref keeps the object it holds although an earlier one is free.
  {
    BehaviorBuilder b("take");
    const auto s0 = b.AddState("s0"), s1 = b.AddState("s1", true);
    b.SetInitial(s0);
    Transition t{s0, s1, {Cond("cube", "red"), Cond("arm", "", "arm")}, {}};
    t.action.fixed_duration_s = 1;
    b.AddTransition(t);
    const Behavior take = std::move(b).Build();
    Kernel k({{&take, 0, -1}},
             {Robot("arm"), Object("red1", "cube", "red"), Object("red2", "cube", "red")});
    ASSERT_EQ(k.SpawnProcesses(), (std::vector<ProcessId>{0, 1}));
    EXPECT_EQ(k.Held(1), std::vector<ResourceIndex>{2});
    k.FailProcess(0, {1});  // red1 free again, and not taken by a new process
    EXPECT_EQ(k.owner(1), kNoProcess);
    EXPECT_TRUE(k.SpawnProcesses().empty());
    k.SetStatus(1, ProcessStatus::kActive);
    EXPECT_EQ(k.BeginTransition(1), 0u);
    k.WithdrawPreemptive(1);
    EXPECT_EQ(k.Held(1), std::vector<ResourceIndex>{2});
    EXPECT_EQ(k.BeginTransition(1), 0u);  // resumed: red2 again, not the free red1
    EXPECT_EQ(k.Held(1), (std::vector<ResourceIndex>{0, 2}));
    EXPECT_EQ(k.owner(1), kNoProcess);
    EXPECT_TRUE(k.CompleteTransition(1));
    EXPECT_EQ(k.resources()[2].AppliedCount("take"), 1);
    EXPECT_EQ(k.resources()[1].AppliedCount("take"), 0);
  }
}

// `prefix` followed by `i` in decimal.
std::string Numbered(const std::string& prefix, int i) {
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

// More condition keys than the key table first has room for (it grows, keeping every key):
// each transition waits for the cube of its own colour, found through its pool as it arrives.
TEST(Kernel, ManyConditionKeysEachFindTheirArrivals) {
  constexpr int kColors = 40;
  BehaviorBuilder b("chain");
  std::vector<std::size_t> states;
  for (int i = 0; i <= kColors; ++i) states.push_back(b.AddState(Numbered("s", i), i == kColors));
  b.SetInitial(states[0]);
  for (int i = 0; i < kColors; ++i) {
    Transition t{states[static_cast<std::size_t>(i)],
                 states[static_cast<std::size_t>(i + 1)],
                 {Cond("cube", Numbered("c", i), Numbered("p", i)), Cond("arm", "", "arm")},
                 {}};
    t.action.fixed_duration_s = 1;
    b.AddTransition(t);
  }
  const Behavior chain = std::move(b).Build();
  Kernel k({{&chain, 0, -1}}, {Robot("arm")});
  EXPECT_TRUE(k.SpawnProcesses().empty());
  // The other colours first, in reverse: none starts the behavior.
  for (int i = kColors - 1; i >= 1; --i)
    k.AddResource(Object(Numbered("cube", i), "cube", Numbered("c", i)));
  k.AddResource(Object("blue", "cube", "blue"));  // no condition asks for it
  EXPECT_TRUE(k.SpawnProcesses().empty());
  const ResourceIndex first = k.AddResource(Object("cube0", "cube", "c0"));
  ASSERT_EQ(k.SpawnProcesses(), std::vector<ProcessId>{0});
  EXPECT_EQ(k.Bound(0, "p0"), std::optional<ResourceIndex>(first));
  for (int i = 0; i < kColors; ++i) {
    ASSERT_TRUE(k.CanRun(0)) << i;
    k.SetStatus(0, ProcessStatus::kActive);
    EXPECT_EQ(k.BeginTransition(0), static_cast<std::size_t>(i));
    // cube<i> arrived at index kColors - i (cube0 last, after blue).
    const ResourceIndex want = i == 0 ? first : static_cast<ResourceIndex>(kColors - i);
    EXPECT_EQ(k.Bound(0, Numbered("p", i)), std::optional<ResourceIndex>(want)) << i;
    EXPECT_EQ(k.CompleteTransition(0), i == kColors - 1);
  }
  EXPECT_TRUE(k.AllTerminated());
}

// A new process takes over the held list an ended one left: empty, then only its own.
TEST(Kernel, ANewProcessHoldsOnlyWhatItTook) {
  const Behavior pick = Pick("pick", "red");
  Kernel k({{&pick, 0, 1}}, Scene());
  ASSERT_EQ(k.SpawnProcesses(), std::vector<ProcessId>{0});
  EXPECT_EQ(k.BeginTransition(0), 0u);
  EXPECT_FALSE(k.CompleteTransition(0));
  EXPECT_EQ(k.BeginTransition(0), 1u);
  EXPECT_EQ(k.Held(0), (std::vector<ResourceIndex>{0, 1, 3}));
  EXPECT_TRUE(k.CompleteTransition(0));
  EXPECT_TRUE(k.Held(0).empty());
  ASSERT_EQ(k.SpawnProcesses(), std::vector<ProcessId>{1});
  EXPECT_EQ(k.Held(1), std::vector<ResourceIndex>{2});
  EXPECT_TRUE(k.Held(0).empty());
  k.FailProcess(1);
  EXPECT_TRUE(k.Held(1).empty());
}

}  // namespace
}  // namespace robosched
