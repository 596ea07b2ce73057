#include "robosched/sim/placement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace robosched {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

PhysicsBody BoxBody(const std::string& id, const Eigen::Vector3d& extents, const Pose& pose) {
  PhysicsBody b;
  b.id = id;
  b.shape = Shape::Box(extents);
  b.pose = pose;
  return b;
}

Pose At(double x, double y, double z) {
  Pose p;
  p.position = Eigen::Vector3d(x, y, z);
  return p;
}

Pose Lifted(Pose p, double dz) {
  p.position.z() += dz;
  return p;
}

/// A 5 cm cube released flat `gap` above its resting pose on the table at (0.4, 0.1).
PlacementRequest CubeOnTable(double gap) {
  PlacementRequest r;
  r.target = At(0.4, 0.1, 0.025);
  r.object = BoxBody("cube", {0.05, 0.05, 0.05}, Lifted(r.target, gap));
  return r;
}

void ExpectSameBits(const Pose& a, const Pose& b) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.position[i], b.position[i]) << "position " << i;
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(a.orientation.coeffs()[i], b.orientation.coeffs()[i]) << "quaternion " << i;
}

std::string ErrorOf(const PlacementRequest& r) {
  try {
    BulletPlacementModel().Settle(r);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(KeepPlacementModelTest, KeepsTheReleasedPoseAndIsStable) {
  PlacementRequest r = CubeOnTable(0.003);
  r.world.push_back(BoxBody("other", {0.05, 0.05, 0.05}, At(0.6, 0.0, 0.025)));
  const PlacementResult res = KeepPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable());
  EXPECT_EQ(res.steps, 0);
  ExpectSameBits(res.settled, r.object.pose);
  ASSERT_EQ(res.world_poses.size(), 1u);
  ExpectSameBits(res.world_poses[0], r.world[0].pose);
}

TEST(BulletPlacementModelTest, FlatBoxSettlesOnItsTarget) {
  const PlacementRequest r = CubeOnTable(0.004);
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_LT(TranslationDistance(res.settled, r.target), 0.001);
  EXPECT_LT(RotationDistance(res.settled, r.target), 1.0 * kDeg);
  EXPECT_GT(res.steps, 0);
  EXPECT_GT(res.settle_time_s, 0.0);
  EXPECT_LT(res.settle_time_s, BulletPlacementOptions{}.time_limit_s);
  EXPECT_TRUE(res.reason.empty());
}

TEST(BulletPlacementModelTest, YawedBoxKeepsItsYaw) {
  PlacementRequest r = CubeOnTable(0.003);
  r.target.orientation = YawRotation(0.5);
  r.object.pose.orientation = r.target.orientation;
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_LT(RotationDistance(res.settled, r.target), 1.0 * kDeg);
}

TEST(BulletPlacementModelTest, TallBoxReleasedOnAnEdgeTopples) {
  PlacementRequest r;
  r.target = At(0.4, 0.0, 0.10);
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(30.0 * kDeg, Eigen::Vector3d::UnitX()));
  Pose release;
  release.orientation = tilt;
  release.position = Eigen::Vector3d(0.4, 0.0, 0.0);
  r.object = BoxBody("tall", {0.04, 0.04, 0.20}, release);
  // Rest the lowest edge 2 mm above the table.
  r.object.pose.position.z() = 0.002 - ShapeZRange(r.object.shape, release).first;
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_FALSE(res.stable());
  EXPECT_EQ(res.outcome, PlacementOutcome::kToppled) << res.reason;
  EXPECT_GT(res.tilt_rad, 60.0 * kDeg);
  EXPECT_NE(res.reason.find("tilted"), std::string::npos) << res.reason;
  // It lies on its side on the table.
  EXPECT_NEAR(res.settled.position.z(), 0.02, 0.003);
}

TEST(BulletPlacementModelTest, BoxHalfOverTheEdgeFallsOff) {
  PlacementRequest r;
  r.table.center_xy_m = {0.0, 0.0};
  r.table.size_xy_m = {1.0, 1.0};   // Edge at x = 0.5.
  r.target = At(0.51, 0.0, 0.025);  // Centre 1 cm beyond the edge.
  r.object = BoxBody("cube", {0.05, 0.05, 0.05}, Lifted(r.target, 0.002));
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_EQ(res.outcome, PlacementOutcome::kFellOff) << res.reason;
  EXPECT_NE(res.reason.find("below the table"), std::string::npos) << res.reason;
  EXPECT_LT(ShapeZRange(r.object.shape, res.settled).first, 0.0);
}

TEST(BulletPlacementModelTest, BoxMostlyOnTheTableStays) {
  PlacementRequest r;
  r.table.center_xy_m = {0.0, 0.0};
  r.table.size_xy_m = {1.0, 1.0};
  r.target = At(0.49, 0.0, 0.025);  // 1.5 cm overhang, centre of mass over the table.
  r.object = BoxBody("cube", {0.05, 0.05, 0.05}, Lifted(r.target, 0.002));
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
}

TEST(BulletPlacementModelTest, TwoBoxesStackedStayStacked) {
  PlacementRequest r;
  PhysicsBody lower = BoxBody("lower", {0.05, 0.05, 0.05}, At(0.3, 0.0, 0.025));
  lower.dynamic = true;
  r.world.push_back(lower);
  r.target = At(0.3, 0.0, 0.075);
  r.object = BoxBody("upper", {0.05, 0.05, 0.05}, Lifted(r.target, 0.003));
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_LT(TranslationDistance(res.settled, r.target), 0.001);
  ASSERT_EQ(res.world_poses.size(), 1u);
  EXPECT_LT(TranslationDistance(res.world_poses[0], lower.pose), 0.001);
  EXPECT_LT(RotationDistance(res.world_poses[0], lower.pose), 1.0 * kDeg);
}

TEST(BulletPlacementModelTest, BoxOffItsDeployBoxSupportFallsOff) {
  PlacementRequest r;
  r.world.push_back(BoxBody("deploy_box", {0.1, 0.1, 0.1}, At(0.3, 0.0, 0.05)));
  r.target = At(0.37, 0.0, 0.125);  // Centre 2 cm beyond the support's edge.
  r.object = BoxBody("cube", {0.05, 0.05, 0.05}, Lifted(r.target, 0.002));
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_FALSE(res.stable());
  EXPECT_TRUE(res.outcome == PlacementOutcome::kFellOff ||
              res.outcome == PlacementOutcome::kToppled)
      << ToString(res.outcome) << ": " << res.reason;
  EXPECT_LT(res.settled.position.z(), 0.1);
}

TEST(BulletPlacementModelTest, UprightCylinderSettlesStably) {
  PlacementRequest r;
  r.target = At(0.55, 0.02, 0.03);
  r.object.id = "cylinder";
  r.object.shape = Shape::Cylinder(0.03, 0.06);
  r.object.pose = Lifted(r.target, 0.003);
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_LT(TranslationDistance(res.settled, r.target), 0.001);
  EXPECT_LT(res.tilt_rad, 1.0 * kDeg);
}

TEST(BulletPlacementModelTest, SphereAndConvexMeshSettle) {
  PlacementRequest r;
  r.target = At(0.5, 0.0, 0.02);
  r.object.shape = Shape::Sphere(0.02);
  r.object.pose = Lifted(r.target, 0.002);
  PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_NEAR(res.settled.position.z(), 0.02, 0.001);

  // A square pyramid, base 5 cm, 4 cm tall, frame at the base centre's height + 1 cm.
  r.object.shape = Shape::ConvexMesh({{-0.025, -0.025, -0.01},
                                      {0.025, -0.025, -0.01},
                                      {0.025, 0.025, -0.01},
                                      {-0.025, 0.025, -0.01},
                                      {0.0, 0.0, 0.03}});
  r.target = At(0.5, 0.0, 0.01);
  r.object.pose = Lifted(r.target, 0.002);
  res = BulletPlacementModel().Settle(r);
  EXPECT_TRUE(res.stable()) << res.reason;
  EXPECT_NEAR(res.settled.position.z(), 0.01, 0.002);  // Hull margin inflates it slightly.
}

TEST(BulletPlacementModelTest, RestingAwayFromTheTargetIsReportedAsSlid) {
  PlacementRequest r = CubeOnTable(0.002);
  r.target.position.x() += 0.02;  // Released 2 cm beside where it was meant to go.
  const PlacementResult res = BulletPlacementModel().Settle(r);
  EXPECT_EQ(res.outcome, PlacementOutcome::kSlid) << res.reason;
  EXPECT_NEAR(res.slide_m, 0.02, 0.001);
  EXPECT_NE(res.reason.find("slid 0.02"), std::string::npos) << res.reason;
}

TEST(BulletPlacementModelTest, StillFallingAtTheTimeLimitIsNotSettled) {
  BulletPlacementOptions o;
  o.time_limit_s = 0.02;
  o.max_drop_m = 1.0;
  PlacementRequest r = CubeOnTable(0.05);
  r.target = r.object.pose;  // Judged against the release pose: only the motion fails.
  const PlacementResult res = BulletPlacementModel(o).Settle(r);
  EXPECT_EQ(res.outcome, PlacementOutcome::kNotSettled) << res.reason;
  EXPECT_EQ(res.steps, 5);  // ceil(0.02 s * 240 / s).
}

TEST(BulletPlacementModelTest, SameInputsGiveBitIdenticalPoses) {
  PlacementRequest r;
  PhysicsBody lower = BoxBody("lower", {0.05, 0.05, 0.05}, At(0.3, 0.0, 0.025));
  lower.dynamic = true;
  r.world.push_back(lower);
  r.world.push_back(BoxBody("static", {0.05, 0.05, 0.05}, At(0.36, 0.0, 0.025)));
  r.target = At(0.305, 0.002, 0.075);
  r.object = BoxBody("upper", {0.05, 0.05, 0.05}, Lifted(r.target, 0.004));
  r.object.pose.orientation = YawRotation(0.3);
  const BulletPlacementModel model;
  const PlacementResult a = model.Settle(r);
  const PlacementResult b = model.Settle(r);
  const PlacementResult c = BulletPlacementModel().Settle(r);
  ExpectSameBits(a.settled, b.settled);
  ExpectSameBits(a.settled, c.settled);
  ASSERT_EQ(a.world_poses.size(), c.world_poses.size());
  for (std::size_t i = 0; i < a.world_poses.size(); ++i)
    ExpectSameBits(a.world_poses[i], c.world_poses[i]);
  EXPECT_EQ(a.steps, c.steps);
  EXPECT_EQ(a.settle_time_s, c.settle_time_s);
  EXPECT_EQ(a.outcome, c.outcome);
  EXPECT_EQ(a.reason, c.reason);
}

TEST(BulletPlacementModelTest, BadInputNamesTheField) {
  PlacementRequest r = CubeOnTable(0.002);
  r.object.shape.box_extents_m.y() = 0.0;
  EXPECT_NE(ErrorOf(r).find("object.shape.box_extents_m.y"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.object.shape = Shape::Cylinder(-0.01, 0.05);
  EXPECT_NE(ErrorOf(r).find("object.shape.radius_m"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.object.mass_kg = 0.0;
  EXPECT_NE(ErrorOf(r).find("object.mass_kg"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.object.pose.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf(r).find("object.pose.position"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.target.orientation.w() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf(r).find("target.orientation"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  PhysicsBody other = BoxBody("crate", {0.1, 0.1, 0.1}, At(0.0, 0.0, 0.05));
  other.dynamic = true;
  other.mass_kg = -1.0;
  r.world.push_back(other);
  EXPECT_NE(ErrorOf(r).find("world[0] ('crate').mass_kg"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.object.restitution = 1.5;
  EXPECT_NE(ErrorOf(r).find("object.restitution"), std::string::npos) << ErrorOf(r);

  r = CubeOnTable(0.002);
  r.object.shape = Shape::ConvexMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
  EXPECT_NE(ErrorOf(r).find("object.shape.vertices_m"), std::string::npos) << ErrorOf(r);

  // The keep model checks its input too.
  r = CubeOnTable(0.002);
  r.object.mass_kg = -2.0;
  EXPECT_THROW(KeepPlacementModel().Settle(r), std::invalid_argument);

  BulletPlacementOptions o;
  o.time_step_s = 0.0;
  EXPECT_THROW(BulletPlacementModel{o}, std::invalid_argument);
}

// --- Deploy-slot chooser -----------------------------------------------------------------

DeployRequest ThreeSlots() {
  DeployRequest d;
  for (int i = 0; i < 3; ++i) {
    DeploySlot s;
    s.pose = At(0.25 + 0.08 * i, -0.05, 0.025);
    d.slots.push_back(s);
  }
  d.object = BoxBody("held", {0.05, 0.05, 0.05}, Pose{});
  return d;
}

TEST(ChooseDeploySlotTest, EmptySlotsGiveTheFirst) {
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), ThreeSlots());
  ASSERT_TRUE(c.found) << c.reason;
  EXPECT_EQ(c.slot, 0);
  EXPECT_EQ(c.level, 0);
  EXPECT_TRUE(c.placement.stable());
  EXPECT_LT(TranslationDistance(c.placement.settled, At(0.25, -0.05, 0.025)), 0.001);
}

TEST(ChooseDeploySlotTest, SkipsAnOccupiedSlot) {
  DeployRequest d = ThreeSlots();
  d.slots[0].occupants.push_back(BoxBody("c0", {0.05, 0.05, 0.05}, d.slots[0].pose));
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), d);
  ASSERT_TRUE(c.found) << c.reason;
  EXPECT_EQ(c.slot, 1);
  EXPECT_EQ(c.level, 0);
  ExpectSameBits(c.target, d.slots[1].pose);
}

TEST(ChooseDeploySlotTest, StacksWhenTheSlotAllowsIt) {
  DeployRequest d = ThreeSlots();
  d.slots[0].max_stack = 2;
  PhysicsBody lower = BoxBody("c0", {0.05, 0.05, 0.05}, d.slots[0].pose);
  lower.dynamic = true;
  d.slots[0].occupants.push_back(lower);
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), d);
  ASSERT_TRUE(c.found) << c.reason;
  EXPECT_EQ(c.slot, 0);
  EXPECT_EQ(c.level, 1);
  EXPECT_NEAR(c.target.position.z(), 0.075, 1e-12);
  EXPECT_LT(TranslationDistance(c.placement.settled, c.target), 0.001);

  // Full at two: the next object goes to slot 1.
  d.slots[0].occupants.push_back(BoxBody("c1", {0.05, 0.05, 0.05}, c.target));
  const DeployChoice next = ChooseDeploySlot(BulletPlacementModel(), d);
  ASSERT_TRUE(next.found) << next.reason;
  EXPECT_EQ(next.slot, 1);
}

TEST(ChooseDeploySlotTest, SkipsASlotWhereTheObjectWouldNotRestStably) {
  DeployRequest d = ThreeSlots();
  d.slots[0].max_stack = 2;
  // A sphere in slot 0: a cube stacked on it rolls off.
  PhysicsBody ball;
  ball.id = "ball";
  ball.shape = Shape::Sphere(0.025);
  ball.pose = d.slots[0].pose;
  ball.pose.position.x() += 0.01;  // Not exactly under the stacked cube.
  ball.dynamic = true;
  d.slots[0].occupants.push_back(ball);
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), d);
  ASSERT_TRUE(c.found) << c.reason;
  EXPECT_EQ(c.slot, 1);
}

TEST(ChooseDeploySlotTest, ReportsNoStableSlot) {
  DeployRequest d = ThreeSlots();
  for (auto& s : d.slots) s.occupants.push_back(BoxBody("x", {0.05, 0.05, 0.05}, s.pose));
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), d);
  EXPECT_FALSE(c.found);
  EXPECT_EQ(c.slot, -1);
  EXPECT_EQ(c.reason.rfind("no stable slot", 0), 0u) << c.reason;
  EXPECT_NE(c.reason.find("slot 2 full (1/1)"), std::string::npos) << c.reason;

  DeployRequest empty;
  empty.object = d.object;
  const DeployChoice none = ChooseDeploySlot(KeepPlacementModel(), empty);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.reason, "no stable slot: no slots");
}

TEST(ChooseDeploySlotTest, SurfaceHeightRaisesTheBottomObject) {
  DeployRequest d = ThreeSlots();
  d.object.shape = Shape::Cylinder(0.03, 0.06);
  d.slots[0].surface_z_m = 0.0;
  const DeployChoice c = ChooseDeploySlot(BulletPlacementModel(), d);
  ASSERT_TRUE(c.found) << c.reason;
  EXPECT_NEAR(c.target.position.z(), 0.03, 1e-12);
}

TEST(ChooseDeploySlotTest, KeepModelTakesTheFirstFreeSlot) {
  DeployRequest d = ThreeSlots();
  d.slots[0].occupants.push_back(BoxBody("c0", {0.05, 0.05, 0.05}, d.slots[0].pose));
  d.slots[1].max_stack = 3;
  d.slots[1].occupants.push_back(BoxBody("c1", {0.05, 0.05, 0.05}, d.slots[1].pose));
  const DeployChoice c = ChooseDeploySlot(KeepPlacementModel(), d);
  ASSERT_TRUE(c.found);
  EXPECT_EQ(c.slot, 1);
  EXPECT_EQ(c.level, 1);
}

TEST(ChooseDeploySlotTest, BadInputNamesTheField) {
  DeployRequest d = ThreeSlots();
  d.slots[1].max_stack = 0;
  EXPECT_THROW(
      {
        try {
          ChooseDeploySlot(KeepPlacementModel(), d);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("slots[1].max_stack"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  d = ThreeSlots();
  d.slots[2].occupants.push_back(BoxBody("bad", {0.05, -0.05, 0.05}, d.slots[2].pose));
  try {
    ChooseDeploySlot(KeepPlacementModel(), d);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slots[2].occupants[0] ('bad').shape.box_extents_m.y"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosched
