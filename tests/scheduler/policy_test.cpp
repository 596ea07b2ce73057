// Scheduling policies behind SchedulingPolicy::Select, with the documented tie rule:
// key, then the active process, then the earlier queue stamp, then the lower id.

#include "robosched/scheduler/policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace robosched {
namespace {

Candidate C(ProcessId id, int priority, std::int64_t remaining, std::uint64_t stamp) {
  return Candidate{id, priority, remaining, stamp};
}

ProcessId Pick(const SchedulingPolicy& p, const std::vector<Candidate>& c,
               ProcessId active = kNoProcess, bool expired = false) {
  return p.Select(SchedulingInput{c, active, expired});
}

TEST(Policy, NamesFlagsAndQuantum) {
  EXPECT_EQ(MakePolicy("ps")->name(), "PS");
  EXPECT_EQ(MakePolicy("ps-np")->name(), "PS-NP");
  EXPECT_EQ(MakePolicy("sjf")->name(), "SJF");
  EXPECT_EQ(MakePolicy("srtf")->name(), "SRTF");
  EXPECT_EQ(MakePolicy("fcfs")->name(), "FCFS");
  EXPECT_EQ(MakePolicy("rr", 20)->name(), "RR(20)");
  EXPECT_TRUE(MakePolicy("ps")->preemptive());
  EXPECT_FALSE(MakePolicy("ps-np")->preemptive());
  EXPECT_FALSE(MakePolicy("sjf")->preemptive());
  EXPECT_TRUE(MakePolicy("srtf")->preemptive());
  EXPECT_FALSE(MakePolicy("fcfs")->preemptive());
  EXPECT_TRUE(MakePolicy("rr", 1)->preemptive());
  EXPECT_EQ(MakePolicy("rr", 2.5)->quantum_ns(), std::optional<std::int64_t>(2'500'000'000));
  EXPECT_EQ(MakePolicy("ps")->quantum_ns(), std::nullopt);
  for (const char* n : kPolicyNames) EXPECT_NO_THROW((void)MakePolicy(n, 1.0)) << n;
}

TEST(Policy, BadNamesAndQuantaAreRefused) {
  EXPECT_THROW((void)MakePolicy("lottery"), std::invalid_argument);
  EXPECT_THROW((void)MakePolicy("PS"), std::invalid_argument);  // names are lower case
  EXPECT_THROW((void)MakePolicy("rr"), std::invalid_argument);  // no quantum
  EXPECT_THROW((void)MakePolicy("rr", 0.0), std::invalid_argument);
  EXPECT_THROW((void)MakePolicy("rr", -1.0), std::invalid_argument);
  EXPECT_THROW((void)MakePolicy("rr", std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)MakePolicy("rr", std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

TEST(Policy, NothingRunnableSelectsNoProcess) {
  for (const char* n : kPolicyNames) EXPECT_EQ(Pick(*MakePolicy(n, 1.0), {}), kNoProcess) << n;
}

TEST(Policy, PriorityPicksLowestNumberAndPreempts) {
  const auto ps = MakePolicy("ps");
  EXPECT_EQ(Pick(*ps, {C(0, 3, 10, 0), C(1, 1, 50, 1), C(2, 2, 5, 2)}), 1);
  // The active process (priority 3) is preempted by a more important one.
  EXPECT_EQ(Pick(*ps, {C(0, 3, 10, 0), C(1, 1, 50, 1)}, 0), 1);
  // Equal priority: the active one keeps the robot (a tie never causes a switch) ...
  EXPECT_EQ(Pick(*ps, {C(0, 2, 10, 5), C(1, 2, 10, 1)}, 0), 0);
  // ... otherwise the earlier queue stamp, then the lower id.
  EXPECT_EQ(Pick(*ps, {C(0, 2, 10, 5), C(1, 2, 10, 1)}), 1);
  EXPECT_EQ(Pick(*ps, {C(3, 2, 10, 1), C(1, 2, 10, 1)}), 1);
}

TEST(Policy, NonPreemptivePriorityKeepsTheActiveProcess) {
  const auto np = MakePolicy("ps-np");
  EXPECT_EQ(Pick(*np, {C(0, 3, 10, 0), C(1, 1, 50, 1)}, 0), 0);
  // When the active process cannot continue (not in the list), the best one is chosen.
  EXPECT_EQ(Pick(*np, {C(1, 1, 50, 1), C(2, 0, 50, 2)}, 0), 2);
  EXPECT_EQ(Pick(*np, {C(1, 1, 50, 1), C(2, 0, 50, 2)}), 2);
}

TEST(Policy, ShortestJobFirstAndShortestRemainingTime) {
  const auto sjf = MakePolicy("sjf");
  const auto srtf = MakePolicy("srtf");
  const std::vector<Candidate> c = {C(0, 0, 70, 0), C(1, 0, 40, 1), C(2, 0, 90, 2)};
  EXPECT_EQ(Pick(*sjf, c), 1);
  EXPECT_EQ(Pick(*srtf, c), 1);
  // Process 0 is active with 70 left; 1 has 40: SJF keeps 0, SRTF preempts.
  EXPECT_EQ(Pick(*sjf, c, 0), 0);
  EXPECT_EQ(Pick(*srtf, c, 0), 1);
  // Equal remaining time does not preempt.
  EXPECT_EQ(Pick(*srtf, {C(0, 0, 40, 3), C(1, 0, 40, 1)}, 0), 0);
  // Priorities are ignored.
  EXPECT_EQ(Pick(*sjf, {C(0, -5, 70, 0), C(1, 9, 40, 1)}), 1);
}

TEST(Policy, FcfsPicksTheEarliestStampAndNeverPreempts) {
  const auto f = MakePolicy("fcfs");
  EXPECT_EQ(Pick(*f, {C(0, 0, 1, 7), C(1, 0, 99, 3), C(2, -1, 1, 5)}), 1);
  EXPECT_EQ(Pick(*f, {C(0, 0, 1, 7), C(1, 0, 99, 3)}, 0), 0);
}

TEST(Policy, RoundRobinRotatesOnlyWhenTheSliceExpires) {
  const auto rr = MakePolicy("rr", 4);
  const std::vector<Candidate> c = {C(0, 0, 10, 9), C(1, 0, 10, 4), C(2, 0, 10, 6)};
  EXPECT_EQ(Pick(*rr, c, 0, false), 0);  // slice still running
  EXPECT_EQ(Pick(*rr, c, 0, true), 1);   // head of the FIFO (the caller re-stamped 0)
  EXPECT_EQ(Pick(*rr, c), 1);
  // Alone in the queue after an expiry: it continues.
  EXPECT_EQ(Pick(*rr, {C(0, 0, 10, 9)}, 0, true), 0);
  // Priorities and lengths do not matter.
  EXPECT_EQ(Pick(*rr, {C(0, -9, 1, 2), C(1, 9, 99, 1)}), 1);
}

}  // namespace
}  // namespace robosched
