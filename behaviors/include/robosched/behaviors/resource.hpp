#pragma once
/// @file resource.hpp
/// Resources R = Gamma (scene objects) + zeta (robot components), Sec. 2.1 of the paper.

#include <map>
#include <string>
#include <variant>

#include "robosched/behaviors/pose.hpp"

namespace robosched {

/// A feature value: a number (SI units where it has one) or a string (colour, label, ...).
using FeatureValue = std::variant<double, std::string>;

/// Renders a feature value for messages and files.
std::string ToString(const FeatureValue& value);

/// What a resource is: an object of the scene or an executing component of the robot.
enum class ResourceKind { kSceneObject, kRobotComponent };

/// One resource as the observers report it. Copyable value.
///
/// Robot components (arm, gripper) are preemptive: they can be withdrawn from a process.
/// Scene objects are not: the process that binds one keeps it locked until it terminates.
struct Resource {
  std::string id;    ///< Unique name in the scenario.
  std::string type;  ///< Resource type a condition names ("cube", "arm", "gripper", ...).
  ResourceKind kind = ResourceKind::kSceneObject;
  bool preemptive = false;
  Pose pose;  ///< World pose (objects) or home TCP pose (arm).
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< Bounding box extents, metres.
  std::map<std::string, FeatureValue> features;  ///< Free-form features (ordered for determinism).
  std::map<std::string, int> applied;            ///< How often each behavior was applied to it.

  /// Number of applications of `behavior` to this resource (0 if never).
  int AppliedCount(const std::string& behavior) const;
};

}  // namespace robosched
