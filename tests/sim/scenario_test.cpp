// Scenario files: what is read, and bad input refused with file, line and field.

#include "robosched/sim/scenario.hpp"

#include <gtest/gtest.h>

#include "../support/test_support.hpp"

namespace robosched {
namespace {

using testing::SourceDir;
using testing::TempDir;

const char* kBehavior = R"(behavior: tiny
states: [start, done]
initial: start
final: [done]
transitions:
  - from: start
    to: done
    conditions:
      - {ref: part, type: cube, applied: {tiny: {at_most: 0}}}
      - {ref: arm, type: arm}
    action: {duration_s: 1.5}
)";

TEST(Scenario, LoadsThePaperSetting) {
  const Scenario s =
      LoadScenario((SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  EXPECT_EQ(s.name, "paper_setting1");
  ASSERT_EQ(s.behaviors.size(), 3u);
  EXPECT_EQ(s.behaviors[0].behavior->name(), "pick_red");
  EXPECT_EQ(s.behaviors[0].priority, 3);
  EXPECT_EQ(s.behaviors[2].priority, 1);
  for (const auto& b : s.behaviors) EXPECT_EQ(b.instance_limit, 1);
  EXPECT_EQ(s.objects.size(), 9u);
  ASSERT_EQ(s.deploy_areas.size(), 1u);
  EXPECT_EQ(s.deploy_areas[0].slots, 4);
  EXPECT_DOUBLE_EQ(s.limits.linear_speed_m_per_s, 0.01);
  EXPECT_DOUBLE_EQ(s.limits.grasp_s, 2.0);
  EXPECT_EQ(s.scheduler, "fcfs");  // default
  // The home orientation (0, 1, 0, 0): TCP pointing down.
  EXPECT_NEAR(std::abs(s.home.orientation.x()), 1.0, 1e-12);
}

TEST(Scenario, DeployAreaStackAndSurface) {
  const Scenario s = testing::ScenarioFromText(
      "jobs:\n  - {id: A, burst_s: 1}\ndeploy_areas:\n  - {id: d, pose: {position: [0, 0, 0.04]}, "
      "stack: 3, surface_z_m: 0.01}\n  - {id: e, pose: {position: [0, 0, 0.04]}}\n");
  ASSERT_EQ(s.deploy_areas.size(), 2u);
  EXPECT_EQ(s.deploy_areas[0].stack, 3);
  ASSERT_TRUE(s.deploy_areas[0].surface_z_m.has_value());
  EXPECT_DOUBLE_EQ(*s.deploy_areas[0].surface_z_m, 0.01);
  EXPECT_EQ(s.deploy_areas[1].stack, 1);
  EXPECT_FALSE(s.deploy_areas[1].surface_z_m.has_value());
}

TEST(Scenario, DeploySlotsAlongLocalX) {
  DeployArea a;
  a.pose = Pose::FromWxyz({1, 0, 0}, std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4));  // x -> world y
  a.pitch_m = 0.1;
  const Pose p = a.SlotPose(2);
  EXPECT_NEAR(p.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.2, 1e-12);
  EXPECT_NEAR(p.orientation.angularDistance(a.pose.orientation), 0.0, 1e-12);
}

TEST(Scenario, JobsBecomeBehaviorsWithZeroSwitchCost) {
  const Scenario s = testing::ScenarioFromText(
      "jobs:\n  - {id: J1, arrival_s: 1, burst_s: 4, priority: 2}\n  - {id: J2, burst_s: "
      "3}\nscheduler: rr\nquantum_s: 2\n");
  ASSERT_EQ(s.behaviors.size(), 2u);
  EXPECT_EQ(s.behaviors[0].behavior->name(), "J1");
  EXPECT_EQ(s.behaviors[0].priority, 2);
  EXPECT_EQ(*s.behaviors[0].behavior->transitions()[0].action.fixed_duration_s, 4.0);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].arrival_s, 1.0);
  EXPECT_EQ(s.limits.linear_speed_m_per_s, 0.0);
  EXPECT_EQ(s.limits.grasp_s, 0.0);
  EXPECT_EQ(s.quantum_s, 2.0);
}

TEST(Scenario, BehaviorFilesResolveRelativeToTheScenario) {
  TempDir dir;
  dir.Write("tiny.yaml", kBehavior);
  const std::string path =
      dir.Write("s.yaml",
                "behaviors:\n  - {file: tiny.yaml, priority: 4, instance_limit: 2}\n"
                "objects:\n  - {id: c, type: cube, pose: {position: [0, 0, 0]}, arrival_s: 3}\n"
                "scheduler: ps\nrr_arrival_order: after_preempted\n");
  const Scenario s = LoadScenario(path);
  EXPECT_EQ(s.name, "s");
  ASSERT_EQ(s.behaviors.size(), 1u);
  EXPECT_EQ(s.behaviors[0].priority, 4);
  EXPECT_EQ(s.behaviors[0].instance_limit, 2);
  EXPECT_EQ(s.objects[0].arrival_s, 3.0);
  EXPECT_EQ(s.scheduler, "ps");
  EXPECT_EQ(s.rr_arrival_order, RrArrivalOrder::kAfterPreempted);
  EXPECT_DOUBLE_EQ(s.limits.linear_speed_m_per_s, RobotLimits{}.linear_speed_m_per_s);
}

struct BadCase {
  const char* what;
  std::string text;
  int line;
  std::string field;
  std::string message_part;
};

TEST(Scenario, BadInputNamesFileLineAndField) {
  TempDir dir;
  dir.Write("tiny.yaml", kBehavior);
  const std::string jobs = "jobs:\n  - {id: A, burst_s: 1}\n";
  const std::vector<BadCase> cases = {
      {"unknown top-level field", jobs + "schedular: ps\n", 3, "schedular", "unknown field"},
      {"unknown robot field", "robot:\n  speed: 3\n" + jobs, 2, "robot.speed", "unknown field"},
      {"unknown job field", "jobs:\n  - {id: A, burst: 1}\n", 2, "jobs[0].burst", "unknown field"},
      {"unknown object field",
       "behaviors:\n  - {file: tiny.yaml}\nobjects:\n  - {id: c, type: cube, colour: red, pose: "
       "{position: [0, 0, 0]}}\n",
       4, "objects[0].colour", "unknown field"},
      {"wrong type: quantum", jobs + "scheduler: rr\nquantum_s: soon\n", 4, "quantum_s",
       "expected a number"},
      {"wrong type: priority", "behaviors:\n  - {file: tiny.yaml, priority: high}\n", 2,
       "behaviors[0].priority", "expected a number"},
      {"wrong type: jobs", "jobs: 3\n", 1, "jobs", "expected a list"},
      {"wrong type: position", jobs + "robot:\n  home: {position: [0, 0]}\n", 4,
       "robot.home.position", "expected a list of 3 numbers"},
      {"behavior file not found", "behaviors:\n  - {file: missing.yaml}\n", 2, "behaviors[0].file",
       "not found"},
      {"NaN burst", "jobs:\n  - {id: A, burst_s: .nan}\n", 2, "jobs[0].burst_s", "finite"},
      {"NaN deploy surface",
       jobs + "deploy_areas:\n  - {id: d, pose: {position: [0, 0, 0]}, surface_z_m: .nan}\n", 4,
       "deploy_areas[0].surface_z_m", "finite"},
      {"deploy stack below 1",
       jobs + "deploy_areas:\n  - {id: d, pose: {position: [0, 0, 0]}, stack: 0}\n", 4,
       "deploy_areas[0].stack", "at least 1"},
      {"negative burst", "jobs:\n  - {id: A, burst_s: -3}\n", 2, "jobs[0].burst_s", ">= 0"},
      {"negative arrival", "jobs:\n  - {id: A, arrival_s: -1, burst_s: 3}\n", 2,
       "jobs[0].arrival_s", ">= 0"},
      {"NaN grasp time", jobs + "robot:\n  grasp_s: .NaN\n", 4, "robot.grasp_s", "finite"},
      {"infinite speed", jobs + "robot:\n  linear_speed_m_per_s: .inf\n", 4,
       "robot.linear_speed_m_per_s", "finite"},
      {"bad scheduler name", jobs + "scheduler: lottery\n", 3, "scheduler",
       "unknown scheduler 'lottery'"},
      {"rr without quantum", jobs + "scheduler: rr\n", 3, "quantum_s", "needs quantum_s"},
      {"zero quantum", jobs + "scheduler: rr\nquantum_s: 0\n", 4, "quantum_s", "> 0"},
      {"bad arrival order", jobs + "rr_arrival_order: sideways\n", 3, "rr_arrival_order",
       "sideways"},
      {"bad preemption point", jobs + "preempt_at: whenever\n", 3, "preempt_at",
       "expected instant, segment_end or gripper_empty, got 'whenever'"},
      {"bad rr newcomer place", jobs + "rr_new_process: middle\n", 3, "rr_new_process",
       "expected tail or head, got 'middle'"},
      {"duplicate job id", "jobs:\n  - {id: A, burst_s: 1}\n  - {id: A, burst_s: 2}\n", 3,
       "jobs[1].id", "used twice"},
      {"reserved object id",
       "behaviors:\n  - {file: tiny.yaml}\nobjects:\n  - {id: arm, type: cube, pose: {position: "
       "[0, 0, 0]}}\n",
       4, "objects[0].id", "used twice"},
      {"jobs and behaviors", "behaviors:\n  - {file: tiny.yaml}\n" + jobs, 4, "jobs", "not both"},
      {"instance limit 0", "behaviors:\n  - {file: tiny.yaml, instance_limit: 0}\n", 2,
       "behaviors[0].instance_limit", "at least 1"},
      {"syntax error", "jobs: [\n", 2, "(syntax)", ""},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      (void)ParseScenario(c.text, "bad.yaml", dir.path().string());
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.yaml");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.field(), c.field) << e.what();
      const std::string what = e.what();
      EXPECT_NE(what.find(c.message_part), std::string::npos) << what;
    }
  }
}

TEST(Scenario, ErrorsInsideBehaviorFilesNameThatFile) {
  TempDir dir;
  const std::string beh =
      dir.Write("broken.yaml",
                "behavior: broken\nstates: [start, done]\ninitial: start\nfinal: [done]\n"
                "transitions:\n  - from: start\n    to: finish\n    conditions: []\n"
                "    action: {duration_s: 1}\n");
  try {
    (void)ParseScenario("behaviors:\n  - {file: broken.yaml}\n", "s.yaml", dir.path().string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), beh);
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.field(), "transitions[0].to");
    EXPECT_NE(std::string(e.what()).find("unknown state 'finish'"), std::string::npos) << e.what();
  }
}

TEST(Scenario, MissingScenarioFile) {
  EXPECT_THROW((void)LoadScenario("/nonexistent/robosched/scenario.yaml"), InputError);
}

}  // namespace
}  // namespace robosched
