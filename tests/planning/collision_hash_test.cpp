#include <gtest/gtest.h>

#include "planning_fixture.hpp"
#include "robosched/planning/collision_scene.hpp"

namespace robosched::planning {
namespace {

using testing::At;
using testing::DefaultRobot;
using testing::TableScene;

TEST(SceneHashTest, GeometryHashIgnoresBuildOrderButNotGeometry) {
  CollisionScene a = TableScene(), b = TableScene();
  a.AddObstacle("x", SphereShape(0.05, At(0.5, 0.1, 0.05)));
  a.AddObstacle("y", BoxShape(Eigen::Vector3d(0.05, 0.05, 0.05), At(0.5, -0.1, 0.025)));
  b.AddObstacle("y", BoxShape(Eigen::Vector3d(0.05, 0.05, 0.05), At(0.5, -0.1, 0.025)));
  b.AddObstacle("x", SphereShape(0.05, At(0.5, 0.1, 0.05)));
  EXPECT_EQ(a.GeometryHash(), b.GeometryHash());
  b.MoveObstacle("x", At(0.5, 0.1, 0.0500001));
  EXPECT_NE(a.GeometryHash(), b.GeometryHash());
  CollisionScene c = a;  // Copies are independent.
  c.RemoveObstacle("x");
  EXPECT_TRUE(a.HasObstacle("x"));
  EXPECT_NE(a.GeometryHash(), c.GeometryHash());
}

TEST(SceneHashTest, AllowedPairsHeldObjectAndOptionsCount) {
  const CollisionScene base = TableScene();
  CollisionScene allowed = base;
  allowed.AllowCollision("lwr_link_2", "lwr_link_5");
  EXPECT_NE(allowed.GeometryHash(), base.GeometryHash());
  allowed.DisallowCollision("lwr_link_5", "lwr_link_2");
  EXPECT_EQ(allowed.GeometryHash(), base.GeometryHash());
  CollisionScene held = base;
  held.AttachObject("cube", BoxShape(Eigen::Vector3d(0.04, 0.04, 0.04)));
  EXPECT_NE(held.GeometryHash(), base.GeometryHash());
  CollisionScene ignoring = base;
  ignoring.AttachObject("cube", BoxShape(Eigen::Vector3d(0.04, 0.04, 0.04)), {"table"});
  EXPECT_NE(ignoring.GeometryHash(), held.GeometryHash());
  held.DetachObject();
  EXPECT_EQ(held.GeometryHash(), base.GeometryHash());
  // A table is not a box obstacle of the same size (static links may touch it).
  CollisionScene box(DefaultRobot());
  box.AddObstacle("table", BoxShape(Eigen::Vector3d(1.6, 1.6, 0.05), At(0, 0, -0.025)));
  EXPECT_NE(box.GeometryHash(), base.GeometryHash());
  // The resolution decides results; the broadphase manager does not.
  CollisionSceneOptions finer;
  finer.motion_clearance_m = 0.0005;
  CollisionSceneOptions brute;
  brute.broadphase = Broadphase::kBruteForce;
  const auto robot = DefaultRobot();
  EXPECT_NE(CollisionScene(robot, Eigen::Isometry3d::Identity(), finer).GeometryHash(),
            CollisionScene(robot).GeometryHash());
  EXPECT_EQ(CollisionScene(robot, Eigen::Isometry3d::Identity(), brute).GeometryHash(),
            CollisionScene(robot).GeometryHash());
  EXPECT_NE(CollisionScene(robot, At(0, 0, 0.01)).GeometryHash(),
            CollisionScene(robot).GeometryHash());
}

}  // namespace
}  // namespace robosched::planning
