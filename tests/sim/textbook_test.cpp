// Textbook CPU-scheduling examples with zero switch cost (scenario `jobs:` form). Every
// expected number below was worked out by hand from a Gantt chart written in the comment.
// waiting = ready_total, turnaround = flow(), response = wait().

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::ProcessNamed;
using testing::RunScenario;
using testing::S;
using testing::ScenarioFromText;

struct Expect {
  const char* job;
  double waiting, turnaround, response;
};

void CheckJobs(const RunResult& r, const std::vector<Expect>& expected) {
  testing::ForEachFinishedJob(r, expected, [](const ProcessMetrics& m, const Expect& e) {
    EXPECT_EQ(m.ready_total, S(e.waiting)) << FormatSeconds(m.ready_total);
    EXPECT_EQ(m.flow(), S(e.turnaround)) << FormatSeconds(m.flow());
    EXPECT_EQ(m.wait(), S(e.response)) << FormatSeconds(m.wait());
    EXPECT_EQ(m.blocked_total, SimTime::Zero());
  });
  EXPECT_EQ(r.switch_motion, SimTime::Zero());  // zero switch cost
}

RunResult RunJobs(const std::string& jobs, const std::string& sched, double quantum = 0.0) {
  std::string text = "jobs:\n" + jobs + "scheduler: " + sched + "\n";
  if (quantum > 0) text += "quantum_s: " + std::to_string(quantum) + "\n";
  return RunScenario(ScenarioFromText(text));
}

const char* kSilberschatz = R"(  - {id: P1, burst_s: 24}
  - {id: P2, burst_s: 3}
  - {id: P3, burst_s: 3}
)";

TEST(Textbook, FcfsSilberschatz) {
  // | P1 0-24 | P2 24-27 | P3 27-30 |
  const RunResult r = RunJobs(kSilberschatz, "fcfs");
  CheckJobs(r, {{"P1", 0, 24, 0}, {"P2", 24, 27, 24}, {"P3", 27, 30, 27}});
  EXPECT_DOUBLE_EQ(r.mean_ready_total_s(), 17.0);
  EXPECT_EQ(r.context_switches(), 2);
  EXPECT_EQ(r.total, S(30));
}

TEST(Textbook, SjfSilberschatz) {
  // | P2 0-3 | P3 3-6 | P1 6-30 |  (P2/P3 tie broken by the earlier queue stamp)
  CheckJobs(RunJobs(kSilberschatz, "sjf"), {{"P1", 6, 30, 6}, {"P2", 0, 3, 0}, {"P3", 3, 6, 3}});
}

TEST(Textbook, SjfFourJobs) {
  // P1 6, P2 8, P3 7, P4 3 at t = 0: | P4 0-3 | P1 3-9 | P3 9-16 | P2 16-24 |, mean wait 7.
  const RunResult r = RunJobs(
      "  - {id: P1, burst_s: 6}\n  - {id: P2, burst_s: 8}\n  - {id: P3, burst_s: 7}\n"
      "  - {id: P4, burst_s: 3}\n",
      "sjf");
  CheckJobs(r, {{"P1", 3, 9, 3}, {"P2", 16, 24, 16}, {"P3", 9, 16, 9}, {"P4", 0, 3, 0}});
  EXPECT_DOUBLE_EQ(r.mean_ready_total_s(), 7.0);
}

TEST(Textbook, RoundRobinQuantum4Silberschatz) {
  // | P1 0-4 | P2 4-7 | P3 7-10 | P1 10-14-...-30 | (P1 alone: fresh slices, no switches)
  const RunResult r = RunJobs(kSilberschatz, "rr", 4);
  CheckJobs(r, {{"P1", 6, 30, 0}, {"P2", 4, 7, 4}, {"P3", 7, 10, 7}});
  EXPECT_NEAR(r.mean_ready_total_s(), 17.0 / 3.0, 1e-12);
  EXPECT_EQ(r.context_switches(), 3);
  EXPECT_EQ(ProcessNamed(r, "P1#1").preemptions, 1);
}

// P1 0/8, P2 1/4, P3 2/9, P4 3/5 (arrival/burst).
const char* kArrivals =
    "  - {id: P1, arrival_s: 0, burst_s: 8}\n  - {id: P2, arrival_s: 1, burst_s: 4}\n"
    "  - {id: P3, arrival_s: 2, burst_s: 9}\n  - {id: P4, arrival_s: 3, burst_s: 5}\n";

TEST(Textbook, SrtfWithArrivals) {
  // P1 0/8, P2 1/4, P3 2/9, P4 3/5:
  // | P1 0-1 | P2 1-5 | P4 5-10 | P1 10-17 | P3 17-26 |; waits 9, 0, 15, 2 -> mean 6.5.
  const RunResult r = RunJobs(kArrivals, "srtf");
  CheckJobs(r, {{"P1", 9, 17, 0}, {"P2", 0, 4, 0}, {"P3", 15, 24, 15}, {"P4", 2, 7, 2}});
  EXPECT_DOUBLE_EQ(r.mean_ready_total_s(), 6.5);
  EXPECT_EQ(r.context_switches(), 4);
  EXPECT_EQ(ProcessNamed(r, "P1#1").preemptions, 1);
  EXPECT_EQ(r.total, S(26));
}

TEST(Textbook, SjfWithArrivalsIsNotPreemptive) {
  // Same jobs under SJF: | P1 0-8 | P2 8-12 | P4 12-17 | P3 17-26 |.
  const RunResult r = RunJobs(kArrivals, "sjf");
  CheckJobs(r, {{"P1", 0, 8, 0}, {"P2", 7, 11, 7}, {"P3", 15, 24, 15}, {"P4", 9, 14, 9}});
  EXPECT_DOUBLE_EQ(r.mean_ready_total_s(), 7.75);
}

const char* kPriorityAllAtZero = R"(  - {id: P1, burst_s: 10, priority: 3}
  - {id: P2, burst_s: 1, priority: 1}
  - {id: P3, burst_s: 2, priority: 4}
  - {id: P4, burst_s: 1, priority: 5}
  - {id: P5, burst_s: 5, priority: 2}
)";

TEST(Textbook, NonPreemptivePrioritySilberschatz) {
  // | P2 0-1 | P5 1-6 | P1 6-16 | P3 16-18 | P4 18-19 |, mean wait 8.2.
  for (const char* sched : {"ps-np", "ps"}) {
    SCOPED_TRACE(sched);
    const RunResult r = RunJobs(kPriorityAllAtZero, sched);
    CheckJobs(r, {{"P1", 6, 16, 6},
                  {"P2", 0, 1, 0},
                  {"P3", 16, 18, 16},
                  {"P4", 18, 19, 18},
                  {"P5", 1, 6, 1}});
    EXPECT_DOUBLE_EQ(r.mean_ready_total_s(), 8.2);
  }
}

const char* kPriorityArrivals = R"(  - {id: P1, arrival_s: 0, burst_s: 7, priority: 3}
  - {id: P2, arrival_s: 2, burst_s: 4, priority: 1}
  - {id: P3, arrival_s: 3, burst_s: 2, priority: 2}
  - {id: P4, arrival_s: 5, burst_s: 1, priority: 0}
)";

TEST(Textbook, PreemptivePriorityWithArrivals) {
  // | P1 0-2 | P2 2-5 | P4 5-6 | P2 6-7 | P3 7-9 | P1 9-14 |
  const RunResult r = RunJobs(kPriorityArrivals, "ps");
  CheckJobs(r, {{"P1", 7, 14, 0}, {"P2", 1, 5, 0}, {"P3", 4, 6, 4}, {"P4", 0, 1, 0}});
  EXPECT_EQ(r.context_switches(), 5);
  EXPECT_EQ(ProcessNamed(r, "P1#1").preemptions, 1);
  EXPECT_EQ(ProcessNamed(r, "P2#1").preemptions, 1);
}

TEST(Textbook, NonPreemptivePriorityWithArrivals) {
  // | P1 0-7 | P4 7-8 | P2 8-12 | P3 12-14 |
  const RunResult r = RunJobs(kPriorityArrivals, "ps-np");
  CheckJobs(r, {{"P1", 0, 7, 0}, {"P2", 6, 10, 6}, {"P3", 9, 11, 9}, {"P4", 2, 3, 2}});
  EXPECT_EQ(r.context_switches(), 3);
}

TEST(Textbook, FcfsWithArrivalsAndIdleGap) {
  // A 0/2, B 5/1 (idle 2-5), C 5.5/2: | A 0-2 | idle | B 5-6 | C 6-8 |.
  const RunResult r = RunJobs(
      "  - {id: A, arrival_s: 0, burst_s: 2}\n  - {id: B, arrival_s: 5, burst_s: 1}\n"
      "  - {id: C, arrival_s: 5.5, burst_s: 2}\n",
      "fcfs");
  CheckJobs(r, {{"A", 0, 2, 0}, {"B", 0, 1, 0}, {"C", 0.5, 2.5, 0.5}});
  EXPECT_EQ(r.total, S(8));
}

// A 0/5 and B 2/2 with q = 2: B arrives exactly when A's first slice expires.
const char* kCoincide = R"(jobs:
  - {id: A, arrival_s: 0, burst_s: 5}
  - {id: B, arrival_s: 2, burst_s: 2}
scheduler: rr
quantum_s: 2
)";

TEST(Textbook, RrArrivalBeforePreempted) {
  // The newcomer queues ahead of A: | A 0-2 | B 2-4 | A 4-7 |.
  const RunResult r = RunScenario(
      ScenarioFromText(std::string(kCoincide) + "rr_arrival_order: before_preempted\n"));
  CheckJobs(r, {{"A", 2, 7, 0}, {"B", 0, 2, 0}});
  EXPECT_EQ(r.context_switches(), 2);
}

TEST(Textbook, RrArrivalAfterPreempted) {
  // A queues ahead of the newcomer and keeps the robot: | A 0-4 | B 4-6 | A 6-7 |.
  const RunResult r =
      RunScenario(ScenarioFromText(std::string(kCoincide) + "rr_arrival_order: after_preempted\n"));
  CheckJobs(r, {{"A", 2, 7, 0}, {"B", 2, 4, 2}});
  EXPECT_EQ(r.context_switches(), 2);
  EXPECT_EQ(ProcessNamed(r, "B#1").first_active, S(4));
}

TEST(Textbook, RrDefaultArrivalOrderIsBeforePreempted) {
  const RunResult r = RunScenario(ScenarioFromText(kCoincide));
  EXPECT_EQ(ProcessNamed(r, "B#1").first_active, S(2));
}

TEST(Textbook, RoundRobinWithArrivals) {
  // q = 3; A 0/5, B 1/4, C 2/2: queue at 3 is [B, C, A]:
  // | A 0-3 | B 3-6 | C 6-8 | A 8-10 | B 10-11 |
  const RunResult r = RunJobs(
      "  - {id: A, arrival_s: 0, burst_s: 5}\n  - {id: B, arrival_s: 1, burst_s: 4}\n"
      "  - {id: C, arrival_s: 2, burst_s: 2}\n",
      "rr", 3);
  CheckJobs(r, {{"A", 5, 10, 0}, {"B", 6, 10, 2}, {"C", 4, 6, 4}});
  EXPECT_EQ(r.context_switches(), 4);
}

}  // namespace
}  // namespace robosched
