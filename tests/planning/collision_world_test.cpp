#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "planning_fixture.hpp"
#include "robosched/common/random.hpp"
#include "robosched/planning/collision_scene.hpp"

namespace robosched::planning {
namespace {

using testing::AboveTable;
using testing::At;
using testing::DefaultRobot;
using testing::Q;
using testing::TableScene;

TEST(CollisionWorldTest, ObstaclesMoveAndLeave) {
  CollisionScene scene = TableScene();
  const Eigen::VectorXd home = Eigen::VectorXd::Zero(7);  // Arm straight up.
  EXPECT_FALSE(scene.InCollision(home)) << scene.CheckState(home).body_a;
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.6, 0.0, 0.05)));
  EXPECT_FALSE(scene.InCollision(home));
  scene.MoveObstacle("box", At(0.0, 0.0, 0.6));  // Around the upper arm.
  const CollisionReport hit = scene.CheckState(home);
  ASSERT_TRUE(hit.collision);
  EXPECT_EQ(hit.body_b, "box");
  EXPECT_GT(hit.penetration_depth_m, 0.0);
  EXPECT_NEAR(hit.contact_point.z(), 0.6, 0.1);
  scene.RemoveObstacle("box");
  EXPECT_FALSE(scene.InCollision(home));
  EXPECT_EQ(scene.obstacle_ids(), std::vector<std::string>{"table"});
}

TEST(CollisionWorldTest, HeldObjectCollidesWhereTheBareGripperDoesNot) {
  CollisionScene scene = TableScene();
  const Eigen::VectorXd q = AboveTable(0.0);
  const Eigen::Vector3d tcp = scene.robot().TcpPose(q).translation();
  // A small box 0.2 m below the TCP: the gripper (0.12 m long) misses it.
  scene.AddObstacle(
      "low_box", BoxShape(Eigen::Vector3d(0.04, 0.04, 0.04), At(tcp.x(), tcp.y(), tcp.z() - 0.2)));
  EXPECT_FALSE(scene.InCollision(q));
  // A 0.3 m rod held at its top end, hanging along the approach axis (TCP z points down).
  scene.AttachObject("rod", BoxShape(Eigen::Vector3d(0.03, 0.03, 0.3), At(0, 0, 0.13)));
  EXPECT_TRUE(scene.has_held_object());
  const CollisionReport r = scene.CheckState(q);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.body_a, "rod");
  EXPECT_EQ(r.body_b, "low_box");
  // The rod overlaps the fingers and palm, which is allowed; ignored bodies are skipped.
  scene.AttachObject("rod", BoxShape(Eigen::Vector3d(0.03, 0.03, 0.3), At(0, 0, 0.13)),
                     {"low_box"});
  EXPECT_FALSE(scene.InCollision(q));
  scene.DetachObject();
  EXPECT_FALSE(scene.has_held_object());
  EXPECT_FALSE(scene.InCollision(q));
}

TEST(CollisionWorldTest, AttachAndPlaceKeepTheWorldPose) {
  CollisionScene scene = TableScene();
  const Eigen::VectorXd q = AboveTable(0.2);
  const Eigen::Vector3d tcp = scene.robot().TcpPose(q).translation();
  // An object between the fingers, wider than their 75 mm opening: it collides with the
  // gripper while it is an obstacle.
  scene.AddObstacle("cube", SphereShape(0.045, At(tcp.x(), tcp.y(), tcp.z() + 0.02)));
  const CollisionReport grasp = scene.CheckState(q);
  ASSERT_TRUE(grasp.collision);
  EXPECT_EQ(grasp.body_b, "cube");
  scene.AllowCollision("tool_link", "cube");  // The gripper touching what it grasps.
  EXPECT_FALSE(scene.InCollision(q));
  scene.AttachObstacle("cube", q);
  EXPECT_FALSE(scene.HasObstacle("cube"));
  EXPECT_EQ(scene.held_object_id(), "cube");
  EXPECT_FALSE(scene.InCollision(q));
  const Eigen::VectorXd there = AboveTable(-0.4);
  scene.PlaceHeldObject(there);
  ASSERT_TRUE(scene.HasObstacle("cube"));
  const Eigen::Vector3d placed = scene.obstacle("cube").origin.translation();
  const Eigen::Vector3d tcp_there = scene.robot().TcpPose(there).translation();
  EXPECT_NEAR((placed - (tcp_there + Eigen::Vector3d(0, 0, 0.02))).norm(), 0.0, 1e-9);
}

TEST(CollisionWorldTest, SelfCollisionOfAFoldedArmAndAdjacentLinksIgnored) {
  CollisionScene scene(DefaultRobot());
  // Adjacent links overlap by design at q = 0 (link 1's sphere reaches into link 2's
  // cylinder): allowed, so the stretched arm is free.
  const RobotModel& robot = scene.robot();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  EXPECT_TRUE(scene.IsCollisionAllowed("lwr_link_1", "lwr_link_2"));
  EXPECT_FALSE(scene.IsCollisionAllowed("lwr_link_1", "lwr_link_3"));
  const Link& l1 = robot.links()[static_cast<std::size_t>(robot.LinkIndex("lwr_link_1"))];
  const Link& l2 = robot.links()[static_cast<std::size_t>(robot.LinkIndex("lwr_link_2"))];
  const double sphere_top =
      (robot.LinkPose(zero, robot.LinkIndex("lwr_link_1")) * l1.collision[1].origin)
          .translation()
          .z() +
      l1.collision[1].radius;
  const double cylinder_bottom =
      (robot.LinkPose(zero, robot.LinkIndex("lwr_link_2")) * l2.collision[0].origin)
          .translation()
          .z() -
      l2.collision[0].length / 2;
  EXPECT_GT(sphere_top, cylinder_bottom);
  EXPECT_FALSE(scene.InCollision(zero)) << scene.CheckState(zero).body_a;
  // Elbow and wrist folded back: the gripper hits the upper arm.
  const Eigen::VectorXd folded = Q({0.0, 0.0, 0.0, 2.0, 0.0, 2.0, 0.0});
  const CollisionReport r = scene.CheckState(folded);
  ASSERT_TRUE(r.collision);
  EXPECT_FALSE(scene.IsCollisionAllowed(r.body_a, r.body_b));
  EXPECT_TRUE(scene.CheckMotion(zero, folded).collision);
  scene.AllowCollision(r.body_a, r.body_b);
  EXPECT_NE(scene.CheckState(folded).body_a + scene.CheckState(folded).body_b, r.body_a + r.body_b);
}

TEST(CollisionWorldTest, StartStateInCollisionIsAnErrorNamingTheBodies) {
  CollisionScene scene = TableScene();
  const Eigen::VectorXd q = AboveTable(0.0);
  EXPECT_NO_THROW(scene.ValidateStartState(q));
  scene.AddObstacle("crate", BoxShape(Eigen::Vector3d(0.2, 0.2, 0.2), At(0.0, 0.0, 0.45)));
  try {
    scene.ValidateStartState(q);
    FAIL() << "expected an error";
  } catch (const CollisionSceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'crate'"), std::string::npos) << what;
    EXPECT_NE(what.find("'lwr_link_"), std::string::npos) << what;
  }
  Eigen::VectorXd outside = q;
  outside[1] = 3.0;
  EXPECT_THROW(scene.ValidateStartState(outside), CollisionSceneError);
  EXPECT_THROW(scene.InCollision(Eigen::VectorXd::Zero(6)), CollisionSceneError);
}

TEST(CollisionWorldTest, ClearanceMatchesTheGeometry) {
  CollisionScene scene(DefaultRobot());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  // Link 2 is a cylinder of radius 0.065 m around z = 0.33..0.51 at q = 0; a ball of radius
  // 0.05 m 3 mm beside it (closer than any self pair of the stretched arm).
  scene.AddObstacle("ball", SphereShape(0.05, At(0.065 + 0.05 + 0.003, 0.0, 0.42)));
  const ClearanceReport c = scene.Clearance(zero);
  EXPECT_EQ(c.body_a, "lwr_link_2");
  EXPECT_EQ(c.body_b, "ball");
  EXPECT_NEAR(c.distance_m, 0.003, 1e-6);
  EXPECT_GT(scene.MotionBound(zero, AboveTable(0.0)), 0.3);
}

TEST(CollisionWorldTest, ThirdPartyRobotsLoadWithMeshes) {
  const std::filesystem::path shared = ROBOSCHED_SHARED_DIR "/robots";
  if (!std::filesystem::exists(shared)) GTEST_SKIP() << "no " << shared;
  int loaded = 0;
  for (const char* file : {"kuka_lwr4_bullet3/kuka.urdf", "franka_panda_pybullet/panda.urdf"}) {
    std::shared_ptr<const RobotModel> robot;
    try {
      robot = std::make_shared<RobotModel>(RobotModel::LoadUrdf((shared / file).string()));
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << ": " << e.what();
      continue;
    }
    SCOPED_TRACE(file);
    CollisionScene scene(robot);
    scene.AddTable("table", -0.01, Eigen::Vector3d(1.6, 1.6, 0.05));
    int meshes = 0;
    for (const Link& l : robot->links()) {
      for (const Geometry& g : l.collision) meshes += g.kind == Geometry::Kind::kMesh;
    }
    EXPECT_GT(meshes, 3);
    const Eigen::VectorXd mid = (robot->lower_limits() + robot->upper_limits()) / 2.0;
    Eigen::VectorXd bent = mid;
    bent[1] += 0.5;
    bent[3] = std::clamp(mid[3] - 1.0, robot->lower_limits()[3], robot->upper_limits()[3]);
    scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.5, 0.5, 0.3)));
    const ClearanceReport c = scene.Clearance(mid);
    EXPECT_TRUE(std::isfinite(c.distance_m));
    // Moving the box onto a link's mesh is detected.
    const int last = robot->tool_link();
    const Eigen::Vector3d p = robot->LinkPose(bent, last).translation();
    const bool before = scene.InCollision(bent);
    scene.MoveObstacle("box", At(p.x(), p.y(), p.z()));
    EXPECT_TRUE(scene.InCollision(bent)) << "before: " << before;
    (void)scene.CheckMotion(mid, bent);
    ++loaded;
  }
  EXPECT_EQ(loaded, 2);
}

/// A cluttered cell: the table, a post, a ball, a crate and a plate near the arm's reach.
CollisionScene Cluttered(Broadphase broadphase,
                         Broadphase self_broadphase = CollisionSceneOptions{}.self_broadphase) {
  CollisionSceneOptions options;
  options.broadphase = broadphase;
  options.self_broadphase = self_broadphase;
  CollisionScene scene(DefaultRobot(), Eigen::Isometry3d::Identity(), options);
  scene.AddTable("table", 0.0, Eigen::Vector3d(1.6, 1.6, 0.05));
  scene.AddObstacle("post", CylinderShape(0.03, 0.5, At(0.45, 0.0, 0.25)));
  scene.AddObstacle("ball", SphereShape(0.06, At(0.3, 0.3, 0.35)));
  scene.AddObstacle("crate", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.35, -0.35, 0.05)));
  scene.AddObstacle("plate", BoxShape(Eigen::Vector3d(0.4, 0.005, 0.3), At(0.0, 0.47, 0.35)));
  return scene;
}

std::string Describe(const CollisionReport& r) {
  return r.body_a + "|" + r.body_b + "|" + std::to_string(r.penetration_depth_m) + "|" +
         std::to_string(r.contact_point.x()) + "," + std::to_string(r.contact_point.y()) + "," +
         std::to_string(r.contact_point.z());
}

TEST(CollisionWorldTest, EveryBroadphaseManagerReportsTheSameContacts) {
  // The broadphase only decides which shape pairs reach the narrowphase: every FCL manager
  // and the pair list must give the brute-force manager's answers, contacts in the same
  // (check) order. The reference runs the self pairs through FCL's manager as well; the
  // others through the pair list (the default).
  const std::vector<Broadphase> kinds = {
      Broadphase::kDynamicAabbTree, Broadphase::kDynamicAabbTreeArray,
      Broadphase::kSweepAndPrune,   Broadphase::kIntervalTree,
      Broadphase::kPairList,        Broadphase::kAuto};
  const CollisionScene reference = Cluttered(Broadphase::kBruteForce, Broadphase::kBruteForce);
  robosched::Random rng(5);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 300; ++i) {
    Eigen::VectorXd q = AboveTable(rng.Uniform(-2.5, 2.5));
    for (int j = 1; j < 7; ++j) q[j] += rng.Uniform(-1.2, 1.2);
    qs.push_back(q);
  }
  int colliding = 0, several = 0;
  for (const Eigen::VectorXd& q : qs) {
    const std::vector<CollisionReport> expected = reference.AllContacts(q);
    colliding += !expected.empty();
    several += expected.size() > 1;
    for (const Broadphase kind : kinds) {
      const CollisionScene scene = Cluttered(kind);
      SCOPED_TRACE(static_cast<int>(kind));
      ASSERT_EQ(scene.InCollision(q), !expected.empty());
      const std::vector<CollisionReport> got = scene.AllContacts(q);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t k = 0; k < got.size(); ++k)
        EXPECT_EQ(Describe(got[k]), Describe(expected[k]));
      const CollisionReport first = scene.CheckState(q);
      EXPECT_EQ(first.collision, !expected.empty());
      if (!expected.empty()) {
        EXPECT_EQ(Describe(first), Describe(expected.front()));
      }
    }
  }
  EXPECT_GT(colliding, 30);
  EXPECT_GT(several, 10);
}

TEST(CollisionWorldTest, TheNarrowphasePretestNeverHidesAContact) {
  // The yes/no check skips FCL's query where analytic bounds prove a shape pair apart; the
  // clearance takes FCL's exact distance of every checked pair. Penetrating: colliding; clear
  // by more than the pretest's margin: free.
  const CollisionScene scene = Cluttered(Broadphase::kAuto);
  robosched::Random rng(11);
  int penetrating = 0, clear = 0;
  for (int i = 0; i < 400; ++i) {
    Eigen::VectorXd q = AboveTable(rng.Uniform(-2.5, 2.5));
    for (int j = 1; j < 7; ++j) q[j] += rng.Uniform(-1.2, 1.2);
    const ClearanceReport c = scene.Clearance(q);
    if (c.distance_m < -1e-6) {
      ++penetrating;
      EXPECT_TRUE(scene.InCollision(q)) << c.body_a << " / " << c.body_b << " " << c.distance_m;
    } else if (c.distance_m > 1e-5) {
      ++clear;
      EXPECT_FALSE(scene.InCollision(q)) << c.body_a << " / " << c.body_b << " " << c.distance_m;
    }
  }
  EXPECT_GT(penetrating, 30);
  EXPECT_GT(clear, 30);
}

TEST(CollisionWorldTest, ContactsComeInCheckOrderWhateverTheBroadphaseFindsFirst) {
  // Robot bodies in link order against obstacles in insertion order, then self pairs.
  CollisionScene scene = TableScene();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);  // Arm straight up.
  scene.AddObstacle("high", BoxShape(Eigen::Vector3d(0.3, 0.3, 0.1), At(0.0, 0.0, 0.9)));
  scene.AddObstacle("low", BoxShape(Eigen::Vector3d(0.3, 0.3, 0.1), At(0.0, 0.0, 0.4)));
  const std::vector<std::string> order = scene.robot_body_names();
  const std::vector<CollisionReport> all = scene.AllContacts(q);
  ASSERT_GE(all.size(), 2u);
  const auto rank = [&](const CollisionReport& r) {
    const auto a = std::find(order.begin(), order.end(), r.body_a) - order.begin();
    const auto b = r.body_b == "high" ? 0 : 1;
    return a * 2 + b;
  };
  for (std::size_t k = 1; k < all.size(); ++k) EXPECT_LT(rank(all[k - 1]), rank(all[k]));
  EXPECT_EQ(Describe(scene.CheckState(q)), Describe(all.front()));
  // The lower box touches a lower link, so it comes first although it was added second.
  EXPECT_EQ(all.front().body_b, "low");
}

TEST(CollisionWorldTest, LinkPosesComeFromTheModelsKinematics) {
  // One forward kinematics: the workspace variant with the base as root pose equals base *
  // the model's link poses, and the scene's checks follow it (a box at the TCP of a moved base).
  const auto robot = DefaultRobot();
  Eigen::Isometry3d base = At(0.3, -0.2, 0.1);
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::VectorXd q = Q({0.3, 0.5, -0.2, 1.4, 0.1, 0.9, -0.4});
  std::vector<Eigen::Isometry3d> poses;
  robot->ForwardKinematics(q, &poses);
  KinematicsWorkspace workspace;
  robot->ForwardKinematics(q, base, &workspace);
  ASSERT_EQ(workspace.link_poses.size(), poses.size());
  for (std::size_t l = 0; l < poses.size(); ++l) {
    EXPECT_LT(((base * poses[l]).matrix() - workspace.link_poses[l].matrix()).norm(), 1e-12);
  }
  robot->ForwardKinematics(q, Eigen::Isometry3d::Identity(), &workspace);
  for (std::size_t l = 0; l < poses.size(); ++l) {
    EXPECT_EQ(poses[l].matrix(), workspace.link_poses[l].matrix());  // The same arithmetic.
  }
  // A small ball inside link 3's first shape, wherever the base puts it.
  CollisionScene scene(robot, base);
  const int l3 = robot->LinkIndex("lwr_link_3");
  const Eigen::Vector3d inside = (base * robot->LinkPose(q, l3) *
                                  robot->links()[static_cast<std::size_t>(l3)].collision[0].origin)
                                     .translation();
  scene.AddObstacle("ball", SphereShape(0.01, At(inside.x(), inside.y(), inside.z() + 3.0)));
  EXPECT_FALSE(scene.InCollision(q));
  scene.MoveObstacle("ball", At(inside.x(), inside.y(), inside.z()));
  const CollisionReport hit = scene.CheckState(q);
  EXPECT_EQ(hit.body_a, "lwr_link_3");
  EXPECT_EQ(hit.body_b, "ball");
}

}  // namespace
}  // namespace robosched::planning
