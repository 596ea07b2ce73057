#include "robosched/sim/engine/switch_planner.hpp"

#include <gtest/gtest.h>

namespace robosched::engine {
namespace {

Pose At(double x, double y, double z) {
  return Pose{Eigen::Vector3d(x, y, z), Eigen::Quaterniond::Identity()};
}

RobotLimits Limits() {
  RobotLimits l;
  l.linear_speed_m_per_s = 0.1;
  l.angular_speed_rad_per_s = 1.0;
  l.grasp_s = 2.0;
  l.release_s = 1.0;
  return l;
}

SwitchRequest FullSwitch() {
  SwitchRequest r;
  r.tcp = At(0, 0, 0.5);
  r.deposit = SwitchRequest::Deposit{1, "red", At(0.2, 0, 0.02), At(0, 0, -0.1), {"blue"}};
  r.regrasp = SwitchRequest::Regrasp{2, "green", At(0.2, 0.3, 0.02), At(0, 0, -0.1)};
  r.process = 2;
  r.target = At(0.2, 0.3, 0.5);
  return r;
}

TEST(ContextSwitchPlanner, DeployRegraspRestoreDurationsAndMoves) {
  const StraightLineMotionModel motion(Limits());
  const ContextSwitchPlanner planner(motion, Limits(), /*trajectories=*/true);
  const SwitchPlan plan = planner.Plan(FullSwitch());
  // Drop: the object pose composed with the inverse grasp offset: 10 cm above the object.
  EXPECT_NEAR(plan.drop.position.z(), 0.12, 1e-12);
  const SimTime deploy_move = motion.MoveDuration(At(0, 0, 0.5), plan.drop);
  EXPECT_EQ(plan.deploy, deploy_move + SimTime::Seconds(1.0));
  EXPECT_EQ(plan.regrasp, motion.MoveDuration(plan.drop, plan.grasp) + SimTime::Seconds(2.0));
  EXPECT_EQ(plan.restore, motion.MoveDuration(plan.grasp, At(0.2, 0.3, 0.5)));
  EXPECT_EQ(plan.total(), plan.deploy + plan.regrasp + plan.restore);
  ASSERT_EQ(plan.moves.size(), 3u);
  EXPECT_EQ(plan.moves[0].kind, MotionKind::kDeploy);
  EXPECT_EQ(plan.moves[0].process, 1);
  EXPECT_EQ(plan.moves[0].contacts, std::vector<std::string>{"blue"});
  ASSERT_TRUE(plan.moves[0].tool);
  EXPECT_FALSE(plan.moves[0].tool->close);
  EXPECT_EQ(plan.moves[1].kind, MotionKind::kRegrasp);
  EXPECT_EQ(plan.moves[1].start, plan.deploy);
  EXPECT_TRUE(plan.moves[1].tool->close);
  EXPECT_EQ(plan.moves[2].kind, MotionKind::kRestore);
  EXPECT_EQ(plan.moves[2].end(), plan.total());
  // The trajectory: start, drop (arrive, released), grasp (arrive, closed), end.
  ASSERT_EQ(plan.samples.size(), 6u);
  for (std::size_t k = 1; k < plan.samples.size(); ++k)
    EXPECT_LE(plan.samples[k - 1].t_ns, plan.samples[k].t_ns);
  EXPECT_EQ(plan.samples.back().t_ns, plan.total().ns());
  ASSERT_EQ(plan.steps.size(), 2u);
  EXPECT_EQ(plan.steps[0].after_sample, 1u);
  EXPECT_EQ(plan.steps[0].object, "red");
  EXPECT_EQ(plan.steps[1].after_sample, 3u);
  EXPECT_EQ(plan.steps[1].t_ns, (plan.deploy + plan.regrasp).ns());
}

TEST(ContextSwitchPlanner, NothingToDoIsAZeroPlan) {
  const StraightLineMotionModel motion(Limits());
  const ContextSwitchPlanner planner(motion, Limits(), /*trajectories=*/false);
  SwitchRequest r;
  r.tcp = At(0.1, 0, 0.3);
  const SwitchPlan plan = planner.Plan(r);
  EXPECT_EQ(plan.total(), SimTime::Zero());
  EXPECT_TRUE(plan.moves.empty());  // a zero-length restore is left out
  EXPECT_TRUE(plan.samples.empty());
  EXPECT_EQ(plan.end.position, r.tcp.position);
}

TEST(ContextSwitchPlanner, ConnectMoveKeepsItsKind) {
  const StraightLineMotionModel motion(Limits());
  const ContextSwitchPlanner planner(motion, Limits(), /*trajectories=*/false);
  SwitchRequest r;
  r.tcp = At(0, 0, 0.3);
  r.target = At(0, 0.1, 0.3);
  r.last_kind = MotionKind::kConnect;
  const SwitchPlan plan = planner.Plan(r);
  ASSERT_EQ(plan.moves.size(), 1u);
  EXPECT_EQ(plan.moves[0].kind, MotionKind::kConnect);
  EXPECT_EQ(plan.restore, SimTime::Seconds(1.0));  // 10 cm at 0.1 m/s
}

}  // namespace
}  // namespace robosched::engine
