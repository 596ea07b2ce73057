#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>

#include "planning_fixture.hpp"
#include "robosched/common/random.hpp"
#include "robosched/planning/collision_scene.hpp"

namespace robosched::planning {
namespace {

using testing::AboveTable;
using testing::At;
using testing::DefaultRobot;
using testing::TableScene;

TEST(ContinuousCheckTest, BoxAcrossStraightTransferIsFound) {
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

TEST(ContinuousCheckTest, ThinPlateBetweenSamplesIsFoundByTheContinuousCheck) {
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

struct MotionCounts {
  int free_motions = 0, colliding = 0;
};

/// 60 random motions above the table (yaw in [-yaw, yaw], the other joints 0.4 rad about
/// AboveTable) whose ends are free: a free answer of the continuous check must hold at 1001
/// dense discrete samples; every colliding report goes to on_colliding.
void CheckRandomMotions(const CollisionScene& scene, std::uint64_t seed, double yaw,
                        const std::function<void(const MotionReport&)>& on_colliding,
                        MotionCounts* counts) {
  robosched::Random rng(seed);
  const auto uniform = [&rng](double lo, double hi) { return rng.Uniform(lo, hi); };
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::VectorXd a = AboveTable(uniform(-yaw, yaw)), b = AboveTable(uniform(-yaw, yaw));
    for (int j = 1; j < 7; ++j) {
      a[j] += uniform(-0.4, 0.4);
      b[j] += uniform(-0.4, 0.4);
    }
    if (scene.InCollision(a) || scene.InCollision(b)) continue;
    const MotionReport r = scene.CheckMotion(a, b);
    if (r.collision) {
      ++counts->colliding;
      on_colliding(r);
      continue;
    }
    ++counts->free_motions;
    for (int k = 0; k <= 1000; ++k) {
      ASSERT_FALSE(scene.InCollision(a + (k / 1000.0) * (b - a))) << "trial " << trial;
    }
  }
}

TEST(ContinuousCheckTest, FreeMotionIsFreeAtEveryDenseSample) {
  // The continuous check says free => dense discrete samples are free too (random motions).
  CollisionScene scene = TableScene();
  scene.AddObstacle("box", BoxShape(Eigen::Vector3d(0.15, 0.15, 0.3), At(0.5, 0.0, 0.15)));
  MotionCounts counts;
  CheckRandomMotions(
      scene, 7, 2.0, [](const MotionReport&) {}, &counts);
  EXPECT_GT(counts.free_motions, 5);
  EXPECT_GT(counts.colliding, 5);
}

TEST(ContinuousCheckTest, ContinuousCheckNearCylindersIsExactOnDenseSamples) {
  // Obstacles the analytic bounds handle (cylinders, boxes, a sphere) close to the motions.
  CollisionScene scene = TableScene();
  scene.AddObstacle("post", CylinderShape(0.03, 0.5, At(0.45, 0.0, 0.25)));
  scene.AddObstacle("ball", SphereShape(0.06, At(0.3, 0.3, 0.35)));
  scene.AddObstacle("crate", BoxShape(Eigen::Vector3d(0.1, 0.1, 0.1), At(0.35, -0.35, 0.05)));
  MotionCounts counts;
  CheckRandomMotions(
      scene, 3, 1.5,
      [&](const MotionReport& r) { EXPECT_LT(r.clearance_m, scene.options().motion_clearance_m); },
      &counts);
  EXPECT_GT(counts.free_motions, 5);
  EXPECT_GT(counts.colliding, 5);
}

TEST(ContinuousCheckTest, MotionBoundBoundsHowFarTheRobotMoves) {
  // The Lipschitz claim of the continuous check: no robot point moves farther than
  // MotionBound on a segment; checked on the TCP and every link origin at dense samples.
  CollisionScene scene(DefaultRobot());
  const RobotModel& robot = scene.robot();
  robosched::Random rng(9);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd a = AboveTable(rng.Uniform(-2.0, 2.0)), b = AboveTable(rng.Uniform(-2.0, 2.0));
    for (int j = 1; j < 7; ++j) {
      a[j] += rng.Uniform(-0.5, 0.5);
      b[j] += rng.Uniform(-0.5, 0.5);
    }
    const double bound = scene.MotionBound(a, b);
    std::vector<Eigen::Isometry3d> start, at;
    robot.ForwardKinematics(a, &start);
    double moved = (robot.TcpPose(b).translation() - robot.TcpPose(a).translation()).norm();
    for (int k = 1; k <= 50; ++k) {
      robot.ForwardKinematics(a + (k / 50.0) * (b - a), &at);
      for (std::size_t l = 0; l < at.size(); ++l) {
        moved = std::max(moved, (at[l].translation() - start[l].translation()).norm());
      }
    }
    EXPECT_LE(moved, bound + 1e-12) << "trial " << trial;
    EXPECT_GT(bound, 0.0);
  }
  EXPECT_EQ(scene.MotionBound(AboveTable(0.1), AboveTable(0.1)), 0.0);
}

}  // namespace
}  // namespace robosched::planning
