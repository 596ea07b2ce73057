#include "robosched/sim/engine/motion_recorder.hpp"

#include <gtest/gtest.h>

#include "engine_fixture.hpp"

namespace robosched::engine {
namespace {

using testing::EngineFixture;

Pose At(double x) { return Pose{Eigen::Vector3d(x, 0, 0.3), Eigen::Quaterniond::Identity()}; }

TEST(MotionRecorder, AMoveRecordsTheWorldAndTheGripperAsTheyAre) {
  EngineFixture f;
  MotionRecorder rec(*f.kernel, *f.world);
  const Pose offset{Eigen::Vector3d(0, 0, -0.1), Eigen::Quaterniond::Identity()};
  f.world->Grasp(f.a, kNoProcess, offset);
  PlannedMove deploy{MotionKind::kDeploy,
                     kNoProcess,
                     At(0),
                     At(1),
                     SimTime::Seconds(1),
                     SimTime::Seconds(10),
                     SimTime::Seconds(2),
                     PlannedMove::Tool{false, "a", offset},
                     {"b"}};
  rec.OnMove(deploy, SimTime::Seconds(100));
  const auto motions = rec.Take();
  ASSERT_EQ(motions.size(), 1u);
  const MotionRecord& m = motions[0];
  EXPECT_EQ(m.kind, MotionKind::kDeploy);
  EXPECT_EQ(m.start, SimTime::Seconds(101));
  EXPECT_EQ(m.end, SimTime::Seconds(113));
  EXPECT_EQ(m.times, (std::vector<SimTime>{SimTime::Seconds(101), SimTime::Seconds(111)}));
  EXPECT_EQ(m.held, "a");
  EXPECT_EQ(m.contacts, std::vector<std::string>{"b"});
  ASSERT_EQ(m.world.size(), 2u);  // b and the bin; a is in the gripper
  EXPECT_EQ(m.world[0].id, "b");
  ASSERT_EQ(m.tools.size(), 1u);
  EXPECT_EQ(m.tools[0].time, SimTime::Seconds(113));
  EXPECT_EQ(m.tools[0].after_pose, 1u);
  EXPECT_FALSE(m.tools[0].close);
}

TEST(MotionRecorder, ToolEventsOutsideATaskPieceAreIgnored) {
  EngineFixture f;
  MotionRecorder rec(*f.kernel, *f.world);
  rec.OnTool(5, true, "a");
  TimedPath p;
  p.abstract = true;
  rec.OnTaskEnd(kNoProcess, p, 5, At(0));
  EXPECT_TRUE(rec.Take().empty());
}

}  // namespace
}  // namespace robosched::engine
