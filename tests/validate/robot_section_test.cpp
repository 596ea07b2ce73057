// The scenario's robot section for a user's own robot: srdf, home_joints as a state name,
// allowed_collisions, tcp and tool_geometry, and their errors (file, line, field).
#include <gtest/gtest.h>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/sim/workcell_robot.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

std::string RobotSection(const std::string& lines) {
  return "name: r\nrobot:\n  home: {position: [0.4, 0, 0.4], orientation: [0, 1, 0, 0]}\n" + lines +
         "jobs:\n  - {id: A, burst_s: 1}\n";
}

std::string ParseError(const std::string& lines) {
  try {
    testing::ScenarioFromText(RobotSection(lines));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RobotSectionTest, ReadsTheOwnRobotKeys) {
  const Scenario sc = testing::ScenarioFromText(
      RobotSection("  home_joints: ready\n"
                   "  allowed_collisions: [[link_5, link_7], [tool, table]]\n"
                   "  tcp: {link: flange, offset: {position: [0, 0, 0.1], orientation: [0, 0, 0, "
                   "1]}}\n"
                   "  tool_geometry:\n"
                   "    - {box: [0.06, 0.1, 0.05], pose: {position: [0, 0, 0.03]}}\n"
                   "    - {cylinder: {radius: 0.01, length: 0.08}}\n"));
  const Workcell& w = sc.workcell;
  EXPECT_EQ(w.home_state, "ready");
  EXPECT_TRUE(w.home_joints.empty());
  ASSERT_EQ(w.allowed_collisions.size(), 2u);
  EXPECT_EQ(w.allowed_collisions[1].first, "tool");
  EXPECT_EQ(w.tcp_link, "flange");
  EXPECT_DOUBLE_EQ(w.tcp_offset.position.z(), 0.1);
  ASSERT_EQ(w.tool_geometry.size(), 2u);
  EXPECT_EQ(w.tool_geometry[1].kind, ToolShape::Kind::kCylinder);
  const planning::Tool tool = WorkcellTool(w);
  EXPECT_EQ(tool.attach_link, "flange");
  EXPECT_TRUE(tool.tcp.translation().isApprox(Eigen::Vector3d(0, 0, 0.1)));
  ASSERT_EQ(tool.collision.size(), 2u);
  EXPECT_EQ(tool.collision[0].kind, planning::Geometry::Kind::kBox);
  EXPECT_DOUBLE_EQ(tool.collision[1].length, 0.08);
}

TEST(RobotSectionTest, ErrorsNameTheLineAndField) {
  EXPECT_NE(ParseError("  allowed_collisions: [[a, b, c]]\n")
                .find("test.yaml:4: field 'robot.allowed_collisions[0]': expected a pair"),
            std::string::npos);
  EXPECT_NE(ParseError("  allowed_collisions: [[a, a]]\n").find("names link 'a' twice"),
            std::string::npos);
  EXPECT_NE(ParseError("  tcp: {offset: {position: [0, 0, 0.1]}}\n").find("robot.tcp.link"),
            std::string::npos);
  EXPECT_NE(ParseError("  tool_geometry: [{box: [0.1, 0.1, 0.1], cylinder: {radius: 0.1, "
                       "length: 0.1}}]\n")
                .find("expected exactly one of box"),
            std::string::npos);
  EXPECT_NE(ParseError("  tool_geometry: [{cylinder: {radius: 0, length: 0.1}}]\n")
                .find("robot.tool_geometry[0].cylinder.radius"),
            std::string::npos);
  EXPECT_NE(ParseError("  srdf: missing.srdf\n").find("field 'robot.srdf'"), std::string::npos);
}

}  // namespace
}  // namespace robosched
