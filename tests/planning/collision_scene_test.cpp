#include "robosched/planning/collision_scene.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "planning_fixture.hpp"
#include "support/rng.hpp"

namespace robosched::planning {
namespace {

using testing::AboveTable;
using testing::At;
using testing::DefaultRobot;
using testing::Q;
using testing::TableScene;

TEST(CollisionSceneTest, ShapesAreValidated) {
  CollisionScene scene(DefaultRobot());
  EXPECT_THROW(scene.AddObstacle("bad", BoxShape(Eigen::Vector3d(0.1, 0.0, 0.1))),
               CollisionSceneError);
  EXPECT_THROW(scene.AddObstacle("bad", CylinderShape(-0.1, 0.2)), CollisionSceneError);
  EXPECT_THROW(scene.AddObstacle("bad", SphereShape(0.0)), CollisionSceneError);
  EXPECT_THROW(scene.AddObstacle("bad", MeshShape(nullptr)), CollisionSceneError);
  EXPECT_FALSE(scene.HasObstacle("bad"));
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.5, 0, 0.05)));
  EXPECT_THROW(scene.AddObstacle("box", SphereShape(0.1)), CollisionSceneError);
  EXPECT_THROW(scene.AddObstacle("lwr_link_3", SphereShape(0.1)), CollisionSceneError);
  try {
    scene.MoveObstacle("nope", At(0, 0, 0));
    FAIL() << "expected an error";
  } catch (const CollisionSceneError& e) {
    EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("box"), std::string::npos) << e.what();
  }
}

TEST(CollisionSceneTest, ObstaclesMoveAndLeave) {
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

TEST(CollisionSceneTest, GeometryHashIgnoresBuildOrderButNotGeometry) {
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

TEST(CollisionSceneTest, BoxAcrossStraightTransferIsFound) {
  CollisionScene scene = TableScene();
  const Eigen::VectorXd from = AboveTable(0.6), to = AboveTable(-0.6);
  EXPECT_FALSE(scene.CheckMotion(from, to).collision);
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.5), At(0.47, 0.0, 0.25)));
  EXPECT_FALSE(scene.InCollision(from));
  EXPECT_FALSE(scene.InCollision(to));
  const MotionReport r = scene.CheckMotion(from, to);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.body_b, "box");
  EXPECT_GT(r.fraction, 0.2);
  EXPECT_LT(r.fraction, 0.5);
  EXPECT_LT(r.last_free_fraction, r.fraction);
  // Just before the reported fraction the robot is still free; at the middle it collides.
  EXPECT_FALSE(scene.InCollision(from + r.last_free_fraction * (to - from)));
  EXPECT_TRUE(scene.InCollision(from + 0.5 * (to - from)));
  const MotionReport path = scene.CheckPath({from, AboveTable(0.3), to});
  ASSERT_TRUE(path.collision);
  EXPECT_EQ(path.segment, 1);
  EXPECT_NEAR(path.path_position, 1.0 + path.fraction, 1e-12);
}

TEST(CollisionSceneTest, ThinPlateBetweenSamplesIsFoundByTheContinuousCheck) {
  CollisionScene scene = TableScene();
  // A 5 mm plate in the plane y = 0, across the gripper's arc (the TCP is at x = 0.47,
  // z = 0.33; the palm is 0.07..0.12 m above it).
  scene.AddObstacle("plate", BoxShape(Eigen::Vector3d(0.4, 0.005, 0.3), At(0.47, 0.0, 0.35)));
  const std::vector<Eigen::VectorXd> path = {AboveTable(0.6), AboveTable(0.2), AboveTable(-0.2),
                                             AboveTable(-0.6)};
  // At the samples the gripper is at least 3 cm from the plate...
  for (const auto& q : path) EXPECT_FALSE(scene.InCollision(q)) << q.transpose();
  // ...but it sweeps through it between samples 1 and 2.
  const MotionReport r = scene.CheckPath(path);
  ASSERT_TRUE(r.collision);
  EXPECT_EQ(r.segment, 1);
  EXPECT_EQ(r.body_b, "plate");
  EXPECT_TRUE(scene.InCollision(AboveTable(0.0)));
}

TEST(CollisionSceneTest, FreeMotionIsFreeAtEveryDenseSample) {
  // The continuous check says free => dense discrete samples are free too (random motions).
  CollisionScene scene = TableScene();
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.15, 0.15, 0.3), At(0.5, 0.0, 0.15)));
  robosched::testing::Rng rng(7);
  const auto uniform = [&rng](double lo, double hi) { return rng.Uniform(lo, hi); };
  int free_motions = 0, colliding = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::VectorXd a = AboveTable(uniform(-2.0, 2.0)), b = AboveTable(uniform(-2.0, 2.0));
    for (int j = 1; j < 7; ++j) {
      a[j] += uniform(-0.4, 0.4);
      b[j] += uniform(-0.4, 0.4);
    }
    if (scene.InCollision(a) || scene.InCollision(b)) continue;
    const MotionReport r = scene.CheckMotion(a, b);
    if (r.collision) {
      ++colliding;
      continue;
    }
    ++free_motions;
    for (int k = 0; k <= 1000; ++k) {
      ASSERT_FALSE(scene.InCollision(a + (k / 1000.0) * (b - a))) << "trial " << trial;
    }
  }
  EXPECT_GT(free_motions, 5);
  EXPECT_GT(colliding, 5);
}

TEST(CollisionSceneTest, HeldObjectCollidesWhereTheBareGripperDoesNot) {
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

TEST(CollisionSceneTest, AttachAndPlaceKeepTheWorldPose) {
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

TEST(CollisionSceneTest, SelfCollisionOfAFoldedArmAndAdjacentLinksIgnored) {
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

TEST(CollisionSceneTest, StartStateInCollisionIsAnErrorNamingTheBodies) {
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

TEST(CollisionSceneTest, ClearanceMatchesTheGeometry) {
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

TEST(CollisionSceneTest, ThirdPartyRobotsLoadWithMeshes) {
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

TEST(CollisionSceneTest, AnalyticDistanceBoundNeverExceedsTheExactDistance) {
  // The continuous check's cheap bound (capsules, oriented boxes, segment-box) against FCL's
  // exact distance, for random boxes, cylinders and spheres in random poses.
  robosched::testing::Rng rng(11);
  const auto uniform = [&rng](double lo, double hi) { return rng.Uniform(lo, hi); };
  const auto random_shape = [&]() {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Quaterniond rot(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    if (rot.norm() < 1e-3) rot = Eigen::Quaterniond::Identity();
    pose.linear() = rot.normalized().toRotationMatrix();
    pose.translation() =
        Eigen::Vector3d(uniform(-0.3, 0.3), uniform(-0.3, 0.3), uniform(-0.3, 0.3));
    switch (rng.Next() % 3) {
      case 0:
        return BoxShape(Eigen::Vector3d(uniform(0.01, 0.3), uniform(0.01, 0.3), uniform(0.01, 0.3)),
                        pose);
      case 1:
        return CylinderShape(uniform(0.01, 0.15), uniform(0.01, 0.4), pose);
      default:
        return SphereShape(uniform(0.01, 0.15), pose);
    }
  };
  int separated = 0, tight = 0, sphere_pairs = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Geometry a = random_shape(), b = random_shape();
    const double exact = ShapeDistance(a, b);
    const double bound = ShapeDistanceLowerBound(a, b);
    ASSERT_LE(bound, std::max(exact, 0.0) + 1e-7) << "trial " << trial;
    if (exact > 0.0) {
      ++separated;
      if (bound > exact - 0.005) ++tight;
      // Sphere against a sphere or a box: the bound is exact.
      const bool sphere_a = a.kind == Geometry::Kind::kSphere;
      const bool sphere_b = b.kind == Geometry::Kind::kSphere;
      const bool box_or_sphere = [](const Geometry& g) {
        return g.kind == Geometry::Kind::kBox || g.kind == Geometry::Kind::kSphere;
      }(sphere_a ? b : a);
      if ((sphere_a || sphere_b) && box_or_sphere) {
        ++sphere_pairs;
        EXPECT_NEAR(bound, exact, 1e-5) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(separated, 1000);
  EXPECT_GT(sphere_pairs, 100);
  EXPECT_GT(tight, separated * 7 / 10);  // Useful, not only valid.
}

TEST(CollisionSceneTest, ContinuousCheckNearCylindersIsExactOnDenseSamples) {
  // Obstacles the analytic bounds handle (cylinders, boxes, a sphere) close to the motions.
  CollisionScene scene = TableScene();
  scene.AddObstacle("post", CylinderShape(0.03, 0.5, At(0.45, 0.0, 0.25)));
  scene.AddObstacle("ball", SphereShape(0.06, At(0.3, 0.3, 0.35)));
  scene.AddObstacle("crate", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.35, -0.35, 0.05)));
  robosched::testing::Rng rng(3);
  const auto uniform = [&rng](double lo, double hi) { return rng.Uniform(lo, hi); };
  int free_motions = 0, colliding = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::VectorXd a = AboveTable(uniform(-1.5, 1.5)), b = AboveTable(uniform(-1.5, 1.5));
    for (int j = 1; j < 7; ++j) {
      a[j] += uniform(-0.4, 0.4);
      b[j] += uniform(-0.4, 0.4);
    }
    if (scene.InCollision(a) || scene.InCollision(b)) continue;
    const MotionReport r = scene.CheckMotion(a, b);
    if (r.collision) {
      ++colliding;
      EXPECT_LT(r.clearance_m, scene.options().motion_clearance_m);
      continue;
    }
    ++free_motions;
    for (int k = 0; k <= 1000; ++k) {
      ASSERT_FALSE(scene.InCollision(a + (k / 1000.0) * (b - a))) << "trial " << trial;
    }
  }
  EXPECT_GT(free_motions, 5);
  EXPECT_GT(colliding, 5);
}

}  // namespace
}  // namespace robosched::planning
