// Equations (1) and (2) of Sec. 2.2 on hand-built cases: groups of identical conditions,
// preemptive vs non-preemptive resources held by others and overlapping groups decided by
// bipartite matching (PAPER-NOTES "Process status").

#include "robosched/scheduler/status.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "../support/resource_builders.hpp"

namespace robosched {
namespace {

using testing::Cond;
using testing::Object;
using testing::Robot;

constexpr ProcessId kSelf = 0;
constexpr ProcessId kOther = 1;

struct World {
  std::vector<Resource> resources;
  std::vector<ProcessId> owners;
  StatusWorkspace ws;
  std::map<std::string, ResourceIndex> bindings;

  ResourceIndex Add(Resource r, ProcessId owner = kNoProcess) {
    resources.push_back(std::move(r));
    owners.push_back(owner);
    return resources.size() - 1;
  }
  ConditionCheck Check(const std::vector<Condition>& conds) {
    return CheckConditions(conds, bindings, kSelf, ResourceView{resources, owners}, ws);
  }
};

// Every condition got a distinct resource that matches it.
void ExpectValidAssignment(const World& w, const std::vector<Condition>& conds,
                           const ConditionCheck& c) {
  ASSERT_EQ(c.assignment.size(), conds.size());
  std::set<ResourceIndex> used;
  for (std::size_t i = 0; i < conds.size(); ++i) {
    ASSERT_NE(c.assignment[i], kUnassigned) << "condition " << i;
    EXPECT_TRUE(Match(conds[i], w.resources[c.assignment[i]])) << "condition " << i;
    EXPECT_TRUE(used.insert(c.assignment[i]).second) << "resource used twice";
  }
}

TEST(Status, GroupOfTwoIdenticalConditionsNeedsTwoResources) {
  World w;
  w.Add(Object("c1", "cube", "red"));
  const std::vector<Condition> conds = {Cond("cube"), Cond("cube")};
  ConditionCheck one = w.Check(conds);
  EXPECT_FALSE(one.can_run);
  EXPECT_FALSE(one.ready);
  EXPECT_FALSE(one.used_matching);
  EXPECT_EQ(one.unmatched.size(), 1u);  // m_g = 2 > |V_g| = 1: exactly one member is left over
  w.Add(Object("c2", "cube", "blue"));
  ConditionCheck two = w.Check(conds);
  EXPECT_TRUE(two.can_run);
  EXPECT_TRUE(two.ready);
  EXPECT_FALSE(two.used_matching);
  EXPECT_TRUE(two.unmatched.empty());
  ExpectValidAssignment(w, conds, two);
}

TEST(Status, GroupCountsHeldAndFreeTogether) {
  World w;
  w.Add(Object("c1", "cube", "red"), kSelf);   // held: H_g
  w.Add(Object("c2", "cube", "red"));          // free: V_g
  w.Add(Object("c3", "cube", "red"), kOther);  // locked by another: neither
  const std::vector<Condition> two = {Cond("cube"), Cond("cube")};
  EXPECT_TRUE(w.Check(two).can_run);
  const std::vector<Condition> three = {Cond("cube"), Cond("cube"), Cond("cube")};
  const ConditionCheck c = w.Check(three);
  EXPECT_FALSE(c.can_run);
  EXPECT_FALSE(c.ready);  // a non-preemptive object held by another cannot be withdrawn
}

TEST(Status, PreemptiveResourceHeldByAnotherMakesReadyNotRunnable) {
  World w;
  w.Add(Robot("arm"), kOther);
  w.Add(Object("c1", "cube", "red"), kSelf);
  const std::vector<Condition> conds = {Cond("cube", "red", "part"), Cond("arm", "", "arm")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_FALSE(c.can_run);  // Eq. (1) fails: the arm is not held or free
  EXPECT_TRUE(c.ready);     // Eq. (2) holds: the arm can be withdrawn
  EXPECT_TRUE(c.unmatched.empty());
  ExpectValidAssignment(w, conds, c);
  EXPECT_EQ(c.assignment[1], 0u);
  // Once the other process lets go of the arm, the process can run.
  w.owners[0] = kNoProcess;
  EXPECT_TRUE(w.Check(conds).can_run);
}

TEST(Status, NonPreemptiveResourceHeldByAnotherBlocks) {
  World w;
  w.Add(Robot("arm"));
  w.Add(Object("c1", "cube", "red"), kOther);
  const std::vector<Condition> conds = {Cond("cube", "red"), Cond("arm")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_FALSE(c.can_run);
  EXPECT_FALSE(c.ready);
  ASSERT_EQ(c.unmatched.size(), 1u);
  EXPECT_EQ(c.unmatched[0], 0u);
  EXPECT_EQ(c.assignment[0], kUnassigned);
  EXPECT_EQ(c.assignment[1], 0u);
}

TEST(Status, PrefersHeldThenFreeResources) {
  World w;
  w.Add(Object("free", "cube", "red"));
  w.Add(Object("mine", "cube", "red"), kSelf);
  const std::vector<Condition> conds = {Cond("cube", "red")};
  const ConditionCheck c = w.Check(conds);
  ASSERT_TRUE(c.can_run);
  EXPECT_EQ(c.assignment[0], 1u);  // the held cube, not the lower-index free one
}

TEST(Status, BoundRefRestrictsToItsResource) {
  World w;
  const ResourceIndex a = w.Add(Object("a", "cube", "red"));
  const ResourceIndex b = w.Add(Object("b", "cube", "red"));
  w.bindings["part"] = b;
  const std::vector<Condition> conds = {Cond("cube", "red", "part")};
  ConditionCheck c = w.Check(conds);
  ASSERT_TRUE(c.can_run);
  EXPECT_EQ(c.assignment[0], b);
  // The bound cube is taken by another process: the free twin does not stand in for it.
  w.owners[b] = kOther;
  c = w.Check(conds);
  EXPECT_FALSE(c.ready);
  (void)a;
}

TEST(Status, OverlappingGroupsAreDecidedByMatching) {
  // "any cube" and "red cube", resources red first then blue. A greedy per-group assignment
  // gives the red cube to "any cube" and fails "red cube"; the right answer is any->blue.
  World w;
  const ResourceIndex red = w.Add(Object("red", "cube", "red"));
  const ResourceIndex blue = w.Add(Object("blue", "cube", "blue"));
  const std::vector<Condition> conds = {Cond("cube"), Cond("cube", "red")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_TRUE(c.can_run);
  EXPECT_TRUE(c.used_matching);
  ExpectValidAssignment(w, conds, c);
  EXPECT_EQ(c.assignment[0], blue);
  EXPECT_EQ(c.assignment[1], red);
}

TEST(Status, OverlappingGroupsWithTwoRedCubesAreSatisfiable) {
  World w;
  w.Add(Object("red1", "cube", "red"));
  w.Add(Object("red2", "cube", "red"));
  const std::vector<Condition> conds = {Cond("cube", "red"), Cond("cube")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_TRUE(c.can_run);
  EXPECT_TRUE(c.used_matching);
  ExpectValidAssignment(w, conds, c);
}

TEST(Status, OverlappingGroupsWithOneCubeAreNotSatisfiable) {
  // Per-group counting would say yes (|any| = 1 >= 1 and |red| = 1 >= 1) but both groups
  // want the same single cube.
  World w;
  w.Add(Object("red", "cube", "red"));
  const std::vector<Condition> conds = {Cond("cube"), Cond("cube", "red")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_FALSE(c.can_run);
  EXPECT_FALSE(c.ready);
  EXPECT_TRUE(c.used_matching);
  EXPECT_EQ(c.unmatched.size(), 1u);
}

TEST(Status, TwoRedConditionsWithOneRedAndOneBlueFailWithoutMatching) {
  World w;
  w.Add(Object("red", "cube", "red"));
  w.Add(Object("blue", "cube", "blue"));
  const std::vector<Condition> conds = {Cond("cube", "red"), Cond("cube", "red")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_FALSE(c.can_run);
  EXPECT_FALSE(c.ready);
  EXPECT_FALSE(c.used_matching);  // one group: counting is exact
}

TEST(Status, MatchingAlsoDecidesEquationTwo) {
  World w;
  w.Add(Robot("arm"), kOther);
  w.Add(Object("red", "cube", "red"));
  w.Add(Object("blue", "cube", "blue"));
  const std::vector<Condition> conds = {Cond("cube"), Cond("cube", "red"), Cond("arm")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_FALSE(c.can_run);
  EXPECT_TRUE(c.ready);
  EXPECT_TRUE(c.used_matching);
  ExpectValidAssignment(w, conds, c);
}

TEST(Status, DisjointTypesNeverUseMatching) {
  World w;
  w.Add(Robot("arm"));
  w.Add(Robot("gripper"));
  w.Add(Object("red", "cube", "red"));
  w.Add(Object("bin", "bin", "red"));
  const std::vector<Condition> conds = {Cond("cube", "red"), Cond("bin", "red"), Cond("arm"),
                                        Cond("gripper")};
  const ConditionCheck c = w.Check(conds);
  EXPECT_TRUE(c.can_run);
  EXPECT_FALSE(c.used_matching);
  ExpectValidAssignment(w, conds, c);
}

TEST(Status, WorkspaceReuseAcrossDifferentSizes) {
  // The same workspace serves checks of growing and shrinking worlds.
  StatusWorkspace ws;
  std::vector<Resource> res;
  std::vector<ProcessId> own;
  const std::map<std::string, ResourceIndex> none;
  const std::vector<Condition> conds = {Cond("cube"), Cond("cube", "red")};
  for (int n = 0; n < 6; ++n) {
    const ConditionCheck c = CheckConditions(conds, none, kSelf, ResourceView{res, own}, ws);
    // Satisfiable iff at least two cubes and at least one red; cubes alternate red, blue.
    EXPECT_EQ(c.can_run, n >= 2) << n;
    std::string id = "c";  // (built in two steps: GCC 12 warns falsely on "c" + to_string)
    id += std::to_string(n);
    res.push_back(Object(id, "cube", n % 2 == 0 ? "red" : "blue"));
    own.push_back(kNoProcess);
  }
  res.resize(1);
  own.resize(1);
  EXPECT_FALSE(CheckConditions(conds, none, kSelf, ResourceView{res, own}, ws).can_run);
}

// The trivial-structure fast path (see BoundResources) against the general path on random
// worlds: every answer is the same, and the fast path is taken where the structure allows.
TEST(Status, FastPathAgreesWithTheGeneralPath) {
  std::mt19937 rng(20261225);
  auto below = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const std::vector<std::string> types = {"cube", "bin", "arm"};
  const std::vector<std::string> colors = {"red", "blue"};
  const std::vector<std::string> refs = {"a", "b", "c"};
  StatusWorkspace fast, general;
  general.general_path_only = true;
  std::size_t trivial = 0, can_run = 0, ready_only = 0, neither = 0, distinct_rounds = 0;
  for (int round = 0; round < 6000; ++round) {
    std::vector<Resource> res;
    std::vector<ProcessId> own;
    const int nr = below(7);
    for (int r = 0; r < nr; ++r) {
      const std::string& type = types[static_cast<std::size_t>(below(3))];
      Resource x = type == "arm" ? Robot("arm") : Object("o", type, colors[below(2)]);
      x.id.assign(1, 'r');  // (in two steps: GCC 12 warns falsely on "r" + to_string or = "r")
      x.id += std::to_string(r);
      if (below(4) == 0) x.applied["done"] = 1;
      res.push_back(std::move(x));
      const int o = below(4);
      own.push_back(o == 0 ? kSelf : o == 1 ? kOther : kNoProcess);
    }
    std::vector<Condition> conds;
    std::vector<ResourceIndex> bound;
    const int nc = below(4);
    for (int c = 0; c < nc; ++c) {
      Condition cond =
          Cond(types[static_cast<std::size_t>(below(3))], below(2) == 0 ? "" : colors[below(2)],
               refs[static_cast<std::size_t>(c)]);
      if (below(3) == 0) cond.applied.push_back({"done", 0, 0});
      conds.push_back(std::move(cond));
      // Bound to a random resource (perhaps one another condition is bound to), or not.
      bound.push_back(nr > 0 && below(2) == 0 ? static_cast<ResourceIndex>(below(nr))
                                              : kUnassigned);
    }
    // Exact per-type pools on some rounds, a scan of everything on the others.
    std::vector<CandidatePool> by_type(types.size());
    for (ResourceIndex r = 0; r < res.size(); ++r) {
      for (std::size_t t = 0; t < types.size(); ++t) {
        if (res[r].type == types[t]) by_type[t].push_back(r);
      }
    }
    std::vector<ConditionPool> pools;
    if (below(2) == 0) {
      for (const Condition& c : conds) {
        const std::size_t t =
            static_cast<std::size_t>(std::find(types.begin(), types.end(), c.type) - types.begin());
        pools.push_back({&by_type[t], c.features.empty()});
      }
    }
    const ResourceView view{res, own};
    std::string at = "round ";
    at += std::to_string(round);
    const std::size_t fast_before = fast.fast_checks;
    const ConditionCheck a = CheckConditions(conds, bound, kSelf, view, fast, pools);
    const ConditionCheck b = CheckConditions(conds, bound, kSelf, view, general, pools);
    EXPECT_EQ(a.can_run, b.can_run) << at;
    EXPECT_EQ(a.ready, b.ready) << at;
    EXPECT_EQ(a.assignment, b.assignment) << at;
    EXPECT_EQ(a.unmatched, b.unmatched) << at;
    EXPECT_EQ(a.used_matching, b.used_matching) << at;
    EXPECT_EQ(general.fast_checks, 0u);
    // Pairwise different types make the structure trivial whatever the bindings.
    const bool distinct = DistinctTypes(conds);
    if (distinct) {
      EXPECT_EQ(fast.fast_checks, fast_before + 1) << at;
    }
    if (fast.fast_checks == fast_before) continue;
    ++trivial;
    (a.can_run ? can_run : a.ready ? ready_only : neither) += 1;
    // AssignConditions and ConditionsHold take their own one-pass fast paths here.
    std::size_t fast_checked = fast.fast_checks;
    const Verdict va = AssignConditions(conds, bound, kSelf, view, fast, pools);
    const Verdict vb = AssignConditions(conds, bound, kSelf, view, general, pools);
    EXPECT_EQ(fast.fast_checks, ++fast_checked) << at;
    EXPECT_EQ(va, vb) << at;
    EXPECT_EQ(fast.assign, general.assign) << at;
    for (const bool withdrawable : {false, true}) {
      EXPECT_EQ(ConditionsHold(conds, bound, kSelf, view, fast, pools, withdrawable),
                ConditionsHold(conds, bound, kSelf, view, general, pools, withdrawable))
          << at;
      EXPECT_EQ(fast.fast_checks, ++fast_checked) << at;
    }
    if (!distinct) continue;
    // Told that the types differ, the checks skip the structure test and answer the same; the
    // general-path workspace ignores the hint.
    ++distinct_rounds;
    EXPECT_EQ(AssignConditions(conds, bound, kSelf, view, general, pools, true), vb) << at;
    EXPECT_EQ(AssignConditions(conds, bound, kSelf, view, fast, pools, true), vb) << at;
    EXPECT_EQ(fast.assign, general.assign) << at;
    EXPECT_EQ(fast.fast_checks, ++fast_checked) << at;
    for (const bool withdrawable : {false, true}) {
      EXPECT_EQ(ConditionsHold(conds, bound, kSelf, view, fast, pools, withdrawable, true),
                ConditionsHold(conds, bound, kSelf, view, general, pools, withdrawable, true))
          << at;
      EXPECT_EQ(fast.fast_checks, ++fast_checked) << at;
    }
    EXPECT_EQ(general.fast_checks, 0u);
  }
  EXPECT_GT(distinct_rounds, 2000u);
  // The fast path was taken often, and decided every verdict.
  EXPECT_GT(trivial, 4000u);
  EXPECT_GT(can_run, 1000u);
  EXPECT_GT(ready_only, 20u);
  EXPECT_GT(neither, 1000u);
}

// DistinctTypes: no two conditions of one type, whatever their refs, features and counts.
TEST(Status, DistinctTypesComparesTypesOnly) {
  EXPECT_TRUE(DistinctTypes({}));
  EXPECT_TRUE(DistinctTypes(std::vector<Condition>{Cond("cube")}));
  EXPECT_TRUE(DistinctTypes(std::vector<Condition>{Cond("cube", "red", "a"), Cond("arm"),
                                                   Cond("bin", "red", "a"), Cond("cub")}));
  // The same type with different features or refs still shares candidates.
  EXPECT_FALSE(DistinctTypes(
      std::vector<Condition>{Cond("cube", "red", "a"), Cond("arm"), Cond("cube", "blue", "b")}));
  EXPECT_FALSE(DistinctTypes(std::vector<Condition>{Cond("arm"), Cond("arm")}));
  // Same length and first letter, different types.
  EXPECT_TRUE(DistinctTypes(std::vector<Condition>{Cond("cube"), Cond("cubs")}));
}

// The map overload reads each condition's binding as the bound-resources overload does.
TEST(Status, MapOfBindingsAgreesWithBoundResources) {
  World w;
  const ResourceIndex red = w.Add(Object("c1", "cube", "red"));
  const ResourceIndex blue = w.Add(Object("c2", "cube", "blue"), kOther);
  w.Add(Robot("arm"), kOther);
  const std::vector<Condition> conds = {Cond("cube", "", "part"), Cond("arm", "", "arm"),
                                        Cond("cube")};
  w.bindings["part"] = blue;
  const std::vector<ResourceIndex> bound = {blue, kUnassigned, kUnassigned};
  const ConditionCheck a = w.Check(conds);
  const ConditionCheck b =
      CheckConditions(conds, bound, kSelf, ResourceView{w.resources, w.owners}, w.ws);
  EXPECT_FALSE(a.ready);  // the bound cube is held by another process
  EXPECT_EQ(a.assignment, b.assignment);
  EXPECT_EQ(a.unmatched, b.unmatched);
  EXPECT_EQ(a.assignment, (std::vector<ResourceIndex>{kUnassigned, 2, red}));
}

}  // namespace
}  // namespace robosched
