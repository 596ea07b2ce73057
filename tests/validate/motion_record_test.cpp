// The simulator's motion records: what validation checks must be the schedule the engine ran.
#include <gtest/gtest.h>

#include "robosched/scheduler/policy.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

RunResult RunPaper(const std::string& scheduler, double quantum, bool record) {
  static const Scenario sc =
      LoadScenario((testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  const auto policy = MakePolicy(scheduler, quantum);
  SimOptions o;
  o.record_motions = record;
  return Simulate(sc, *policy, o);
}

class MotionRecords : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(MotionRecords, CoverEveryRobotSecondInOrderAndJoinUp) {
  const RunResult r = RunPaper(GetParam().first, GetParam().second, true);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  ASSERT_FALSE(r.motions.empty());
  SimTime busy = SimTime::Zero();
  for (std::size_t i = 0; i < r.motions.size(); ++i) {
    const MotionRecord& m = r.motions[i];
    SCOPED_TRACE(::testing::Message() << "motion " << i << " " << MotionKindName(m.kind));
    ASSERT_GE(m.poses.size(), 2u);
    ASSERT_EQ(m.poses.size(), m.times.size());
    EXPECT_LE(m.start, m.end);
    EXPECT_EQ(m.times.front(), m.start);
    EXPECT_LE(m.times.back(), m.end);
    for (std::size_t k = 1; k < m.times.size(); ++k) EXPECT_LE(m.times[k - 1], m.times[k]);
    if (i > 0) {
      const MotionRecord& prev = r.motions[i - 1];
      // One robot: motions never overlap, and the TCP is where the last motion left it.
      EXPECT_GE(m.start, prev.end);
      EXPECT_LT(TranslationDistance(prev.poses.back(), m.poses.front()), 1e-9);
      EXPECT_LT(RotationDistance(prev.poses.back(), m.poses.front()), 1e-6);
    }
    for (const auto& t : m.tools) {
      EXPECT_GE(t.time, m.start);
      EXPECT_LE(t.time, m.end);
      EXPECT_LT(t.after_pose, m.poses.size());
    }
    // The held object is never also in the world.
    for (const auto& o : m.world) EXPECT_NE(o.id, m.held);
    busy += m.end - m.start;
  }
  EXPECT_EQ(busy, r.task_motion + r.switch_motion);
}

INSTANTIATE_TEST_SUITE_P(Policies, MotionRecords,
                         ::testing::Values(std::make_pair("ps", 0.0), std::make_pair("sjf", 0.0),
                                           std::make_pair("rr", 20.0), std::make_pair("rr", 80.0)));

TEST(MotionRecords, SwitchWorkMatchesTheContextSwitches) {
  const RunResult r = RunPaper("rr", 40.0, true);
  int deploys = 0, regrasps = 0;
  SimTime deploy_time = SimTime::Zero();
  for (const auto& m : r.motions) {
    if (m.kind == MotionKind::kDeploy) {
      ++deploys;
      deploy_time += m.end - m.start;
      // A deploy carries an object and ends by releasing it.
      EXPECT_FALSE(m.held.empty());
      ASSERT_EQ(m.tools.size(), 1u);
      EXPECT_FALSE(m.tools[0].close);
      EXPECT_EQ(m.tools[0].object, m.held);
    }
    if (m.kind == MotionKind::kRegrasp) {
      ++regrasps;
      EXPECT_TRUE(m.held.empty());
      ASSERT_EQ(m.tools.size(), 1u);
      EXPECT_TRUE(m.tools[0].close);
      // The gripper may touch the object it regrasps, which lies in the world.
      ASSERT_EQ(m.contacts.size(), 1u);
      EXPECT_EQ(m.contacts[0], m.tools[0].object);
      bool in_world = false;
      for (const auto& o : m.world) in_world = in_world || o.id == m.tools[0].object;
      EXPECT_TRUE(in_world);
    }
  }
  SimTime expected = SimTime::Zero();
  int expected_deploys = 0;
  for (const auto& s : r.switches) {
    expected += s.deploy;
    expected_deploys += s.deploy > SimTime::Zero() ? 1 : 0;
  }
  EXPECT_GT(deploys, 0);
  EXPECT_EQ(deploys, expected_deploys);
  EXPECT_EQ(regrasps, deploys);  // every deployed object is picked up again
  EXPECT_EQ(deploy_time, expected);
}

TEST(MotionRecords, TaskPiecesGraspAndReleaseTheirObject) {
  const RunResult r = RunPaper("ps", 0.0, true);
  int grasps = 0, releases = 0;
  for (const auto& m : r.motions) {
    if (m.kind != MotionKind::kTask && m.kind != MotionKind::kTransfer) continue;
    EXPECT_FALSE(m.contacts.empty());
    for (const auto& t : m.tools) (t.close ? grasps : releases) += 1;
  }
  // Six pick-and-place processes, never preempted under PS here while holding: one grasp and
  // one release each.
  EXPECT_EQ(grasps, 6);
  EXPECT_EQ(releases, 6);
}

TEST(MotionRecords, TraceShowsGraspsAndReleasesWhenTheGripperActed) {
  static const Scenario sc =
      LoadScenario((testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
  const auto policy = MakePolicy("rr", 40.0);
  SimOptions o;
  o.record_motions = true;
  o.record_trace = true;
  const RunResult r = Simulate(sc, *policy, o);
  std::vector<std::pair<SimTime, std::string>> from_motions, from_trace;
  for (const auto& m : r.motions) {
    if (m.kind != MotionKind::kTask && m.kind != MotionKind::kTransfer) continue;
    for (const auto& t : m.tools)
      from_motions.emplace_back(t.time, (t.close ? "grasp " : "release ") + t.object);
  }
  SimTime last = SimTime::Zero();
  for (const auto& e : r.trace) {
    EXPECT_GE(e.time, last) << "trace out of time order at " << e.event;
    last = e.time;
    if (e.event == "grasp" || e.event == "release")
      from_trace.emplace_back(e.time, e.event + " " + e.detail);
  }
  ASSERT_FALSE(from_trace.empty());
  EXPECT_EQ(from_trace, from_motions);
}

TEST(MotionRecords, RecordingDoesNotChangeTheSchedule) {
  const RunResult a = RunPaper("rr", 40.0, false);
  const RunResult b = RunPaper("rr", 40.0, true);
  EXPECT_TRUE(a.motions.empty());
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.context_switches(), b.context_switches());
}

}  // namespace
}  // namespace robosched
