#include "robosched/sim/engine/workcell_state.hpp"

#include <gtest/gtest.h>

#include "engine_fixture.hpp"

namespace robosched::engine {
namespace {

using testing::EngineFixture;

TEST(WorkcellState, GraspAndReleaseTrackTheGripper) {
  EngineFixture f;
  WorkcellState& w = *f.world;
  EXPECT_FALSE(w.held());
  EXPECT_EQ(w.tcp().position, f.scenario.home.position);
  const Pose offset{Eigen::Vector3d(0, 0, -0.05), Eigen::Quaterniond::Identity()};
  w.Grasp(f.a, 3, offset);
  EXPECT_EQ(w.place(f.a), Place::kGripper);
  EXPECT_TRUE(w.Holds(3));
  EXPECT_FALSE(w.Holds(2));
  EXPECT_EQ(w.grasp_offset().position, offset.position);
  EXPECT_EQ(w.Release(), f.a);
  EXPECT_FALSE(w.held());
  EXPECT_EQ(w.held_by(), kNoProcess);
  EXPECT_EQ(w.place(f.a), Place::kGripper);  // the caller says where it went
}

TEST(WorkcellState, WorldListsSceneAndDeployedObjectsOnly) {
  EngineFixture f;
  f.world->SetPlace(f.b, Place::kUnknown);
  const auto world = f.world->World();
  ASSERT_EQ(world.size(), 2u);
  EXPECT_EQ(world[0].id, "a");
  EXPECT_EQ(world[1].id, "bin");
  EXPECT_EQ(f.world->place(99), Place::kAbsent);
  EXPECT_EQ(f.world->Whereabouts(f.b).rfind("b: unknown, needs perception", 0), 0u);
  EXPECT_EQ(f.world->Whereabouts(f.a), "a: in the scene at (0.4000, 0.1000, 0.0200) m");
}

TEST(WorkcellState, DepositsFillEmptySlotsFirstThenStack) {
  EngineFixture f;
  WorkcellState& w = *f.world;
  EXPECT_EQ(w.FreeSlot(), SlotKey(0, 0));
  w.Grasp(f.a, 0, Pose::Identity());
  w.DepositHeld({0, 0});
  EXPECT_FALSE(w.held());
  EXPECT_EQ(w.place(f.a), Place::kDeployed);
  ASSERT_NE(w.deposit(0), nullptr);
  EXPECT_EQ(w.deposit(0)->object, f.a);
  EXPECT_EQ(w.deposit(1), nullptr);
  // Empty slots first, then slots with room on top.
  EXPECT_EQ(w.SlotOrder(kNoProcess), (std::vector<SlotKey>{{0, 1}, {0, 0}}));
  w.Grasp(f.b, 1, Pose::Identity());
  w.DepositHeld({0, 1});
  EXPECT_EQ(w.FreeSlot(), SlotKey(0, 0));  // both hold one: stacking on the first
  // The slot of the deposit about to be regrasped has no room for the incoming switch.
  EXPECT_FALSE(w.HasRoom({0, 0}, 0));
  EXPECT_EQ(w.FreeSlot(0), SlotKey(0, 1));
  const Deposit d = w.TakeDeposit(0);
  EXPECT_EQ(d.object, f.a);
  EXPECT_TRUE(w.stack({0, 0}).empty());
  EXPECT_EQ(w.deposit(0), nullptr);
}

TEST(WorkcellState, AnObjectUnderAnotherIsBuried) {
  EngineFixture f;
  WorkcellState& w = *f.world;
  w.Grasp(f.a, 0, Pose::Identity());
  w.DepositHeld({0, 0});
  EXPECT_FALSE(w.Buried(0));
  w.Grasp(f.b, 1, Pose::Identity());
  w.DepositHeld({0, 0});
  EXPECT_TRUE(w.Buried(0));
  EXPECT_FALSE(w.Buried(1));
  EXPECT_EQ(w.stack({0, 0}), (std::vector<ResourceIndex>{f.a, f.b}));
  EXPECT_FALSE(w.HasRoom({0, 0}, kNoProcess));  // stack of two is full
}

TEST(WorkcellState, GeometricTargetRestsOnSurfaceOrTopOccupant) {
  EngineFixture f;
  WorkcellState& w = *f.world;
  const Pose slot1 = f.scenario.deploy_areas[0].SlotPose(1);
  EXPECT_EQ(w.GeometricTarget(f.a, {0, 1}, std::nullopt).position, slot1.position);
  // On a surface at z = 0.1: the cube's centre 2 cm above it.
  EXPECT_NEAR(w.GeometricTarget(f.a, {0, 1}, 0.1).position.z(), 0.12, 1e-12);
  // Stacked on b (centre z = 0.02, top 0.04): a's centre at 0.06.
  w.Grasp(f.b, 0, Pose::Identity());
  w.DepositHeld({0, 1});
  const Pose on_top = w.GeometricTarget(f.a, {0, 1}, std::nullopt);
  EXPECT_NEAR(on_top.position.z(), 0.06, 1e-12);
  EXPECT_NEAR(on_top.position.x(), slot1.position.x(), 1e-12);
}

}  // namespace
}  // namespace robosched::engine
