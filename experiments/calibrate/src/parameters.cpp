#include "robosched/calibrate/parameters.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace robosched::calibrate {
namespace {

using Getter = std::function<double(const Scenario&, const std::string&)>;
using Setter = std::function<void(Scenario&, const std::string&, double)>;

/// The getter and setter of a robot.* parameter: a member of RobotLimits.
std::pair<Getter, Setter> Robot(double RobotLimits::*member) {
  return {[member](const Scenario& s, const std::string&) { return s.limits.*member; },
          [member](Scenario& s, const std::string&, double v) { s.limits.*member = v; }};
}

DeployArea* FindArea(Scenario& s, const std::string& id) {
  for (DeployArea& a : s.deploy_areas)
    if (a.id == id) return &a;
  return nullptr;
}
const DeployArea* FindArea(const Scenario& s, const std::string& id) {
  return FindArea(const_cast<Scenario&>(s), id);
}

double Yaw(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

/// The getter and setter of deploy_areas.ID.x / .y (axis 0, 1) or .yaw (axis 2, about world z,
/// keeping the area's tilt).
std::pair<Getter, Setter> Deploy(int axis) {
  return {
      [axis](const Scenario& s, const std::string& id) {
        const DeployArea* a = FindArea(s, id);
        return axis < 2 ? a->pose.position[axis] : Yaw(a->pose.orientation);
      },
      [axis](Scenario& s, const std::string& id, double v) {
        DeployArea* a = FindArea(s, id);
        if (axis < 2) {
          a->pose.position[axis] = v;
          return;
        }
        const double turn = v - Yaw(a->pose.orientation);
        a->pose.orientation =
            (Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * a->pose.orientation).normalized();
      }};
}

ParameterInfo Entry(std::string name, double lower, double upper, std::string unit,
                    std::string meaning, bool relative, bool log_spread,
                    std::pair<Getter, Setter> access) {
  return {std::move(name),         lower,    upper,      std::move(unit),
          std::move(meaning),      relative, log_spread, std::move(access.first),
          std::move(access.second)};
}

constexpr bool kAbsolute = false, kRelative = true, kLinear = false, kLog = true;

}  // namespace

const std::vector<ParameterInfo>& ParameterRegistry() {
  // One line per parameter: name, bounds, unit, meaning, bounds relative to the start, spread.
  // clang-format off
  static const std::vector<ParameterInfo> kRegistry = {
      Entry("robot.linear_speed_m_per_s", 1e-3, 2.0, "m/s", "TCP speed limit", kAbsolute, kLog, Robot(&RobotLimits::linear_speed_m_per_s)),
      Entry("robot.angular_speed_rad_per_s", 1e-2, 10.0, "rad/s", "TCP turning-speed limit", kAbsolute, kLog, Robot(&RobotLimits::angular_speed_rad_per_s)),
      Entry("robot.grasp_s", 0.0, 30.0, "s", "time to close the gripper", kAbsolute, kLinear, Robot(&RobotLimits::grasp_s)),
      Entry("robot.release_s", 0.0, 30.0, "s", "time to open the gripper", kAbsolute, kLinear, Robot(&RobotLimits::release_s)),
      Entry("robot.linear_accel_m_per_s2", 1e-3, 10.0, "m/s^2", "TCP acceleration limit (0 in a scenario: unlimited)", kAbsolute, kLog, Robot(&RobotLimits::linear_accel_m_per_s2)),
      Entry("robot.angular_accel_rad_per_s2", 1e-3, 100.0, "rad/s^2", "TCP turning acceleration limit (0: unlimited)", kAbsolute, kLog, Robot(&RobotLimits::angular_accel_rad_per_s2)),
      Entry("robot.switch_overhead_s", 0.0, 120.0, "s", "time added to every switch that deposits or regrasps", kAbsolute, kLinear, Robot(&RobotLimits::switch_overhead_s)),
      Entry("deploy_areas.ID.x", -0.2, 0.2, "m", "deploy area slot 0, world x", kRelative, kLinear, Deploy(0)),
      Entry("deploy_areas.ID.y", -0.2, 0.2, "m", "deploy area slot 0, world y", kRelative, kLinear, Deploy(1)),
      Entry("deploy_areas.ID.yaw", -std::numbers::pi, std::numbers::pi, "rad", "deploy area turn about world z", kRelative, kLinear, Deploy(2)),
  };
  // clang-format on
  return kRegistry;
}

Parameter ResolveParameter(std::string_view name, const std::vector<Scenario>& scenarios) {
  Parameter p;
  p.name = std::string(name);
  constexpr std::string_view kDeploy = "deploy_areas.";
  for (const ParameterInfo& info : ParameterRegistry()) {
    if (info.name == name) {
      p.info = &info;
      break;
    }
    if (!info.name.starts_with(kDeploy) || !name.starts_with(kDeploy)) continue;
    const std::string_view leaf = std::string_view(info.name).substr(kDeploy.size() + 2);  // .x
    const std::string_view rest = name.substr(kDeploy.size());
    if (rest.size() > leaf.size() && rest.ends_with(leaf)) {
      p.info = &info;
      p.id = std::string(rest.substr(0, rest.size() - leaf.size()));
      break;
    }
  }
  if (p.info == nullptr) {
    std::vector<std::string> names;
    for (const ParameterInfo& info : ParameterRegistry()) names.push_back(info.name);
    throw std::invalid_argument(
        fmt::format("unknown parameter '{}'; expected one of {} (ID: a deploy area's id)", name,
                    fmt::join(names, ", ")));
  }
  for (const Scenario& s : scenarios) {
    if (!p.id.empty() && FindArea(s, p.id) == nullptr)
      throw std::invalid_argument(
          fmt::format("parameter '{}': scenario {} has no deploy area '{}'", name, s.source, p.id));
  }
  p.start = scenarios.empty() ? 0.0 : p.Get(scenarios.front());
  p.lower = p.info->relative ? p.start + p.info->lower : p.info->lower;
  p.upper = p.info->relative ? p.start + p.info->upper : p.info->upper;
  return p;
}

}  // namespace robosched::calibrate
