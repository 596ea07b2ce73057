// The incremental kernel against the from-scratch reference (tests/support/reference_kernel.hpp):
// seeded random scenarios (abstract jobs and pick-and-place with overlapping conditions,
// arrivals, instance limits, applied-count coordination, failures, withdrawals) run through both
// operation by operation, and every answer and every table must agree.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "robosched/scheduler/kernel.hpp"
#include "support/reference_kernel.hpp"
#include "support/resource_builders.hpp"

namespace robosched {
namespace {

using testing::Cond;
using testing::Object;
using testing::Robot;

const char* const kColors[] = {"red", "blue", "green"};

Resource Job(const std::string& id) {
  Resource r;
  r.id = id;
  r.type = "job";
  r.features["id"] = id;
  return r;
}

Resource Cube(Random& rng, int n) {
  Resource r = Object(fmt::format("cube{}", n), "cube", kColors[rng.UniformInt(0, 2)]);
  r.features["mass"] = static_cast<double>(rng.UniformInt(1, 3));
  return r;
}

// An abstract job: its token (by id, not yet applied) and the arm, one step to done.
Behavior JobBehavior(const std::string& id) {
  BehaviorBuilder b(id);
  const auto s0 = b.AddState("waiting");
  const auto s1 = b.AddState("done", true);
  b.SetInitial(s0);
  Condition token = Cond("job", "", "job");
  token.features.push_back({"id", FeatureRequirement::Op::kEquals, id, 0, 0, {}});
  token.applied = {{id, 0, 0}};
  Transition t;
  t.from = s0;
  t.to = s1;
  t.conditions = {token, Cond("arm", "", "arm")};
  t.action.fixed_duration_s = 1.0;
  b.AddTransition(t);
  return std::move(b).Build();
}

// A pick-and-place behavior with random conditions: a part (any cube, a colour, a mass range or
// a set of colours), optionally a second part that overlaps the first (bipartite matching),
// optionally requiring another behavior to have been applied first; a second transition
// carrying the part to a bin with the arm and the gripper, or an alternative transition.
Behavior PickBehavior(Random& rng, const std::string& name, const std::string& before) {
  BehaviorBuilder b(name);
  const auto s0 = b.AddState("start");
  const auto s1 = b.AddState("carried");
  const auto s2 = b.AddState("done", true);
  b.SetInitial(s0);
  auto part_condition = [&](const std::string& ref) {
    Condition c = Cond("cube", "", ref);
    switch (rng.UniformInt(0, 3)) {
      case 0:
        break;
      case 1:
        c = Cond("cube", kColors[rng.UniformInt(0, 2)], ref);
        break;
      case 2:
        c.features.push_back({"mass",
                              FeatureRequirement::Op::kRange,
                              0.0,
                              1.0,
                              static_cast<double>(rng.UniformInt(1, 3)),
                              {}});
        break;
      default:
        c.features.push_back(
            {"color",
             FeatureRequirement::Op::kOneOf,
             0.0,
             0,
             0,
             {std::string(kColors[0]), std::string(kColors[rng.UniformInt(1, 2)])}});
    }
    c.applied = {{name, 0, 0}};
    if (!before.empty() && rng.Chance(0.3)) c.applied.push_back({before, 1, std::nullopt});
    return c;
  };
  Transition t0;
  t0.from = s0;
  t0.to = s1;
  t0.conditions = {part_condition("part"), Cond("arm", "", "arm")};
  if (rng.Chance(0.3)) t0.conditions.push_back(part_condition("second"));
  t0.action.fixed_duration_s = 1.0;
  Transition t1;
  t1.from = s1;
  t1.to = s2;
  t1.conditions = {t0.conditions[0], Cond("bin", "", "bin"), Cond("arm", "", "arm"),
                   Cond("gripper", "", "")};
  if (rng.Chance(0.4)) {
    // Two unbound bin conditions whose candidates overlap: decided by bipartite matching.
    t1.conditions[1] = Cond("bin");
    t1.conditions.push_back(Cond("bin", "grey"));
  }
  t1.action.fixed_duration_s = 2.0;
  b.AddTransition(t0);
  if (rng.Chance(0.3)) {
    Transition alt = t0;
    // Two unbound cube conditions whose candidates overlap: decided by bipartite matching.
    alt.conditions = {t0.conditions[0], Cond("arm", "", "arm"), Cond("cube"),
                      Cond("cube", kColors[rng.UniformInt(0, 2)])};
    b.AddTransition(alt);
  }
  b.AddTransition(t1);
  return std::move(b).Build();
}

struct World {
  std::vector<std::unique_ptr<Behavior>> behaviors;
  std::vector<BehaviorEntry> entries;
  std::vector<Resource> initial;
};

World RandomWorld(Random& rng, int& next_object) {
  World w;
  const int n_jobs = rng.UniformInt(0, 4);
  const int n_picks = rng.UniformInt(n_jobs == 0 ? 1 : 0, 4);
  for (int j = 0; j < n_jobs; ++j)
    w.behaviors.push_back(std::make_unique<Behavior>(JobBehavior(fmt::format("J{}", j))));
  for (int p = 0; p < n_picks; ++p) {
    const std::string before = p > 0 ? fmt::format("pick{}", p - 1) : "";
    w.behaviors.push_back(
        std::make_unique<Behavior>(PickBehavior(rng, fmt::format("pick{}", p), before)));
  }
  for (const auto& b : w.behaviors) {
    const int limit = rng.Chance(0.5) ? -1 : rng.UniformInt(1, 2);
    w.entries.push_back({b.get(), rng.UniformInt(0, 3), limit});
  }
  w.initial = {Robot("arm"), Robot("gripper"), Object("bin", "bin", "grey"),
               Object("bin2", "bin", rng.Chance(0.5) ? "grey" : "white")};
  for (int j = 0; j < n_jobs; ++j)
    if (rng.Chance(0.5)) w.initial.push_back(Job(fmt::format("J{}", j)));
  const int cubes = rng.UniformInt(0, 4);
  for (int c = 0; c < cubes; ++c) w.initial.push_back(Cube(rng, next_object++));
  return w;
}

void ExpectSameCheck(const ConditionCheck& a, const ConditionCheck& b, const std::string& where) {
  EXPECT_EQ(a.can_run, b.can_run) << where;
  EXPECT_EQ(a.ready, b.ready) << where;
  EXPECT_EQ(a.assignment, b.assignment) << where;
  EXPECT_EQ(a.unmatched, b.unmatched) << where;
  EXPECT_EQ(a.used_matching, b.used_matching) << where;
}

// Every table and every answer of the two kernels.
void ExpectSame(const Kernel& k, const reference::ReferenceKernel& ref, const std::string& where) {
  ASSERT_EQ(k.resources().size(), ref.resources().size()) << where;
  for (ResourceIndex r = 0; r < k.resources().size(); ++r) {
    EXPECT_EQ(k.owner(r), ref.owner(r)) << where << " resource " << r;
    EXPECT_EQ(k.resources()[r].applied, ref.resources()[r].applied) << where;
  }
  ASSERT_EQ(k.processes().size(), ref.processes().size()) << where;
  for (const reference::Process& p : ref.processes()) {
    const Process& q = k.process(p.id);
    const std::string at = where + " " + p.name;
    EXPECT_EQ(q.name, p.name) << at;
    EXPECT_EQ(q.behavior, p.behavior) << at;
    EXPECT_EQ(q.state, p.state) << at;
    EXPECT_EQ(q.status, p.status) << at;
    EXPECT_EQ(q.current_transition, p.current_transition) << at;
    EXPECT_EQ(q.bindings.ToMap(), p.bindings) << at;
    EXPECT_EQ(q.failed, p.failed) << at;
    EXPECT_EQ(k.Held(p.id), ref.Held(p.id)) << at;
    EXPECT_EQ(k.EvaluateStatus(p.id), ref.EvaluateStatus(p.id)) << at;
    if (p.status == ProcessStatus::kTerminated) continue;
    const auto a = k.Next(p.id), b = ref.Next(p.id);
    EXPECT_EQ(a.transition, b.transition) << at;
    ExpectSameCheck(a.check, b.check, at);
    EXPECT_EQ(k.DescribeWait(p.id), ref.DescribeWait(p.id)) << at;
  }
  for (std::size_t b = 0; b < k.behaviors().size(); ++b)
    EXPECT_EQ(k.LiveInstances(b), ref.LiveInstances(b)) << where;
  EXPECT_EQ(k.AllTerminated(), ref.AllTerminated()) << where;
  std::vector<ProcessId> live;
  for (const reference::Process& p : ref.processes())
    if (p.status != ProcessStatus::kTerminated) live.push_back(p.id);
  EXPECT_EQ(k.live(), live) << where;
}

std::vector<ProcessId> Live(const reference::ReferenceKernel& ref) {
  std::vector<ProcessId> out;
  for (const reference::Process& p : ref.processes())
    if (p.status != ProcessStatus::kTerminated) out.push_back(p.id);
  return out;
}

bool AnyActive(const reference::ReferenceKernel& ref) {
  for (const reference::Process& p : ref.processes())
    if (p.status == ProcessStatus::kActive) return true;
  return false;
}

// The status a caller keeps from the kernel's reports of changes (TakeStatusChanges): a process
// not reported keeps the status it had.
struct TrackedStatus {
  std::vector<ProcessStatus> status;
  std::size_t reported = 0, live_seen = 0;

  void Update(Kernel& k) {
    std::vector<ProcessId> changed;
    k.TakeStatusChanges(changed);
    status.resize(k.processes().size(), ProcessStatus::kTerminated);
    for (ProcessId p : changed) status[static_cast<std::size_t>(p)] = k.EvaluateStatus(p);
    reported += changed.size();
    live_seen += k.live().size();
  }
  void ExpectMatches(const reference::ReferenceKernel& ref, const std::string& where) const {
    for (const reference::Process& p : ref.processes()) {
      if (p.status == ProcessStatus::kTerminated) continue;
      EXPECT_EQ(status.at(static_cast<std::size_t>(p.id)), ref.EvaluateStatus(p.id))
          << where << " " << p.name << ": a status change was not reported";
    }
  }
};

TEST(KernelDifferential, SameAnswersAsTheFromScratchReference) {
  int begun = 0, completed = 0, failed = 0, matched = 0;
  std::size_t reported = 0, live_seen = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    Random rng(seed);
    int next_object = 0;
    World w = RandomWorld(rng, next_object);
    Kernel k(w.entries, w.initial);
    reference::ReferenceKernel ref(w.entries, w.initial);
    TrackedStatus tracked;
    const int n_jobs = static_cast<int>(std::count_if(
        w.behaviors.begin(), w.behaviors.end(), [](const auto& b) { return b->name()[0] == 'J'; }));
    for (int step = 0; step < 80 && !::testing::Test::HasFailure(); ++step) {
      const std::string where = fmt::format("seed {} step {}", seed, step);
      const int op = rng.UniformInt(0, 9);
      if (op == 0) {  // an arrival
        const Resource r = n_jobs > 0 && rng.Chance(0.4)
                               ? Job(fmt::format("J{}", rng.UniformInt(0, n_jobs - 1)))
                               : Cube(rng, next_object++);
        EXPECT_EQ(k.AddResource(r), ref.AddResource(r)) << where;
      } else if (op == 1) {
        EXPECT_EQ(k.SpawnProcesses(), ref.SpawnProcesses()) << where;
      } else {
        const auto live = Live(ref);
        if (live.empty()) {
          EXPECT_EQ(k.SpawnProcesses(), ref.SpawnProcesses()) << where;
          continue;
        }
        const ProcessId p =
            live[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(live.size()) - 1))];
        const reference::Process& rp = ref.process(p);
        if (op <= 4) {
          if (rp.current_transition) {
            EXPECT_EQ(k.CompleteTransition(p), ref.CompleteTransition(p)) << where;
            ++completed;
          } else if (ref.Next(p).check.can_run) {
            EXPECT_EQ(k.BeginTransition(p), ref.BeginTransition(p)) << where;
            ++begun;
          } else {
            // Withdraw the arm and gripper from whoever holds them, as a context switch does.
            for (ProcessId q : live) {
              k.WithdrawPreemptive(q);
              ref.WithdrawPreemptive(q);
            }
          }
        } else if (op == 5) {
          k.WithdrawPreemptive(p);
          ref.WithdrawPreemptive(p);
        } else if (op == 6 && rp.current_transition && rng.Chance(0.5)) {
          k.AbortTransition(p);
          ref.AbortTransition(p);
        } else if (op == 7 && rng.Chance(0.3)) {
          std::vector<ResourceIndex> not_again;
          for (ResourceIndex r : ref.Held(p))
            if (rng.Chance(0.7)) not_again.push_back(r);
          k.FailProcess(p, not_again);
          ref.FailProcess(p, not_again);
          ++failed;
        } else {
          ProcessStatus s = rng.Chance(0.5) ? ProcessStatus::kReady : ProcessStatus::kBlocked;
          if (rng.Chance(0.5) && (!AnyActive(ref) || rp.status == ProcessStatus::kActive))
            s = ProcessStatus::kActive;
          k.SetStatus(p, s);
          ref.SetStatus(p, s);
        }
      }
      ExpectSame(k, ref, where);
      tracked.Update(k);
      tracked.ExpectMatches(ref, where);
      for (ProcessId p : Live(ref)) matched += ref.Next(p).check.used_matching ? 1 : 0;
    }
    ASSERT_FALSE(::testing::Test::HasFailure()) << "seed " << seed;
    reported += tracked.reported;
    live_seen += tracked.live_seen;
  }
  // The reports are selective: most live processes are not reported at most steps.
  EXPECT_LT(reported * 2, live_seen) << reported << " reports for " << live_seen;
  // The scenarios exercised what they are meant to.
  EXPECT_GT(begun, 1000);
  EXPECT_GT(completed, 500);
  EXPECT_GT(failed, 50);
  EXPECT_GT(matched, 10);
}

// Many behaviors, one arrival at a time: only the behavior the arrival can start is created,
// exactly as a full scan would (the index by required feature value).
TEST(KernelDifferential, ArrivalsOfManyJobsMatchTheReference) {
  std::vector<std::unique_ptr<Behavior>> behaviors;
  std::vector<BehaviorEntry> entries;
  for (int j = 0; j < 300; ++j) {
    behaviors.push_back(std::make_unique<Behavior>(JobBehavior(fmt::format("J{}", j))));
    entries.push_back({behaviors.back().get(), j % 5, -1});
  }
  Kernel k(entries, {Robot("arm")});
  reference::ReferenceKernel ref(entries, {Robot("arm")});
  TrackedStatus tracked;
  Random rng(7);
  for (int step = 0; step < 300; ++step) {
    const Resource r = Job(fmt::format("J{}", rng.UniformInt(0, 299)));
    k.AddResource(r);
    ref.AddResource(r);
    ASSERT_EQ(k.SpawnProcesses(), ref.SpawnProcesses()) << step;
    const auto live = Live(ref);
    if (!live.empty() && rng.Chance(0.7)) {
      const ProcessId p = live.front();
      for (ProcessId q : live) {
        k.WithdrawPreemptive(q);
        ref.WithdrawPreemptive(q);
      }
      k.BeginTransition(p);
      ref.BeginTransition(p);
      EXPECT_TRUE(k.CompleteTransition(p));
      EXPECT_TRUE(ref.CompleteTransition(p));
    }
    ExpectSame(k, ref, fmt::format("step {}", step));
    tracked.Update(k);
    tracked.ExpectMatches(ref, fmt::format("step {}", step));
  }
}

}  // namespace
}  // namespace robosched
