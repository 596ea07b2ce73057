// Where a process's first action is generalized from (connect_from): home (every job as if it
// started from home) or the TCP pose where the arm is when the job begins. Hand-worked cells:
// each job first rises 5 cm in the arm frame, then descends 10 cm onto its cube in the cube's
// frame; 0.1 m/s, 1 rad/s, every orientation the identity, so every move lasts its length
// over 0.1 m/s (at least the demonstrated 1 s of each step). The default (home) is checked on
// every shipped scenario by the reference outputs.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../support/behavior_fixtures.hpp"
#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::ProcessNamed;
using testing::TempDir;

constexpr double kSpeed = 0.1;  // m/s, testing::RobotBlock

/// Job `name` on the cube of `color`: transition 0 rises 5 cm in the arm frame (1 s),
/// transition 1 descends from 10 cm above the cube onto it in the cube's frame (1 s).
std::string RiseThenDescend(const std::string& name, const std::string& color) {
  return testing::BehaviorHead(name, {"start", "up", "done"}) +
         "  - from: start\n    to: up\n    conditions:\n      - {ref: part, " +
         testing::FreshCube(name, color) +
         "}\n      - {ref: arm, type: arm}\n      - {ref: gripper, type: gripper}\n"
         "    action:\n      frame: {kind: object, object: arm}\n      samples:\n"
         "        - [0, 0, 0, 0, 1, 0, 0, 0, 0]\n        - [1, 0, 0, 0.05, 1, 0, 0, 0, 0]\n"
         "  - from: up\n    to: done\n    conditions:\n      - {ref: part, type: cube}\n"
         "      - {ref: arm, type: arm}\n      - {ref: gripper, type: gripper}\n"
         "    action:\n      frame: {kind: object, object: part}\n      samples:\n"
         "        - [0, 0, 0, 0.1, 1, 0, 0, 0, 0]\n        - [1, 0, 0, 0, 1, 0, 0, 0, 0]\n";
}

struct Cube {
  std::string color;
  Eigen::Vector3d at;
  int priority;
};

/// Runs `sc` under its scheduler, with invariant checks and the motion records.
RunResult RunWithMotions(const Scenario& sc) {
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions opt;
  opt.check_invariants = true;
  opt.record_motions = true;
  return Simulate(sc, *policy, opt);
}

/// Home (0.5, 0, 0.3); one job per cube; `options` end the scenario (PS unless they name a
/// scheduler: the lower priority number first).
RunResult RunJobs(const std::vector<Cube>& cubes, const std::string& options) {
  TempDir dir;
  std::string text = testing::RobotBlock("0.5, 0, 0.3") +
                     "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, "
                     "slots: 2, pitch_m: 0.1}\nbehaviors:\n";
  std::string objects = "objects:\n";
  for (const Cube& c : cubes) {
    dir.Write("job_" + c.color + ".yaml", RiseThenDescend("job_" + c.color, c.color));
    text += "  - {file: job_" + c.color + ".yaml, priority: " + std::to_string(c.priority) + "}\n";
    objects += "  - {id: cube_" + c.color + ", type: cube, pose: {position: [" +
               std::to_string(c.at.x()) + ", " + std::to_string(c.at.y()) + ", " +
               std::to_string(c.at.z()) + "]}, features: {color: " + c.color + "}}\n";
  }
  text += objects + (options.find("scheduler:") == std::string::npos ? "scheduler: ps\n" : "") +
          options;
  return RunWithMotions(LoadScenario(dir.Write("cell.yaml", text)));
}

/// The motions of `process` of `kind`, in order.
std::vector<const MotionRecord*> Motions(const RunResult& r, const std::string& process,
                                         MotionKind kind) {
  std::vector<const MotionRecord*> out;
  for (const auto& m : r.motions) {
    if (m.process == process && m.kind == kind) out.push_back(&m);
  }
  return out;
}

void ExpectAt(const Pose& p, const Eigen::Vector3d& at) {
  EXPECT_LT((p.position - at).norm(), 1e-9) << p.position.transpose() << " vs " << at.transpose();
}

const Eigen::Vector3d kHome(0.5, 0, 0.3);
const Eigen::Vector3d kUp(0, 0, 0.05);    // transition 0, arm frame
const Eigen::Vector3d kAbove(0, 0, 0.1);  // first pose of transition 1, cube frame
const Eigen::Vector3d kRed(0.5, 0.2, 0.025);
const Eigen::Vector3d kBlue(0.5, -0.2, 0.025);
const Eigen::Vector3d kGreen(0.7, 0, 0.025);

/// A job begun at `start` and done on the cube at `cube`: rise (1 s), connect to 10 cm above
/// the cube, descend (1 s).
double JobSeconds(const Eigen::Vector3d& start, const Eigen::Vector3d& cube) {
  return 1.0 + ((start + kUp) - (cube + kAbove)).norm() / kSpeed + 1.0;
}

TEST(ConnectFrom, HomeStartsEveryJobFromHome) {
  // red (priority 1) then blue. red from home: 1 + |(0.5,0,0.35)-(0.5,0.2,0.125)|/0.1 + 1 =
  // 5.0104 s, ending on its cube; the switch to blue restores home first (|red - home| / 0.1 =
  // 3.4004 s), then blue's job is the same as red's: it ends at 13.4212 s.
  const RunResult r = RunJobs({{"red", kRed, 1}, {"blue", kBlue, 2}}, "connect_from: home\n");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const double red = JobSeconds(kHome, kRed);
  const double restore = (kRed - kHome).norm() / kSpeed;
  EXPECT_NEAR(ProcessNamed(r, "job_red#1").terminated.seconds(), red, 1e-6);
  EXPECT_NEAR(ProcessNamed(r, "job_blue#1").terminated.seconds(),
              red + restore + JobSeconds(kHome, kBlue), 1e-6);
  const auto blue = Motions(r, "job_blue#1", MotionKind::kTask);
  ASSERT_EQ(blue.size(), 2u);
  ExpectAt(blue[0]->poses.front(), kHome);
  ExpectAt(blue[0]->poses.back(), kHome + kUp);
  ASSERT_EQ(Motions(r, "job_blue#1", MotionKind::kRestore).size(), 1u);
}

TEST(ConnectFrom, CurrentStartsTheNextJobWhereThePreviousEnded) {
  // red as with home (the arm starts at home) and ends on its cube at 5.0104 s; blue's rise is
  // generalized from there: no restore, rise to (0.5, 0.2, 0.075), connect 0.4031 m to
  // (0.5, -0.2, 0.125), descend: 1 + 4.0311 + 1 s, ending at 11.0415 s.
  const RunResult r = RunJobs({{"red", kRed, 1}, {"blue", kBlue, 2}}, "connect_from: current\n");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const double red = JobSeconds(kHome, kRed);
  EXPECT_NEAR(ProcessNamed(r, "job_red#1").terminated.seconds(), red, 1e-6);
  EXPECT_NEAR(ProcessNamed(r, "job_blue#1").terminated.seconds(), red + JobSeconds(kRed, kBlue),
              1e-6);
  const auto blue = Motions(r, "job_blue#1", MotionKind::kTask);
  ASSERT_EQ(blue.size(), 2u);
  ExpectAt(blue[0]->poses.front(), kRed);
  ExpectAt(blue[0]->poses.back(), kRed + kUp);
  ExpectAt(blue[1]->poses.front(), kBlue + kAbove);
  EXPECT_TRUE(Motions(r, "job_blue#1", MotionKind::kRestore).empty());
  ASSERT_EQ(r.switches.size(), 1u);
  EXPECT_EQ(r.switches[0].to, "job_blue#1");
  EXPECT_EQ(r.switches[0].restore, SimTime::Zero());
}

TEST(ConnectFrom, CurrentMakesTheTotalDependOnTheOrder) {
  // Three cubes 0.2 m from home's foot (red +y, blue -y, green +x). With home every order
  // costs the same: three jobs from home and two restores of equal length. With current the
  // travel between jobs is the distance between the cubes: red, blue, green crosses 0.4 m then
  // 0.283 m; red, green, blue twice 0.283 m.
  const auto total = [](const char* options, int blue, int green) {
    return RunJobs({{"red", kRed, 1}, {"blue", kBlue, blue}, {"green", kGreen, green}}, options)
        .end_time.seconds();
  };
  const double home_rbg = total("connect_from: home\n", 2, 3);
  const double home_rgb = total("connect_from: home\n", 3, 2);
  EXPECT_NEAR(home_rbg, home_rgb, 1e-6);
  EXPECT_NEAR(home_rbg, 3 * JobSeconds(kHome, kRed) + 2 * (kRed - kHome).norm() / kSpeed, 1e-6);

  const double current_rbg = total("connect_from: current\n", 2, 3);
  const double current_rgb = total("connect_from: current\n", 3, 2);
  EXPECT_NEAR(current_rbg,
              JobSeconds(kHome, kRed) + JobSeconds(kRed, kBlue) + JobSeconds(kBlue, kGreen), 1e-6);
  EXPECT_NEAR(current_rgb,
              JobSeconds(kHome, kRed) + JobSeconds(kRed, kGreen) + JobSeconds(kGreen, kBlue), 1e-6);
  EXPECT_GT(current_rbg - current_rgb, 1.0);
  EXPECT_LT(current_rgb, home_rgb);
}

TEST(ConnectFrom, APreemptedProcessResumesItsSavedPath) {
  // RR(0.5): red rises from home and is preempted 0.5 s into its rise at (0.5, 0, 0.325).
  // Blue's job begins there (it rises halfway, to (0.5, 0, 0.35), and is preempted); red
  // resumes: the restore brings the arm back to where red stopped, and red's rise goes on to
  // home + 5 cm, the end of the path it began from home (not 5 cm above where it resumed).
  const RunResult r = RunJobs({{"red", kRed, 1}, {"blue", kBlue, 1}},
                              "connect_from: current\nscheduler: rr\nquantum_s: 0.5\n");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const auto red = Motions(r, "job_red#1", MotionKind::kTask);
  ASSERT_GE(red.size(), 2u);
  ExpectAt(red[0]->poses.front(), kHome);
  const Eigen::Vector3d stopped = kHome + 0.5 * kUp;
  ExpectAt(red[0]->poses.back(), stopped);
  ExpectAt(red[1]->poses.front(), stopped);
  ExpectAt(red[1]->poses.back(), kHome + kUp);
  const auto blue = Motions(r, "job_blue#1", MotionKind::kTask);
  ASSERT_GE(blue.size(), 1u);
  ExpectAt(blue[0]->poses.front(), stopped);
  const auto restores = Motions(r, "job_red#1", MotionKind::kRestore);
  ASSERT_FALSE(restores.empty());
  ExpectAt(restores.front()->poses.back(), stopped);
}

TEST(ConnectFrom, AJobAfterADepositBeginsAtTheDeploySlot) {
  // long grasps its cube; blue's cube (priority 1) arrives at 4 s while long holds it: the cube
  // goes to the deploy slot and blue's job begins where the arm let go of it.
  TempDir dir;
  std::string samples;
  for (int k = 0; k <= 10; ++k) {
    samples += "        - [" + std::to_string(k) + ", " + std::to_string(0.5 + 0.01 * k) +
               ", 0, 0.025, 1, 0, 0, 0, " + (k < 5 ? "1" : "0") + "]\n";
  }
  dir.Write("long.yaml", testing::PickBehavior("long", "red", samples + testing::CloseThenOpen(5)));
  dir.Write("job_blue.yaml", RiseThenDescend("job_blue", "blue"));
  const Scenario sc = LoadScenario(dir.Write(
      "hand_over.yaml",
      testing::RobotBlock("0.5, 0, 0.3") +
          "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, slots: 2, "
          "pitch_m: 0.1}\nbehaviors:\n  - {file: long.yaml, priority: 2}\n  - {file: "
          "job_blue.yaml, priority: 1}\nobjects:\n"
          "  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: "
          "red}}\n  - {id: cube_blue, type: cube, pose: {position: [0.5, -0.2, 0.025]}, "
          "features: {color: blue}, arrival_s: 4}\nscheduler: ps\nconnect_from: current\n"));
  const RunResult r = RunWithMotions(sc);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  const MotionRecord* deploy = nullptr;
  for (const auto& m : r.motions) {
    if (m.kind == MotionKind::kDeploy) deploy = &m;
  }
  ASSERT_NE(deploy, nullptr);
  const auto blue = Motions(r, "job_blue#1", MotionKind::kTask);
  ASSERT_EQ(blue.size(), 2u);
  ExpectAt(blue[0]->poses.front(), deploy->poses.back().position);
  ExpectAt(blue[0]->poses.back(), deploy->poses.back().position + kUp);
}

TEST(ConnectFrom, OptionIsReadAndABadValueNamed) {
  const std::string jobs = "jobs:\n  - {id: A, burst_s: 1}\n";
  EXPECT_EQ(testing::ScenarioFromText(jobs).connect_from, ConnectFrom::kHome);
  EXPECT_EQ(testing::ScenarioFromText(jobs + "connect_from: current\n").connect_from,
            ConnectFrom::kCurrent);
  for (const ConnectFrom v : {ConnectFrom::kHome, ConnectFrom::kCurrent})
    EXPECT_EQ(ConnectFromNamed(ToString(v)), v);
  EXPECT_FALSE(ConnectFromNamed("Current"));
  try {
    (void)ParseScenario(jobs + "connect_from: nearest\n", "bad.yaml", ".");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "connect_from");
    EXPECT_NE(std::string(e.what()).find("expected home or current, got 'nearest'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosched
