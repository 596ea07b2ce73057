#include "robosched/sim/workcell_robot.hpp"

#include <fmt/format.h>

#include <vector>

#include "robosched/behaviors/input_limits.hpp"
#include "robosched/planning/shape_distance.hpp"

namespace robosched {

planning::Tool WorkcellTool(const Workcell& w) {
  planning::Tool tool;
  tool.attach_link = w.tcp_link;
  tool.tcp = w.tcp_offset.ToIsometry();
  for (const ToolShape& s : w.tool_geometry) {
    tool.collision.push_back(
        s.kind == ToolShape::Kind::kBox
            ? planning::BoxShape(s.size_m, s.pose.ToIsometry())
            : planning::CylinderShape(s.radius_m, s.length_m, s.pose.ToIsometry()));
  }
  return tool;
}

std::optional<planning::SemanticDescription> WorkcellSrdf(const Workcell& w,
                                                          const planning::RobotModel& robot) {
  if (w.robot_srdf.empty()) return std::nullopt;
  planning::SemanticDescription srdf = planning::LoadSrdf(w.robot_srdf);
  planning::CheckAgainst(srdf, robot);
  return srdf;
}

planning::AllowedCollisionMatrix WorkcellAllowedCollisions(const Scenario& sc,
                                                           const planning::RobotModel& robot) {
  planning::AllowedCollisionMatrix acm;
  if (const auto srdf = WorkcellSrdf(sc.workcell, robot)) {
    planning::AddDisabledCollisions(*srdf, &acm);
  }
  auto known = [&](const std::string& name) {
    if (robot.LinkIndex(name) >= 0 || name == "tool") return true;
    if (sc.workcell.table && sc.workcell.table->id == name) return true;
    for (const auto& o : sc.workcell.obstacles) {
      if (o.id == name) return true;
    }
    return false;
  };
  std::vector<std::string> unknown;
  for (const auto& [a, b] : sc.workcell.allowed_collisions) {
    for (const std::string* n : {&a, &b}) {
      if (!known(*n)) unknown.push_back(input::Quote(*n));
    }
    acm.Allow(a, b);
  }
  if (!unknown.empty()) {
    throw planning::RobotModelError(fmt::format(
        "{}: robot.allowed_collisions names {} that robot {} ({}) does not have (expected its "
        "links, `tool`, the table or an obstacle id)",
        sc.source, fmt::join(unknown, ", "), input::Quote(robot.name()), robot.source()));
  }
  return acm;
}

std::optional<Eigen::VectorXd> JointAccelerationLimits(const RobotLimits& limits,
                                                       const planning::RobotModel& robot) {
  const std::vector<double>& a = limits.joint_accel_rad_per_s2;
  if (a.empty()) return std::nullopt;
  const auto n = static_cast<std::size_t>(robot.dof());
  if (a.size() == 1) return Eigen::VectorXd::Constant(robot.dof(), a.front());
  if (a.size() != n) {
    throw planning::RobotModelError(
        fmt::format("robot.joint_accel_rad_per_s2 has {} values, robot {} ({}) has {} joints "
                    "(expected one value, or one per joint)",
                    a.size(), input::Quote(robot.name()), robot.source(), n));
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), robot.dof());
}

}  // namespace robosched
