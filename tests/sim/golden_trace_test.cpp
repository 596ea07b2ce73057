// Golden traces: the example scenarios under experiments/scenarios/examples/ must produce the
// stored TraceToCsv output byte for byte.
//
// To regenerate after an intended change of the simulator, run
//   ROBOSCHED_UPDATE_GOLDEN=1 ctest -R GoldenTrace      (or the golden_trace_test binary)
// which rewrites tests/golden/<name>.csv; review the diff by hand before committing it.
//
// Reviewed by hand:
//  * 01_two_jobs_rr: | A 0-2 | B 2-4 | A 4-6 | B 6-7 | A 7-8 | with zero-cost switches.
//  * 02_pick_place_preempt: pick_blue arrives at 90 s while pick_red carries its cube
//    (transition 2, 20.014 s in); the cube goes to deploy[0] (move + 2 s release), pick_blue
//    runs to the end, pick_red regrasps (move + 2 s grasp), restores the saved pose (the same
//    distance as the deploy move, without the release) and resumes transition 2 at 20.014 s.

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::SourceDir;

class GoldenTrace : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenTrace, MatchesByteForByte) {
  const std::string name = GetParam();
  const auto scenario_path = SourceDir() / "experiments/scenarios/examples" / (name + ".yaml");
  const auto golden_path = SourceDir() / "tests/golden" / (name + ".csv");
  const Scenario sc = LoadScenario(scenario_path.string());
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions opt;
  opt.record_trace = true;
  opt.check_invariants = true;
  const RunResult r = Simulate(sc, *policy, opt);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const std::string csv = TraceToCsv(r.trace);
  const char* update = std::getenv("ROBOSCHED_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(golden_path, std::ios::binary) << csv;
    GTEST_SKIP() << "rewrote " << golden_path.string();
  }
  ASSERT_TRUE(std::filesystem::exists(golden_path))
      << golden_path.string() << " is missing; run with ROBOSCHED_UPDATE_GOLDEN=1 to create it";
  EXPECT_EQ(csv, testing::ReadText(golden_path))
      << "trace of " << name << " differs from " << golden_path.string();
}

INSTANTIATE_TEST_SUITE_P(Examples, GoldenTrace,
                         ::testing::Values("01_two_jobs_rr", "02_pick_place_preempt"),
                         [](const auto& info) { return std::string(info.param); });

// Independent of the stored file: the hand-computed schedule of the first example.
TEST(GoldenTraceExample, TwoJobsRrScheduleByHand) {
  const Scenario sc =
      LoadScenario((SourceDir() / "experiments/scenarios/examples/01_two_jobs_rr.yaml").string());
  const RunResult r = testing::RunScenario(sc, true);
  std::vector<std::pair<std::string, double>> starts;  // who starts/resumes running when
  for (const auto& e : r.trace) {
    if (e.event == "transition_start" || e.event == "resume")
      starts.emplace_back(e.process, e.time.seconds());
  }
  const std::vector<std::pair<std::string, double>> expected = {
      {"A#1", 0}, {"B#1", 2}, {"A#1", 4}, {"B#1", 6}, {"A#1", 7}};
  EXPECT_EQ(starts, expected);
  const ProcessMetrics& a = testing::ProcessNamed(r, "A#1");
  const ProcessMetrics& b = testing::ProcessNamed(r, "B#1");
  EXPECT_EQ(a.ready_total, testing::S(3));
  EXPECT_EQ(a.flow(), testing::S(8));
  EXPECT_EQ(b.ready_total, testing::S(3));
  EXPECT_EQ(b.flow(), testing::S(6));
  EXPECT_EQ(b.wait(), testing::S(1));
}

}  // namespace
}  // namespace robosched
