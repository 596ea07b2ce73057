#pragma once
/// @file planning_fixture.hpp
/// The default robot (KUKA LWR 4 with gripper) in the default workcell, for the collision
/// and planning tests.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "robosched/planning/collision_scene.hpp"
#include "robosched/planning/joint_planner.hpp"
#include "robosched/planning/robot_model.hpp"

namespace robosched::planning::testing {

inline std::shared_ptr<const RobotModel> DefaultRobot() {
  static const std::shared_ptr<const RobotModel> robot =
      std::make_shared<RobotModel>(RobotModel::LoadUrdf(
          std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf"));
  return robot;
}

inline Eigen::VectorXd Q(std::initializer_list<double> values) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q[i++] = v;
  return q;
}

/// TCP pointing down about 0.33 m above the table, at radius ~0.47 m; joint 1 = `yaw`.
inline Eigen::VectorXd AboveTable(double yaw) { return Q({yaw, 0.3, 0.0, 1.7, 0.0, 1.14, 0.0}); }

inline Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

/// Table top at z = 0 (1.6 x 1.6 m around the robot) and nothing else.
inline CollisionScene TableScene() {
  CollisionScene scene(DefaultRobot());
  scene.AddTable("table", 0.0, Eigen::Vector3d(1.6, 1.6, 0.05));
  return scene;
}

/// OMPL is seeded and silenced before any test creates an OMPL object.
class PlanningEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { InitializePlanning(); }
};

}  // namespace robosched::planning::testing
