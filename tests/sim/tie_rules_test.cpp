// Ties inside one instant: arrivals, robot completions, slice expiries and preemptions that
// happen at the same simulated time, for every policy, with several processes waiting.
// Zero switch cost (`jobs:` form); every expected schedule is worked out by hand in the
// comment above it (docs/paper-reading.md, "Phase order inside one instant").

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ProcessNamed;
using testing::RunScenario;
using testing::S;
using testing::ScenarioFromText;

RunResult RunJobs(const std::string& jobs, const std::string& extra) {
  return RunScenario(ScenarioFromText("jobs:\n" + jobs + extra), /*trace=*/true);
}

/// Who starts or resumes running when, in trace order.
std::vector<std::pair<std::string, double>> Starts(const RunResult& r) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& e : r.trace) {
    if (e.event == "transition_start" || e.event == "resume")
      out.emplace_back(e.process.substr(0, e.process.find('#')), e.time.seconds());
  }
  return out;
}

struct Expect {
  const char* job;
  double first_active, terminated, ready_total;
};

void CheckJobs(const RunResult& r, const std::vector<Expect>& expected) {
  testing::ForEachFinishedJob(r, expected, [](const ProcessMetrics& m, const Expect& e) {
    EXPECT_EQ(m.first_active, S(e.first_active)) << FormatSeconds(m.first_active);
    EXPECT_EQ(m.terminated, S(e.terminated)) << FormatSeconds(m.terminated);
    EXPECT_EQ(m.ready_total, S(e.ready_total)) << FormatSeconds(m.ready_total);
  });
}

using Starts_t = std::vector<std::pair<std::string, double>>;

// A (0, 4), B (1, 4), C (4, 1), q = 2. At 2 A's slice expires: queue [B, A]. At 4 B's slice
// expires as C arrives, with A already waiting.
const char* kIssueCase = R"(  - {id: A, arrival_s: 0, burst_s: 4}
  - {id: B, arrival_s: 1, burst_s: 4}
  - {id: C, arrival_s: 4, burst_s: 1}
)";

TEST(TieRules, RrArrivalAtExpiryAfterPreemptedWithOthersWaiting) {
  // Queue at 4: [A, B, C]: | A 0-2 | B 2-4 | A 4-6 | B 6-8 | C 8-9 |
  const RunResult r =
      RunJobs(kIssueCase, "scheduler: rr\nquantum_s: 2\nrr_arrival_order: after_preempted\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"A", 4}, {"B", 6}, {"C", 8}}));
  CheckJobs(r, {{"A", 0, 6, 2}, {"B", 2, 8, 3}, {"C", 8, 9, 4}});
  EXPECT_EQ(ProcessNamed(r, "B#1").preemptions, 1);
}

TEST(TieRules, RrArrivalAtExpiryBeforePreemptedWithOthersWaiting) {
  // Queue at 4: [A, C, B]: | A 0-2 | B 2-4 | A 4-6 | C 6-7 | B 7-9 |
  const RunResult r =
      RunJobs(kIssueCase, "scheduler: rr\nquantum_s: 2\nrr_arrival_order: before_preempted\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"A", 4}, {"C", 6}, {"B", 7}}));
  CheckJobs(r, {{"A", 0, 6, 2}, {"B", 2, 9, 4}, {"C", 6, 7, 2}});
}

// Two newcomers at the expiry instant keep their creation order on either side of B.
const char* kTwoNewcomers = R"(  - {id: A, arrival_s: 0, burst_s: 4}
  - {id: B, arrival_s: 1, burst_s: 4}
  - {id: C, arrival_s: 4, burst_s: 1}
  - {id: D, arrival_s: 4, burst_s: 1}
)";

TEST(TieRules, RrTwoArrivalsAtExpiryAfterPreempted) {
  // Queue at 4: [A, B, C, D]: | A 0-2 | B 2-4 | A 4-6 | B 6-8 | C 8-9 | D 9-10 |
  const RunResult r =
      RunJobs(kTwoNewcomers, "scheduler: rr\nquantum_s: 2\nrr_arrival_order: after_preempted\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"A", 4}, {"B", 6}, {"C", 8}, {"D", 9}}));
  CheckJobs(r, {{"A", 0, 6, 2}, {"B", 2, 8, 3}, {"C", 8, 9, 4}, {"D", 9, 10, 5}});
}

TEST(TieRules, RrTwoArrivalsAtExpiryBeforePreempted) {
  // Queue at 4: [A, C, D, B]: | A 0-2 | B 2-4 | A 4-6 | C 6-7 | D 7-8 | B 8-10 |
  const RunResult r =
      RunJobs(kTwoNewcomers, "scheduler: rr\nquantum_s: 2\nrr_arrival_order: before_preempted\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"A", 4}, {"C", 6}, {"D", 7}, {"B", 8}}));
  CheckJobs(r, {{"A", 0, 6, 2}, {"B", 2, 10, 5}, {"C", 6, 7, 2}, {"D", 7, 8, 3}});
}

TEST(TieRules, RrCompletionAtExpiryIsNotAPreemption) {
  // A (0, 2), B (0, 3), C (0, 1), q = 2, for either arrival order. A completes at 2, the instant
  // its slice would expire: the completion comes first, the expiry is void, A is not re-queued.
  // Then | B 2-4 | C 4-5 | B 5-6 |.
  for (const char* order : {"before_preempted", "after_preempted"}) {
    SCOPED_TRACE(order);
    const RunResult r =
        RunJobs("  - {id: A, burst_s: 2}\n  - {id: B, burst_s: 3}\n  - {id: C, burst_s: 1}\n",
                std::string("scheduler: rr\nquantum_s: 2\nrr_arrival_order: ") + order + "\n");
    EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"C", 4}, {"B", 5}}));
    CheckJobs(r, {{"A", 0, 2, 0}, {"B", 2, 6, 3}, {"C", 4, 5, 4}});
    EXPECT_EQ(ProcessNamed(r, "A#1").preemptions, 0);
    EXPECT_EQ(ProcessNamed(r, "B#1").preemptions, 1);
  }
}

TEST(TieRules, RrArrivalAtCompletionQueuesBehindTheWaiting) {
  // A (0, 3), B (1, 2), C (4, 1), q = 2. At 2: [B, A]. At 4 B completes (its slice would
  // expire too) as C arrives while A waits: | A 0-2 | B 2-4 | A 4-5 | C 5-6 |.
  for (const char* order : {"before_preempted", "after_preempted"}) {
    SCOPED_TRACE(order);
    const RunResult r = RunJobs(
        "  - {id: A, arrival_s: 0, burst_s: 3}\n  - {id: B, arrival_s: 1, burst_s: 2}\n"
        "  - {id: C, arrival_s: 4, burst_s: 1}\n",
        std::string("scheduler: rr\nquantum_s: 2\nrr_arrival_order: ") + order + "\n");
    EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"A", 4}, {"C", 5}}));
    CheckJobs(r, {{"A", 0, 5, 2}, {"B", 2, 4, 1}, {"C", 5, 6, 1}});
  }
}

TEST(TieRules, FcfsArrivalAtCompletion) {
  // A (0, 2), B (1, 3), C (2, 1): C arrives the instant A completes, B has waited since 1:
  // | A 0-2 | B 2-5 | C 5-6 |.
  const RunResult r = RunJobs(
      "  - {id: A, arrival_s: 0, burst_s: 2}\n  - {id: B, arrival_s: 1, burst_s: 3}\n"
      "  - {id: C, arrival_s: 2, burst_s: 1}\n",
      "scheduler: fcfs\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 2}, {"C", 5}}));
  CheckJobs(r, {{"A", 0, 2, 0}, {"B", 2, 5, 1}, {"C", 5, 6, 3}});
}

TEST(TieRules, SjfEqualLengthsAtCompletionGoByQueueOrder) {
  // A (0, 2), B (1, 3), C (2, 3), D (2, 1): at 2 A completes as C and D arrive. D is shortest;
  // B and C tie on length and B entered the queue first: | A 0-2 | D 2-3 | B 3-6 | C 6-9 |.
  const RunResult r = RunJobs(
      "  - {id: A, arrival_s: 0, burst_s: 2}\n  - {id: B, arrival_s: 1, burst_s: 3}\n"
      "  - {id: C, arrival_s: 2, burst_s: 3}\n  - {id: D, arrival_s: 2, burst_s: 1}\n",
      "scheduler: sjf\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"D", 2}, {"B", 3}, {"C", 6}}));
  CheckJobs(r, {{"A", 0, 2, 0}, {"B", 3, 6, 2}, {"C", 6, 9, 4}, {"D", 2, 3, 0}});
}

TEST(TieRules, SrtfPreemptedProcessKeepsItsPlaceAgainstALaterEqual) {
  // A (0, 4), B (1, 2), C (3, 2), D (3, 3). At 1 B preempts A (2 < 3). At 3 B completes as C
  // and D arrive: C (2) runs; A and D tie at 3 remaining and A re-entered the queue at 1:
  // | A 0-1 | B 1-3 | C 3-5 | A 5-8 | D 8-11 |.
  const RunResult r = RunJobs(
      "  - {id: A, arrival_s: 0, burst_s: 4}\n  - {id: B, arrival_s: 1, burst_s: 2}\n"
      "  - {id: C, arrival_s: 3, burst_s: 2}\n  - {id: D, arrival_s: 3, burst_s: 3}\n",
      "scheduler: srtf\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 1}, {"C", 3}, {"A", 5}, {"D", 8}}));
  CheckJobs(r, {{"A", 0, 8, 4}, {"B", 1, 3, 0}, {"C", 3, 5, 0}, {"D", 8, 11, 5}});
  EXPECT_EQ(ProcessNamed(r, "A#1").preemptions, 1);
}

const char* kPriorityTies = R"(  - {id: A, arrival_s: 0, burst_s: 3, priority: 2}
  - {id: D, arrival_s: 0, burst_s: 2, priority: 2}
  - {id: B, arrival_s: 1, burst_s: 1, priority: 1}
  - {id: E, arrival_s: 2, burst_s: 1, priority: 2}
)";

TEST(TieRules, PsPreemptedProcessQueuesBehindEqualPriorityWaiting) {
  // A and D (priority 2) at 0: A first (earlier queue stamp). At 1 B (priority 1) preempts A,
  // which re-enters the queue behind D. At 2 B completes as E (priority 2) arrives, behind A:
  // | A 0-1 | B 1-2 | D 2-4 | A 4-6 | E 6-7 |.
  const RunResult r = RunJobs(kPriorityTies, "scheduler: ps\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 1}, {"D", 2}, {"A", 4}, {"E", 6}}));
  CheckJobs(r, {{"A", 0, 6, 3}, {"B", 1, 2, 0}, {"D", 2, 4, 2}, {"E", 6, 7, 4}});
  EXPECT_EQ(ProcessNamed(r, "A#1").preemptions, 1);
}

TEST(TieRules, PsNonPreemptiveArrivalAtCompletion) {
  // Same jobs, PS-NP: A runs to 3; at 3 B (priority 1) goes first, then D and E by queue order:
  // | A 0-3 | B 3-4 | D 4-6 | E 6-7 |.
  const RunResult r = RunJobs(kPriorityTies, "scheduler: ps-np\n");
  EXPECT_EQ(Starts(r), (Starts_t{{"A", 0}, {"B", 3}, {"D", 4}, {"E", 6}}));
  CheckJobs(r, {{"A", 0, 3, 0}, {"B", 3, 4, 2}, {"D", 4, 6, 4}, {"E", 6, 7, 4}});
}

}  // namespace
}  // namespace robosched
