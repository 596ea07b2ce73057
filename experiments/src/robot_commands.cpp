// robot: inspect a URDF robot: its movable joints with limits and, with --fk, the pose of a link
// (docs/robot-model.md).
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/planning/robot_model.hpp"

namespace robosched::cli {
namespace {

using planning::Joint;
using planning::JointType;
using planning::RobotModel;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct RobotArgs {
  std::string urdf;
  std::vector<double> fk;
  bool fk_given = false;
  std::string link;
  std::string format = "text";
};

const char* TypeName(JointType t) {
  switch (t) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "?";
}

/// Joint values in radians (metres for prismatic joints), exactly dof().
Eigen::VectorXd JointValues(const std::vector<double>& v, const RobotModel& robot) {
  if (static_cast<int>(v.size()) != robot.dof()) {
    throw std::invalid_argument(fmt::format(
        "--fk: robot '{}' has {} movable joints, got {} value(s) in '{}' (radians, or metres for "
        "prismatic joints, in the order `robosched robot {}` lists them)",
        robot.name(), robot.dof(), v.size(), fmt::join(v, ","), robot.source()));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

int ResolveLink(const RobotModel& robot, const std::string& name) {
  if (name.empty()) return robot.tool_link();
  const int index = robot.LinkIndex(name);
  if (index < 0) {
    std::string names;
    for (const auto& l : robot.links()) names += (names.empty() ? "" : ", ") + l.name;
    throw std::invalid_argument(
        fmt::format("--link '{}': no such link in robot '{}' ({}); links: {}", name, robot.name(),
                    robot.source(), names));
  }
  return index;
}

void PrintText(const RobotModel& robot, const Eigen::VectorXd* q, int link) {
  fmt::print("robot '{}' from {}: {} movable joints, {} links, tool/TCP link '{}'\n", robot.name(),
             robot.source(), robot.dof(), robot.links().size(),
             robot.links()[static_cast<std::size_t>(robot.tool_link())].name);
  fmt::print("{:>3}  {:<24} {:<10} {:>24} {:>24} {:>14}\n", "#", "joint", "type", "lower", "upper",
             "velocity");
  for (int k = 0; k < robot.dof(); ++k) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(
        robot.movable_joints()[static_cast<std::size_t>(k)])];
    std::string lower, upper, velocity;
    if (j.type == JointType::kPrismatic) {
      lower = fmt::format("{:.4f} m", j.lower);
      upper = fmt::format("{:.4f} m", j.upper);
      velocity = fmt::format("{:.3f} m/s", j.velocity);
    } else {
      lower = fmt::format("{:.4f} rad ({:.1f} deg)", j.lower, j.lower * kRadToDeg);
      upper = fmt::format("{:.4f} rad ({:.1f} deg)", j.upper, j.upper * kRadToDeg);
      velocity = fmt::format("{:.3f} rad/s", j.velocity);
    }
    fmt::print("{:>3}  {:<24} {:<10} {:>24} {:>24} {:>14}\n", k + 1, j.name, TypeName(j.type),
               lower, upper, velocity);
  }
  if (q == nullptr) return;
  const Eigen::Isometry3d pose =
      link == robot.tool_link() ? robot.TcpPose(*q) : robot.LinkPose(*q, link);
  Eigen::Quaterniond quat(pose.linear());
  if (quat.w() < 0.0) quat.coeffs() *= -1.0;  // One sign for the same rotation: w >= 0.
  const Eigen::Vector3d& p = pose.translation();
  fmt::print("\nlink '{}' in the root frame ('{}'){}:\n",
             robot.links()[static_cast<std::size_t>(link)].name, robot.links().front().name,
             robot.WithinLimits(*q) ? "" : " (q is outside the joint limits)");
  fmt::print("  position [m]              {:10.6f} {:10.6f} {:10.6f}\n", p.x(), p.y(), p.z());
  fmt::print("  orientation (w, x, y, z)  {:10.6f} {:10.6f} {:10.6f} {:10.6f}\n", quat.w(),
             quat.x(), quat.y(), quat.z());
}

void PrintJson(const RobotModel& robot, const Eigen::VectorXd* q, int link) {
  Json joints = Json::array();
  for (int k = 0; k < robot.dof(); ++k) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(
        robot.movable_joints()[static_cast<std::size_t>(k)])];
    joints.push_back({{"name", j.name},
                      {"type", TypeName(j.type)},
                      {"lower", j.lower},
                      {"upper", j.upper},
                      {"velocity", j.velocity}});
  }
  Json doc = {{"joints", std::move(joints)}};
  if (q != nullptr) {
    const Eigen::Isometry3d pose =
        link == robot.tool_link() ? robot.TcpPose(*q) : robot.LinkPose(*q, link);
    Eigen::Quaterniond quat(pose.linear());
    if (quat.w() < 0.0) quat.coeffs() *= -1.0;  // One sign for the same rotation: w >= 0.
    const Eigen::Vector3d& p = pose.translation();
    doc["link"] = robot.links()[static_cast<std::size_t>(link)].name;
    doc["position"] = {p.x(), p.y(), p.z()};
    doc["orientation"] = {quat.w(), quat.x(), quat.y(), quat.z()};
  }
  fmt::print("{}", WriteJson(doc, JsonLayout{}));  // one line, shortest round-trip numbers
}

void RunRobot(const RobotArgs& a) {
  const RobotModel robot = RobotModel::LoadUrdf(a.urdf);
  for (const auto& w : robot.warnings()) fmt::print(stderr, "robosched: warning: {}\n", w);
  const int link = ResolveLink(robot, a.link);
  Eigen::VectorXd q;
  if (a.fk_given) q = JointValues(a.fk, robot);
  if (!a.fk_given && !a.link.empty()) {
    throw std::invalid_argument("--link needs --fk (the joint values to compute the pose at)");
  }
  const Eigen::VectorXd* qp = a.fk_given ? &q : nullptr;
  if (a.format == "json") {
    PrintJson(robot, qp, link);
  } else {
    PrintText(robot, qp, link);
  }
}

}  // namespace

void RegisterRobotCommands(CLI::App& app) {
  auto args = std::make_shared<RobotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "robot",
      "Inspect a URDF robot: list its movable joints (depth-first from the root, the order of "
      "joint vectors) with position limits (rad, or m for prismatic joints) and velocity limits "
      "(rad/s or m/s); with --fk, print a link's pose in the URDF's root frame (position in m, "
      "orientation as a unit quaternion (w, x, y, z)). Mesh paths resolve against the URDF's "
      "folder (docs/robot-model.md).");
  cmd->add_option("URDF", args->urdf,
                  "URDF file, e.g. experiments/robots/kuka_lwr4/kuka_lwr4.urdf (the default "
                  "robot)")
      ->required();
  cmd->add_option_function<std::vector<double>>(
         "--fk",
         [args](const std::vector<double>& v) {
           args->fk = v;
           args->fk_given = true;
         },
         "Joint values q1,...,qn for forward kinematics: one per movable joint, in the listed "
         "order, radians (metres for prismatic joints)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(FiniteNumber("radians, or metres for prismatic joints"));
  cmd->add_option("--link", args->link,
                  "Link whose pose --fk prints; default: the tool/TCP link (the robot's tool "
                  "link: for the default robot 'tcp', otherwise the tip of the longest chain of "
                  "revolute joints, continued through unique fixed children)");
  cmd->add_option("--format", args->format,
                  "text: a table with units; json: one object {\"joints\": [{\"name\", \"type\", "
                  "\"lower\", \"upper\", \"velocity\"}...], and with --fk \"link\", "
                  "\"position\": [x, y, z] (m), \"orientation\": [w, x, y, z]}")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
  cmd->callback([args] { RunRobot(*args); });
}

}  // namespace robosched::cli
