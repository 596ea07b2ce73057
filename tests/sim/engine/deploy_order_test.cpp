// Which deploy slot a deposit takes (scenario `deploy`): fixed_row keeps the first free slot in
// area and slot order; nearest_free takes the free slot of any area with the least path cost
// from the TCP (plus the move on to where the switch goes next). The costs are worked by hand
// with the straight-line model at 0.1 m/s and 1 rad/s: a move takes max(|dp| / 0.1, |dtheta|).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "robosched/sim/engine/placement_adapter.hpp"
#include "robosched/sim/engine/workcell_state.hpp"
#include "support/resource_builders.hpp"

namespace robosched::engine {
namespace {

using testing::Object;
using testing::Robot;

Pose At(double x, double y, double z) {
  return Pose{Eigen::Vector3d(x, y, z), Eigen::Quaterniond::Identity()};
}

DeployArea Area(const std::string& id, const Pose& pose, int stack) {
  DeployArea a;
  a.id = id;
  a.pose = pose;
  a.slots = 2;
  a.pitch_m = 0.1;
  a.stack = stack;
  return a;
}

/// Two rows of two slots 0.8 m apart: "west" from (0.4, -0.4) and "east" from (0.4, 0.4), both
/// along +x at z = 0.02; 4 cm cubes "a", "b", "c", "d", "e" in the scene.
struct TwoAreas {
  Scenario scenario;
  std::unique_ptr<Kernel> kernel;
  std::unique_ptr<WorkcellState> world;
  const StraightLineMotionModel motion{[] {
    RobotLimits l;  // 0.1 m/s, 1 rad/s, no grasp or release time
    l.linear_speed_m_per_s = 0.1;
    l.angular_speed_rad_per_s = 1.0;
    return l;
  }()};
  std::vector<ResourceIndex> cubes;

  explicit TwoAreas(DeployPolicy policy, int stack = 1, const Pose& west = At(0.4, -0.4, 0.02),
                    const Pose& east = At(0.4, 0.4, 0.02)) {
    scenario.deploy = policy;
    scenario.deploy_areas = {Area("west", west, stack), Area("east", east, stack)};
    kernel = std::make_unique<Kernel>(std::vector<BehaviorEntry>{},
                                      std::vector<Resource>{Robot("arm"), Robot("gripper")});
    world = std::make_unique<WorkcellState>(scenario, *kernel);
    for (const char* id : {"a", "b", "c", "d", "e"}) {
      Resource r = Object(id, "cube", "red");
      r.size_m = Eigen::Vector3d::Constant(0.04);
      r.pose.position = Eigen::Vector3d(0.2, 0.0, 0.02);
      cubes.push_back(kernel->AddResource(r));
      world->SetPlace(cubes.back(), Place::kScene);
    }
  }

  /// Process `p` deposits cube `i` in `slot` (its pose is the slot's geometric target).
  void Fill(std::size_t i, ProcessId p, SlotKey slot) {
    world->Grasp(cubes[i], p, Pose::Identity());
    kernel->SetResourcePose(cubes[i], world->GeometricTarget(cubes[i], slot, std::nullopt));
    world->DepositHeld(slot);
  }

  /// The order for a deposit of cube "a" (held for process 9, the grasp offset the identity) with
  /// the TCP at `tcp`, for a switch to `to`.
  std::vector<SlotKey> Order(const Pose& tcp, const std::optional<Pose>& onward = std::nullopt,
                             ProcessId to = kNoProcess) {
    world->Grasp(cubes[0], 9, Pose::Identity());
    world->set_tcp(tcp);
    const auto out =
        world->DepositOrder(to, motion, onward, [](const DeployArea&) { return std::nullopt; });
    world->Release();
    world->SetPlace(cubes[0], Place::kScene);
    return out;
  }
};

using Slots = std::vector<SlotKey>;

TEST(DeployOrder, FixedRowIsTheSlotOrderWhereverTheTcpIs) {
  TwoAreas f(DeployPolicy::kFixedRow);
  const Slots row = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  EXPECT_EQ(f.Order(At(0.47, 0.30, 0.10)), row);
  EXPECT_EQ(f.Order(At(0.47, -0.30, 0.10)), row);
  EXPECT_EQ(f.Order(At(0.47, 0.30, 0.10), At(0.5, 0.45, 0.1)), row);
}

TEST(DeployOrder, NearestFreeTakesTheSecondAreaWhenTheTcpIsNearIt) {
  TwoAreas f(DeployPolicy::kNearestFree);
  // TCP at (0.47, 0.30, 0.10): east[1] at (0.5, 0.4, 0.02) is sqrt(0.03^2 + 0.1^2 + 0.08^2) =
  // 0.1315 m away (1.315 s), east[0] at (0.4, 0.4) 0.1459 m; west[1] 0.7051 m, west[0] 0.7081 m.
  EXPECT_EQ(f.Order(At(0.47, 0.30, 0.10)), (Slots{{1, 1}, {1, 0}, {0, 1}, {0, 0}}));
  // Mirrored: the west row first.
  EXPECT_EQ(f.Order(At(0.47, -0.30, 0.10)), (Slots{{0, 1}, {0, 0}, {1, 1}, {1, 0}}));
  // The chosen slot is the first of the order with room.
  EXPECT_EQ(f.world->FirstWithRoom(f.Order(At(0.47, 0.30, 0.10)), kNoProcess), SlotKey(1, 1));
}

TEST(DeployOrder, EqualCostsGoByAreaThenSlot) {
  TwoAreas f(DeployPolicy::kNearestFree);
  // (0.45, 0.30, 0.10) is as far from east[0] as from east[1] (0.1375 m): slot order.
  EXPECT_EQ(f.Order(At(0.45, 0.30, 0.10)).front(), SlotKey(1, 0));
  // (0.40, 0, 0.10) is 0.4079 m from west[0] and from east[0]: area order.
  EXPECT_EQ(f.Order(At(0.40, 0.0, 0.10)), (Slots{{0, 0}, {1, 0}, {0, 1}, {1, 1}}));
}

TEST(DeployOrder, TheMoveOnToTheNextPoseCounts) {
  TwoAreas f(DeployPolicy::kNearestFree);
  // From (0.40, 0, 0.10) on to (0.50, 0.45, 0.10): via east[1] 0.4200 + 0.0943 = 0.5143 m, via
  // east[0] 0.4079 + 0.1375 = 0.5454 m, via west[0] 0.4079 + 0.8596 m.
  EXPECT_EQ(f.Order(At(0.40, 0.0, 0.10), At(0.50, 0.45, 0.10)),
            (Slots{{1, 1}, {1, 0}, {0, 0}, {0, 1}}));
  // On to the west side instead: west[0] (0.4079 + 0.0943 m) before west[1].
  EXPECT_EQ(f.Order(At(0.40, 0.0, 0.10), At(0.40, -0.45, 0.10)).front(), SlotKey(0, 0));
}

TEST(DeployOrder, TheRotationToATurnedAreaCounts) {
  // west from (0.4, -0.05) along +x; east from (0.4, 0.2) turned 90 deg about z, so its slot 1 is
  // at (0.4, 0.3). TCP at (0.4, 0.08, 0.1), pointing as the world: east[0] is 0.1442 m away
  // (1.442 s) but the drop turns the TCP by pi/2 (1.571 s); west[0] is 0.1526 m away (1.526 s),
  // west[1] 0.1825 m, east[1] 0.2341 m.
  const Pose turned{Eigen::Vector3d(0.4, 0.2, 0.02),
                    Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))};
  TwoAreas f(DeployPolicy::kNearestFree, 1, At(0.4, -0.05, 0.02), turned);
  EXPECT_NEAR(f.scenario.deploy_areas[1].SlotPose(1).position.x(), 0.4, 1e-12);
  EXPECT_NEAR(f.scenario.deploy_areas[1].SlotPose(1).position.y(), 0.3, 1e-12);
  EXPECT_EQ(f.Order(At(0.4, 0.08, 0.1)), (Slots{{0, 0}, {1, 0}, {0, 1}, {1, 1}}));
  // The same row not turned: east[0] is the nearest.
  TwoAreas g(DeployPolicy::kNearestFree, 1, At(0.4, -0.05, 0.02), At(0.4, 0.2, 0.02));
  EXPECT_EQ(g.Order(At(0.4, 0.08, 0.1)).front(), SlotKey(1, 0));
}

TEST(DeployOrder, FullAreasAreSkipped) {
  TwoAreas f(DeployPolicy::kNearestFree);
  f.Fill(1, 1, {1, 0});
  f.Fill(2, 2, {1, 1});
  // East is full (stack 1): the nearest of the west row, the full slots last in slot order.
  const Slots order = f.Order(At(0.47, 0.30, 0.10));
  EXPECT_EQ(order, (Slots{{0, 1}, {0, 0}, {1, 0}, {1, 1}}));
  EXPECT_EQ(f.world->FirstWithRoom(order, kNoProcess), SlotKey(0, 1));
  f.Fill(3, 3, {0, 0});
  f.Fill(4, 4, {0, 1});
  EXPECT_FALSE(f.world->FirstWithRoom(f.Order(At(0.47, 0.30, 0.10)), kNoProcess));
}

TEST(DeployOrder, EmptySlotsBeforeStackingThenTheNearestWithRoom) {
  TwoAreas f(DeployPolicy::kNearestFree, /*stack=*/2);
  f.Fill(1, 1, {1, 0});
  f.Fill(2, 2, {1, 1});
  // East holds one cube per slot: the empty west slots come first, nearest first.
  EXPECT_EQ(f.Order(At(0.47, 0.30, 0.10)), (Slots{{0, 1}, {0, 0}, {1, 1}, {1, 0}}));
  f.Fill(3, 3, {0, 0});
  f.Fill(4, 4, {0, 1});
  // Every slot holds one: on top of the nearest, east[1] (the drop is 4 cm higher there).
  EXPECT_EQ(f.Order(At(0.47, 0.30, 0.10)).front(), SlotKey(1, 1));
  // For a switch to process 2, whose cube in east[1] is about to be regrasped: not there.
  const Slots to2 = f.Order(At(0.47, 0.30, 0.10), std::nullopt, 2);
  EXPECT_EQ(to2.front(), SlotKey(1, 0));
  EXPECT_EQ(to2.back(), SlotKey(1, 1));
}

TEST(DeployOrder, WithPhysicsTheSlotsAreOfferedInTheSameOrder) {
  TwoAreas f(DeployPolicy::kNearestFree);
  const KeepPlacementModel keep;  // every release rests where it is: the first slot offered wins
  const PlacementAdapter physics(f.scenario, &keep, *f.kernel, *f.world);
  const Slots order = f.Order(At(0.47, 0.30, 0.10));
  const DeployTarget t = physics.ChooseSlot(f.cubes[0], order.front(), kNoProcess, order);
  EXPECT_EQ(t.slot, SlotKey(1, 1));
  ASSERT_TRUE(t.settled);
  // On the table top (z = 0) with the cube's lowest point: centre 2 cm up, at east[1].
  EXPECT_NEAR(t.pose.position.x(), 0.5, 1e-12);
  EXPECT_NEAR(t.pose.position.y(), 0.4, 1e-12);
  EXPECT_NEAR(t.pose.position.z(), 0.02, 1e-12);
  // The three-argument form keeps the fixed order.
  EXPECT_EQ(physics.ChooseSlot(f.cubes[0], {0, 0}, kNoProcess).slot, SlotKey(0, 0));
}

TEST(DeployOrder, NamesOfThePolicy) {
  for (const DeployPolicy v : {DeployPolicy::kFixedRow, DeployPolicy::kNearestFree})
    EXPECT_EQ(DeployPolicyNamed(ToString(v)), v);
  EXPECT_STREQ(ToString(DeployPolicy::kNearestFree), "nearest_free");
  EXPECT_STREQ(ToString(DeployPolicy::kFixedRow), "fixed_row");
  EXPECT_FALSE(DeployPolicyNamed("nearest"));
  EXPECT_FALSE(DeployPolicyNamed("Fixed_Row"));
}

}  // namespace
}  // namespace robosched::engine
