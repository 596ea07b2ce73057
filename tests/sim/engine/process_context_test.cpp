#include "robosched/sim/engine/process_context.hpp"

#include <gtest/gtest.h>

namespace robosched::engine {
namespace {

Pose At(double x) { return Pose{Eigen::Vector3d(x, 0, 0), Eigen::Quaterniond::Identity()}; }

/// Three samples at x = 0, 1, 2 m, reached at 0, 10 and 20 ns; a 5 ns grasp of object 2 at
/// the second sample (the robot leaves it at 15 ns).
TimedPath ThreeSamples() {
  TimedPath p;
  p.poses = {At(0), At(1), At(2)};
  p.arrive = {0, 10, 25};
  p.depart = {0, 15, 25};
  p.tools = {{15, 1, ToolCommand::Kind::kClose, ResourceIndex{2}}};
  p.duration = 25;
  return p;
}

TEST(ProcessContext, PoseAtHoldsStillThroughADwellAndInterpolatesBetween) {
  const TimedPath p = ThreeSamples();
  EXPECT_EQ(p.PoseAt(-5).position.x(), 0.0);
  EXPECT_DOUBLE_EQ(p.PoseAt(5).position.x(), 0.5);
  EXPECT_EQ(p.PoseAt(12).position.x(), 1.0);  // dwelling for the grasp
  EXPECT_DOUBLE_EQ(p.PoseAt(20).position.x(), 1.5);
  EXPECT_EQ(p.PoseAt(99).position.x(), 2.0);
}

TEST(ProcessContext, TaskCommandFromMidDwellKeepsTheRestOfThePath) {
  const TimedPath p = ThreeSamples();
  std::vector<Resource> res(3);
  res[2].id = "cube";
  RobotCommand cmd;
  cmd.duration_ns = p.duration - 12;
  FillTaskCommand(cmd, p, 12, 0, At(9), std::nullopt, res);
  ASSERT_EQ(cmd.samples.size(), 3u);
  EXPECT_EQ(cmd.samples[0].t_ns, 0);
  EXPECT_EQ(cmd.samples[0].pose.position.x(), 1.0);
  EXPECT_EQ(cmd.samples[1].t_ns, 3);  // the end of the dwell
  EXPECT_EQ(cmd.samples[2].t_ns, 13);
  EXPECT_EQ(cmd.samples[2].pose.position.x(), 2.0);
  ASSERT_EQ(cmd.gripper.size(), 1u);
  EXPECT_TRUE(cmd.gripper[0].close);
  EXPECT_EQ(cmd.gripper[0].t_ns, 3);
  EXPECT_EQ(cmd.gripper[0].after_sample, 0u);  // resting at the grasp sample already
  EXPECT_EQ(cmd.gripper[0].object, "cube");
  // From after the grasp: no gripper steps left.
  RobotCommand rest;
  FillTaskCommand(rest, p, 20, 1, At(9), ResourceIndex{2}, res);
  EXPECT_TRUE(rest.gripper.empty());
  EXPECT_EQ(rest.samples.front().pose.position.x(), 1.5);
}

TEST(ProcessContext, AbstractActionHoldsTheTcp) {
  TimedPath p;
  p.abstract = true;
  p.duration = 7;
  RobotCommand cmd;
  cmd.duration_ns = 7;
  FillTaskCommand(cmd, p, 0, 0, At(3), std::nullopt, {});
  ASSERT_EQ(cmd.samples.size(), 2u);
  EXPECT_EQ(cmd.samples[1].t_ns, 7);
  EXPECT_EQ(cmd.samples[1].pose.position.x(), 3.0);
}

TEST(ProcessContext, ClearActionForgetsPathProgressAndSavedPose) {
  ProcessContext c;
  c.path = ThreeSamples();
  c.progress = 12;
  c.next_tool = 1;
  c.saved_pose = At(1);
  c.stamp = 4;
  c.ClearAction();
  EXPECT_FALSE(c.path);
  EXPECT_EQ(c.progress, 0);
  EXPECT_EQ(c.next_tool, 0u);
  EXPECT_FALSE(c.saved_pose);
  EXPECT_EQ(c.stamp, 4u);  // the queue position is not the action's
}

TEST(ProcessContext, FramePosesAreFoundByExactRefInAnyInsertionOrder) {
  FramePoses f;
  f.Set("obj", At(1));
  f.Set("arm", At(2));
  f.Set("ob", At(3));
  EXPECT_EQ(f.size(), 3u);
  ASSERT_NE(f.Find("obj"), nullptr);
  EXPECT_EQ(f.Find("obj")->position.x(), 1.0);
  EXPECT_EQ(f.Find("arm")->position.x(), 2.0);
  EXPECT_EQ(f.Find("ob")->position.x(), 3.0);
  EXPECT_EQ(f.Find("o"), nullptr);
  EXPECT_EQ(f.Find("objs"), nullptr);
  EXPECT_FALSE(f.Contains("gripper"));
  f.Set("obj", At(4));  // replaced, not added
  EXPECT_EQ(f.size(), 3u);
  EXPECT_EQ(f.Find("obj")->position.x(), 4.0);
  *f.Find("arm") = At(5);
  EXPECT_EQ(f.Find("arm")->position.x(), 5.0);
  f.Release();
  EXPECT_EQ(f.size(), 0u);
  EXPECT_EQ(f.Find("obj"), nullptr);
}

TEST(ProcessContext, FramePoseStorageIsHandedOverWithItsRoom) {
  FramePoses f;
  f.Reserve(4);
  f.Set("obj", At(1));
  f.Set("arm", At(2));
  FramePoses::Storage storage = f.TakeStorage();
  EXPECT_EQ(f.size(), 0u);  // forgets every ref
  EXPECT_EQ(f.Find("obj"), nullptr);
  EXPECT_TRUE(storage.empty());
  EXPECT_GE(storage.capacity(), 4u);
  const auto* room = storage.data();
  FramePoses g;
  g.Set("old", At(9));
  g.Adopt(std::move(storage));
  EXPECT_EQ(g.size(), 0u);  // what it had is forgotten
  EXPECT_EQ(g.Find("old"), nullptr);
  g.Set("job", At(3));
  ASSERT_NE(g.Find("job"), nullptr);
  EXPECT_EQ(g.Find("job")->position.x(), 3.0);
  EXPECT_EQ(g.Find("job"), &room->second);  // in the room handed over
}

TEST(ProcessContext, RollbackDataIsAllocatedOnlyWhenUsedAndCopiesDeeply) {
  ProcessContext c;
  EXPECT_FALSE(c.rollback);
  EXPECT_FALSE(c.HasUnstable());
  EXPECT_FALSE(c.grasp_back());
  EXPECT_FALSE(c.held_at_start());
  c.rollback.get_or_create().grasp_back = std::make_pair(ResourceIndex{3}, At(1));
  c.rollback->unstable.emplace_back(ResourceIndex{3}, "tipped");
  ASSERT_TRUE(c.grasp_back());
  EXPECT_EQ(c.grasp_back()->first, 3u);
  EXPECT_TRUE(c.HasUnstable());
  ProcessContext copy = c;
  c.rollback->unstable.clear();
  c.path = ThreeSamples();
  EXPECT_FALSE(c.HasUnstable());
  EXPECT_TRUE(copy.HasUnstable());  // its own copy
  EXPECT_FALSE(copy.path);
  copy = c;
  ASSERT_TRUE(copy.path);
  EXPECT_EQ(copy.path->duration, 25);
}

// A process waits far longer than it runs: what it keeps meanwhile stays small.
TEST(ProcessContext, StaysSmall) {
  EXPECT_LE(sizeof(ProcessContext), 200u);
  EXPECT_LE(sizeof(TimedPath), 128u);
}

}  // namespace
}  // namespace robosched::engine
