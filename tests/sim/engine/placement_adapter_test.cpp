#include "robosched/sim/engine/placement_adapter.hpp"

#include <gtest/gtest.h>

#include "engine_fixture.hpp"

namespace robosched::engine {
namespace {

using testing::EngineFixture;

TEST(PlacementAdapter, WithoutAModelDepositsGoToTheGeometricTarget) {
  EngineFixture f;
  const PlacementAdapter adapter(f.scenario, nullptr, *f.kernel, *f.world);
  EXPECT_FALSE(adapter.enabled());
  EXPECT_FALSE(adapter.SurfaceOf(f.scenario.deploy_areas[0]));
  const DeployTarget t = adapter.ChooseSlot(f.a, {0, 1}, kNoProcess);
  EXPECT_EQ(t.slot, SlotKey(0, 1));
  EXPECT_EQ(t.pose.position, f.scenario.deploy_areas[0].SlotPose(1).position);
  EXPECT_FALSE(t.settled);
}

TEST(PlacementAdapter, TableAndSurfaceComeFromTheWorkcell) {
  EngineFixture f;
  const KeepPlacementModel keep;
  const PlacementAdapter adapter(f.scenario, &keep, *f.kernel, *f.world);
  ASSERT_TRUE(adapter.table().present);
  EXPECT_NEAR(adapter.table().top_z_m, 0.0, 1e-12);  // the default table's top
  ASSERT_TRUE(adapter.SurfaceOf(f.scenario.deploy_areas[0]));
  EXPECT_NEAR(*adapter.SurfaceOf(f.scenario.deploy_areas[0]), 0.0, 1e-12);
  DeployArea raised = f.scenario.deploy_areas[0];
  raised.surface_z_m = 0.3;
  EXPECT_EQ(adapter.SurfaceOf(raised), 0.3);
}

TEST(PlacementAdapter, WorldBodiesSkipTheReleasedObjectAndOpenContainers) {
  EngineFixture f;
  const PlacementAdapter adapter(f.scenario, nullptr, *f.kernel, *f.world);
  EXPECT_TRUE(PlacementAdapter::IsContainer(f.kernel->resources()[f.bin]));
  EXPECT_FALSE(PlacementAdapter::IsContainer(f.kernel->resources()[f.a]));
  const auto bodies = adapter.WorldBodies(f.a);
  // b, and the bin as a floor and four walls.
  ASSERT_EQ(bodies.size(), 6u);
  EXPECT_EQ(bodies[0].id, "b");
  EXPECT_FALSE(bodies[0].dynamic);
  EXPECT_EQ(bodies[1].id, "bin/floor");
  EXPECT_EQ(bodies[5].id, "bin/wall");
  f.world->SetPlace(f.b, Place::kGripper);
  EXPECT_EQ(adapter.WorldBodies(f.a).size(), 5u);
}

TEST(PlacementAdapter, ContainerUnderAPointInItsFootprint) {
  EngineFixture f;
  const PlacementAdapter adapter(f.scenario, nullptr, *f.kernel, *f.world);
  EXPECT_EQ(adapter.ContainerUnder(f.a, Eigen::Vector3d(0.62, 0.28, 0.03)), "bin");
  EXPECT_FALSE(adapter.ContainerUnder(f.a, Eigen::Vector3d(0.2, 0.28, 0.03)));
}

TEST(PlacementAdapter, KeepModelSettlesWhereReleased) {
  EngineFixture f;
  const KeepPlacementModel keep;
  const PlacementAdapter adapter(f.scenario, &keep, *f.kernel, *f.world);
  const Pose released{Eigen::Vector3d(0.3, -0.1, 0.02), Eigen::Quaterniond::Identity()};
  const PlacementResult r = adapter.SettleRelease(f.a, released);
  EXPECT_TRUE(r.stable());
  EXPECT_NEAR((r.settled.position - released.position).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace robosched::engine
