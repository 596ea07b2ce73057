#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planning_fixture.hpp"
#include "robosched/common/random.hpp"
#include "robosched/planning/shape_distance.hpp"

namespace robosched::planning {
namespace {

using testing::At;
using testing::DefaultRobot;

TEST(CollisionShapeBoundsTest, ShapesAreValidated) {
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

TEST(CollisionShapeBoundsTest, DistancesOfSimpleShapesAreExact) {
  // Two spheres 0.1 m apart (surface to surface), a sphere above a box face, two boxes side
  // by side: the exact distance is known, and the analytic bound equals it for the spheres.
  const Geometry s1 = SphereShape(0.05, At(0, 0, 0)), s2 = SphereShape(0.05, At(0.2, 0, 0));
  EXPECT_NEAR(ShapeDistance(s1, s2), 0.1, 1e-6);
  EXPECT_NEAR(ShapeDistanceLowerBound(s1, s2), 0.1, 1e-8);
  const Geometry box = BoxShape(Eigen::Vector3d(0.2, 0.2, 0.2), At(0, 0, -0.2));
  EXPECT_NEAR(ShapeDistance(s1, box), 0.05, 1e-6);
  EXPECT_NEAR(ShapeDistanceLowerBound(s1, box), 0.05, 1e-8);
  const Geometry box2 = BoxShape(Eigen::Vector3d(0.2, 0.2, 0.2), At(0.25, 0, -0.2));
  EXPECT_NEAR(ShapeDistance(box, box2), 0.05, 1e-6);
  EXPECT_LE(ShapeDistanceLowerBound(box, box2), 0.05);
  EXPECT_GT(ShapeDistanceLowerBound(box, box2), 0.05 - 1e-8);  // Face normals separate them.
  // A cylinder lying along x beside a sphere: its capsule bound is exact on the side.
  Eigen::Isometry3d lying = At(0, 0.2, 0);
  lying.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Geometry cylinder = CylinderShape(0.05, 0.4, lying);
  EXPECT_NEAR(ShapeDistance(s1, cylinder), 0.1, 1e-5);
  EXPECT_NEAR(ShapeDistanceLowerBound(s1, cylinder), 0.1, 1e-8);
  // Overlapping shapes: distance and bound <= 0.
  const Geometry s3 = SphereShape(0.05, At(0.05, 0, 0));
  EXPECT_LE(ShapeDistance(s1, s3), 0.0);
  EXPECT_LE(ShapeDistanceLowerBound(s1, s3), 0.0);
  EXPECT_THROW(ShapeDistance(s1, SphereShape(-1.0)), CollisionSceneError);
}

TEST(CollisionShapeBoundsTest, MeshesCountAsTheirBoundingBox) {
  // A unit-cube mesh (12 triangles) 0.3 m beside a sphere: exact distance by FCL on the
  // triangles, the bound on the mesh's box (here the same).
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i) {
    mesh->vertices.emplace_back((i & 1) ? 0.05 : -0.05, (i & 2) ? 0.05 : -0.05,
                                (i & 4) ? 0.05 : -0.05);
  }
  mesh->triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                     {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  const Geometry m = MeshShape(mesh, At(0.4, 0, 0));
  const Geometry s = SphereShape(0.05, At(0, 0, 0));
  EXPECT_NEAR(ShapeDistance(s, m), 0.3, 1e-6);
  const double bound = ShapeDistanceLowerBound(s, m);
  EXPECT_LE(bound, 0.3);
  EXPECT_GT(bound, 0.3 - 1e-6);
  mesh->triangles.push_back({0, 1, 8});  // Index out of range.
  EXPECT_THROW(ShapeDistance(s, MeshShape(mesh)), CollisionSceneError);
}

TEST(CollisionShapeBoundsTest, AnalyticDistanceBoundNeverExceedsTheExactDistance) {
  // The continuous check's cheap bound (capsules, oriented boxes, segment-box) against FCL's
  // exact distance, for random boxes, cylinders and spheres in random poses.
  robosched::Random rng(11);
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

}  // namespace
}  // namespace robosched::planning
