#pragma once
/// @file robot_model_data.hpp
/// The loaded data behind RobotModel, shared by the URDF loader (robot_model_urdf.cpp) and
/// the kinematics (robot_model.cpp). Internal to the planning library.

#include <map>
#include <string>
#include <vector>

#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

namespace fk {
/// One joint as forward kinematics needs it, flattened.
struct Step {
  int parent = 0, child = 0, dof = -1;
  JointType type = JointType::kFixed;
  int unit_axis = -1;  ///< 0, 1, 2 when the axis is +-x, +-y, +-z; -1 otherwise.
  double axis_sign = 1.0;
  bool origin_rotation_identity = true;
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

/// The flattened step of joint `j` (its parent, child, motion and constant origin).
Step MakeStep(const Joint& j);
}  // namespace fk

/// The loaded model plus what forward kinematics needs, laid out for a fast loop.
struct RobotModel::Data {
  std::string name;
  std::string source;
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<int> movable;
  std::map<std::string, int, std::less<>> link_index;
  int tool_link = -1;
  Tool tool;
  std::vector<std::string> warnings;
  std::vector<std::vector<int>> chain;  ///< Per link: joint indices from the root to the link.
  std::vector<fk::Step> steps;          ///< One per joint (same index).
  Eigen::VectorXd lower, upper, velocity;
};

}  // namespace robosched::planning
