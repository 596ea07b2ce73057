// Scenario files against the clock and the model: times, speeds, sizes and counts out of range,
// duplicate keys, long lines and values, and SimTime's own guard. The command line refuses the
// same files with exit code 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/sim_time.hpp"
#include "robosched/sweep/sweep.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ScenarioFromText;
using testing::TempDir;

InputError ScenarioError(const std::string& text) {
  try {
    ScenarioFromText(text);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", 0, "", "");
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

const std::string kJobs = "jobs:\n  - {id: A, burst_s: 4}\n  - {id: B, arrival_s: 1, burst_s: 4}\n";

TEST(ScenarioLimits, HugeBurstRefusedNotRunForZeroSeconds) {
  const auto e = ScenarioError("jobs:\n  - {id: A, burst_s: 1e308}\n  - {id: B, burst_s: 4}\n");
  EXPECT_EQ(e.field(), "jobs[0].burst_s");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(Contains(e.what(), "got 1e+308")) << e.what();
}

TEST(ScenarioLimits, EveryTimeFieldChecked) {
  struct Case {
    std::string text, field;
  };
  const std::string robot = "robot: {grasp_s: 1e300}\n";
  const std::vector<Case> cases = {
      {"jobs:\n  - {id: A, arrival_s: 1e300, burst_s: 1}\n", "jobs[0].arrival_s"},
      {kJobs + "scheduler: rr\nquantum_s: 1e308\n", "quantum_s"},
      {kJobs + "max_time_s: 1e20\n", "max_time_s"},
      {kJobs + "robot: {grasp_s: 1e300}\n", "robot.grasp_s"},
      {kJobs + "robot: {release_s: 4e9}\n", "robot.release_s"},
      {kJobs + "objects:\n  - {id: o, type: cube, pose: {position: [0, 0, 0]}, arrival_s: 1e15}\n",
       "objects[0].arrival_s"},
  };
  for (const auto& c : cases) {
    const auto e = ScenarioError(c.text);
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_TRUE(Contains(e.what(), "at most 3155760000 s (100 years")) << e.what();
  }
  // A slice shorter than a microsecond (1e-12 would round to 0 ns and never expire).
  const auto q = ScenarioError(kJobs + "scheduler: rr\nquantum_s: 1e-12\n");
  EXPECT_EQ(q.field(), "quantum_s");
  EXPECT_TRUE(Contains(q.what(), "at least 1e-06 s")) << q.what();
}

TEST(ScenarioLimits, SpeedsPositionsSizesAndCountsChecked) {
  struct Case {
    std::string text, field, expected;
  };
  const std::vector<Case> cases = {
      {kJobs + "robot: {linear_speed_m_per_s: 1e300}\n", "robot.linear_speed_m_per_s", "m/s"},
      {kJobs + "robot: {linear_speed_m_per_s: 1e-300}\n", "robot.linear_speed_m_per_s", "m/s"},
      {kJobs + "robot: {angular_speed_rad_per_s: 1e300}\n", "robot.angular_speed_rad_per_s",
       "rad/s"},
      {kJobs + "robot: {home: {position: [0, 1e308, 0]}}\n", "robot.home.position[1]", "m"},
      {kJobs + "objects:\n  - {id: o, type: cube, size: [1e308, 1, 1], pose: {position: [0, 0, "
               "0]}}\n",
       "objects[0].size[0]", "m"},
      {kJobs + "obstacles:\n  - {id: p, size: [1, 1, 2e3], pose: {position: [0, 0, 0]}}\n",
       "obstacles[0].size[2]", "m"},
      {kJobs + "deploy_areas:\n  - {id: d, pose: {position: [0, 0, 0]}, pitch_m: 1e10}\n",
       "deploy_areas[0].pitch_m", "m"},
      {kJobs + "deploy_areas:\n  - {id: d, pose: {position: [0, 0, 0]}, slots: 1000000000}\n",
       "deploy_areas[0].slots", "[1, 10000]"},
      {kJobs + "deploy_areas:\n  - {id: d, pose: {position: [0, 0, 0]}, surface_z_m: -1e300}\n",
       "deploy_areas[0].surface_z_m", "m"},
  };
  for (const auto& c : cases) {
    const auto e = ScenarioError(c.text);
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_TRUE(Contains(e.what(), c.expected)) << e.what();
  }
}

TEST(ScenarioLimits, LimitsThemselvesAccepted) {
  const Scenario s = ScenarioFromText(
      "jobs:\n  - {id: A, arrival_s: 3155760000, burst_s: 3155760000}\n"
      "scheduler: rr\nquantum_s: 0.000001\nmax_time_s: 3155760000\n"
      "robot: {linear_speed_m_per_s: 100, angular_speed_rad_per_s: 0.000001}\n");
  EXPECT_EQ(s.quantum_s, 1e-6);
  EXPECT_EQ(s.limits.linear_speed_m_per_s, 100.0);
}

TEST(ScenarioLimits, DuplicateKeysRefused) {
  const auto top = ScenarioError(kJobs + "scheduler: rr\nquantum_s: 2\nquantum_s: 3\n");
  EXPECT_EQ(top.field(), "quantum_s");
  EXPECT_EQ(top.line(), 6);
  EXPECT_TRUE(Contains(top.what(), "lines 5 and 6")) << top.what();
  const auto job = ScenarioError("jobs:\n  - {id: A, burst_s: 4, burst_s: 5}\n");
  EXPECT_EQ(job.field(), "jobs[0].burst_s");
}

TEST(ScenarioLimits, BehaviorAndSweepFilesRefuseDuplicateKeysToo) {
  TempDir dir;
  dir.Write("b.yaml",
            "behavior: b\nstates: [s, t]\ninitial: s\ninitial: t\nfinal: t\ntransitions: []\n");
  const std::string scenario = dir.Write("s.yaml", "behaviors:\n  - {file: b.yaml}\n");
  try {
    LoadScenario(scenario);
    ADD_FAILURE() << "duplicate key in the behavior file accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path() / "b.yaml").string());
    EXPECT_EQ(e.field(), "initial");
    EXPECT_EQ(e.line(), 4);
  }
  dir.Write("base.yaml", kJobs);
  const std::string sweep_file = dir.Write(
      "sweep.yaml", "name: s\nbase: base.yaml\naxes:\n  scheduler: [fcfs]\n  scheduler: [sjf]\n");
  try {
    sweep::Sweep::Load(sweep_file);
    ADD_FAILURE() << "duplicate key in the sweep file accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "axes.scheduler");
    EXPECT_EQ(e.line(), 5);
  }
  // The sweep's base scenario is read through the same loader.
  dir.Write("base2.yaml", kJobs + "max_time_s: 5\nmax_time_s: 6\n");
  const std::string sweep_file2 =
      dir.Write("sweep2.yaml", "name: s\nbase: base2.yaml\naxes:\n  scheduler: [fcfs]\n");
  try {
    sweep::Sweep::Load(sweep_file2);
    ADD_FAILURE() << "duplicate key in the sweep's base scenario accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "max_time_s");
  }
}

TEST(ScenarioLimits, FiftyMegabyteLineRefused) {
  TempDir dir;
  const std::string path =
      dir.Write("long.yaml", kJobs + "name: " + std::string(50 * 1024 * 1024, 'n') + "\n");
  try {
    LoadScenario(path);
    ADD_FAILURE() << "50 MB line accepted";
  } catch (const InputError& e) {
    // Refused from its size before it is read; a shorter long line is refused at its line.
    EXPECT_TRUE(Contains(e.what(), "larger than the YAML file limit")) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
  const std::string path2 =
      dir.Write("long2.yaml", kJobs + "name: " + std::string(1024 * 1024, 'n') + "\n");
  try {
    LoadScenario(path2);
    ADD_FAILURE() << "1 MB line accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.field(), "(line)");
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
}

TEST(ScenarioLimits, LongValuesQuotedShort) {
  const auto e = ScenarioError(kJobs + "scheduler: " + std::string(30'000, 's') + "\n");
  EXPECT_EQ(e.field(), "scheduler");
  EXPECT_LT(std::string(e.what()).size(), 300u) << e.what();
  EXPECT_TRUE(Contains(e.what(), "(30000 bytes)")) << e.what();
  const auto key = ScenarioError(kJobs + std::string(30'000, 'k') + ": 1\n");
  EXPECT_LT(std::string(key.what()).size(), 600u) << key.what();
  const auto id =
      ScenarioError("jobs:\n  - {id: " + std::string(20'000, 'i') +
                    ", burst_s: 1}\n  - {id: " + std::string(20'000, 'i') + ", burst_s: 1}\n");
  EXPECT_EQ(id.field(), "jobs[1].id");
  EXPECT_LT(std::string(id.what()).size(), 300u) << id.what();
}

TEST(ScenarioLimits, SimTimeRefusesWhatTheClockCannotHold) {
  EXPECT_EQ(SimTime::Seconds(1.5).ns(), 1'500'000'000);
  EXPECT_EQ(SimTime::Seconds(input::kMaxInputSeconds).ns(), 3'155'760'000'000'000'000);
  EXPECT_THROW(SimTime::Seconds(1e308), std::out_of_range);
  EXPECT_THROW(SimTime::Seconds(-1e10), std::out_of_range);
  EXPECT_THROW(SimTime::Seconds(std::numeric_limits<double>::infinity()), std::out_of_range);
  EXPECT_THROW(SimTime::Seconds(std::nan("")), std::out_of_range);
}

TEST(ScenarioLimits, CommandLineExitsTwoWithTheField) {
  TempDir dir;
  const std::string path =
      dir.Write("burst.yaml", "jobs:\n  - {id: A, burst_s: 1e308}\n  - {id: B, burst_s: 4}\n");
  const std::string err = (dir.path() / "err.txt").string();
  const int status =
      std::system((std::string(ROBOSCHED_CLI) + " run " + path + " > /dev/null 2> " + err).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = testing::ReadText(err);
  EXPECT_TRUE(Contains(text, "burst.yaml:2: field 'jobs[0].burst_s'")) << text;
}

}  // namespace
}  // namespace robosched
