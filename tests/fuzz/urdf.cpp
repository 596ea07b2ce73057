// Fuzz target: URDF through the robot-model loader, RobotModel::ParseUrdf
// (docs/robot-model.md).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "robosched/planning/robot_model.hpp"
#include "targets.hpp"

namespace robosched::fuzz {

Outcome FuzzUrdf(std::string_view bytes) {
  // Mesh paths resolve against the default robot's folder, as for the shipped URDF.
  static const std::string base_dir =
      std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4";
  std::optional<planning::RobotModel> loaded;
  try {
    loaded = planning::RobotModel::ParseUrdf(std::string(bytes), "fuzz.urdf", base_dir);
  } catch (const planning::RobotModelError&) {
    return Outcome::kRefused;
  }
  const planning::RobotModel& model = *loaded;
  // An accepted model is usable: finite limits, lower <= upper, and forward kinematics at the
  // middle of the limits gives finite poses for every link.
  const Eigen::VectorXd lower = model.lower_limits(), upper = model.upper_limits();
  if (lower.size() != model.dof() || upper.size() != model.dof())
    BrokenPromise("urdf", "limit vectors do not match dof()");
  if (!lower.allFinite() || !upper.allFinite() || !model.velocity_limits().allFinite())
    BrokenPromise("urdf", "accepted non-finite joint limits");
  if ((lower.array() > upper.array()).any()) BrokenPromise("urdf", "accepted lower > upper");
  if (model.links().empty()) BrokenPromise("urdf", "accepted a robot without links");
  std::vector<Eigen::Isometry3d> poses;
  model.ForwardKinematics(0.5 * (lower + upper), &poses);
  if (poses.size() != model.links().size()) BrokenPromise("urdf", "FK pose count != links");
  for (const Eigen::Isometry3d& pose : poses) {
    if (!pose.matrix().allFinite()) BrokenPromise("urdf", "FK of an accepted model is not finite");
  }
  return Outcome::kAccepted;
}

}  // namespace robosched::fuzz
