// The SRDF reader: MoveIt's own panda.srdf, robots written for the tests, and the errors of
// broken files (file, line, element).
#include "robosched/planning/srdf.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "robosched/planning/collision_scene.hpp"
#include "robosched/planning/xml_limits.hpp"

namespace robosched::planning {
namespace {

namespace fs = std::filesystem;

std::string Shared(const std::string& file) {
  return (fs::path(ROBOSCHED_SHARED_DIR) / "robots" / file).string();
}

std::string TestRobot(const std::string& file) {
  return (fs::path(ROBOSCHED_SOURCE_DIR) / "tests/planning/robots" / file).string();
}

/// The message of the RobotModelError that parsing `xml` throws ("" when it does not).
std::string ParseError(const std::string& xml) {
  try {
    ParseSrdf(xml, "test.srdf");
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "";
}

std::string Wrap(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + body + "\n</robot>\n";
}

TEST(SrdfTest, ReadsMoveItsPandaDescription) {
  const std::string srdf_path = Shared("franka_panda_pybullet/panda.srdf");
  if (!fs::exists(srdf_path)) GTEST_SKIP() << "no " << srdf_path;
  const SemanticDescription srdf = LoadSrdf(srdf_path);
  EXPECT_EQ(srdf.robot_name, "panda");
  ASSERT_EQ(srdf.groups.size(), 3u);
  const SrdfGroup* arm = srdf.FindGroup("panda_arm");
  ASSERT_NE(arm, nullptr);
  ASSERT_EQ(arm->chains.size(), 1u);
  EXPECT_EQ(arm->chains[0].first, "panda_link0");
  EXPECT_EQ(arm->chains[0].second, "panda_link8");
  const SrdfGroup* both = srdf.FindGroup("panda_arm_hand");
  ASSERT_NE(both, nullptr);
  EXPECT_EQ(both->subgroups, (std::vector<std::string>{"panda_arm", "hand"}));
  EXPECT_EQ(srdf.group_states.size(), 5u);  // ready, extended, transport, open, close
  EXPECT_EQ(srdf.disabled_collisions.size(), 34u);
  ASSERT_EQ(srdf.end_effectors.size(), 1u);
  EXPECT_EQ(srdf.end_effectors[0].parent_link, "panda_link8");
  EXPECT_EQ(srdf.passive_joints, (std::vector<std::string>{"panda_finger_joint2"}));

  const RobotModel robot = RobotModel::LoadUrdf(Shared("franka_panda_pybullet/panda.urdf"));
  EXPECT_NO_THROW(CheckAgainst(srdf, robot));
  // The named pose: the arm's seven joints; the fingers keep the fallback.
  const Eigen::VectorXd fallback = Eigen::VectorXd::Constant(robot.dof(), 0.01);
  const Eigen::VectorXd ready = GroupStateJoints(srdf, robot, "ready", fallback);
  EXPECT_DOUBLE_EQ(ready[1], -0.785);
  EXPECT_DOUBLE_EQ(ready[3], -2.356);
  EXPECT_DOUBLE_EQ(ready[6], 0.785);
  EXPECT_DOUBLE_EQ(ready[7], 0.01);
  EXPECT_DOUBLE_EQ(ready[8], 0.01);

  // disable_collisions reaches the collision scene as explicit pairs.
  AllowedCollisionMatrix acm;
  AddDisabledCollisions(srdf, &acm);
  EXPECT_EQ(acm.ExplicitPairs().size(), 34u);
  auto shared = std::make_shared<const RobotModel>(robot);
  CollisionScene scene(shared);
  EXPECT_FALSE(scene.IsCollisionAllowed("panda_link0", "panda_link3"));
  scene.AllowCollisions(acm);
  EXPECT_TRUE(scene.IsCollisionAllowed("panda_link0", "panda_link3"));
  EXPECT_TRUE(scene.IsCollisionAllowed("panda_link7", "panda_rightfinger"));
  EXPECT_FALSE(scene.IsCollisionAllowed("panda_link1", "panda_link7"));
}

TEST(SrdfTest, ThirdPartyKukaLoadsWithItsTestSrdf) {
  const std::string urdf = Shared("kuka_lwr4_bullet3/kuka.urdf");
  if (!fs::exists(urdf)) GTEST_SKIP() << "no " << urdf;
  const RobotModel robot = RobotModel::LoadUrdf(urdf);
  const SemanticDescription srdf = LoadSrdf(TestRobot("kuka_lwr4_bullet3/kuka.srdf"));
  EXPECT_NO_THROW(CheckAgainst(srdf, robot));
  const Eigen::VectorXd home =
      GroupStateJoints(srdf, robot, "home", Eigen::VectorXd::Zero(robot.dof()));
  EXPECT_DOUBLE_EQ(home[3], -1.5);
  AllowedCollisionMatrix acm;
  AddDisabledCollisions(srdf, &acm);
  EXPECT_TRUE(acm.IsExplicitlyAllowed(acm.Find("kuka_arm_5_link"), acm.Find("kuka_arm_7_link")));
}

/// The test arm's forearm_link and wrist_2_link overlap wherever the joints are: only the SRDF
/// (or an allowed pair) makes its configurations collision-free.
TEST(SrdfTest, AlwaysOverlappingPairIsFreeOnlyWithTheSrdf) {
  auto robot = std::make_shared<const RobotModel>(
      RobotModel::LoadUrdf(TestRobot("overlap_arm/overlap_arm.urdf")));
  const SemanticDescription srdf = LoadSrdf(TestRobot("overlap_arm/overlap_arm.srdf"));
  CheckAgainst(srdf, *robot);
  CollisionScene without(robot);
  CollisionScene with(robot);
  AllowedCollisionMatrix acm;
  AddDisabledCollisions(srdf, &acm);
  with.AllowCollisions(acm);
  const Eigen::VectorXd home =
      GroupStateJoints(srdf, *robot, "home", Eigen::VectorXd::Zero(robot->dof()));
  for (const double wrist : {-1.5, -0.4, 0.0, 0.9, 1.9}) {
    Eigen::VectorXd q = home;
    q[3] = wrist;
    q[4] = wrist;
    SCOPED_TRACE(wrist);
    const CollisionReport r = without.CheckState(q);
    EXPECT_TRUE(r.collision);
    EXPECT_TRUE((r.body_a == "forearm_link" && r.body_b == "wrist_2_link") ||
                (r.body_a == "wrist_2_link" && r.body_b == "forearm_link"))
        << r.body_a << " / " << r.body_b;
    EXPECT_FALSE(with.InCollision(q));
  }
}

TEST(SrdfTest, BrokenFilesNameTheLineAndElement) {
  std::string e = ParseError(Wrap("<group name=\"arm\">\n<chain base_link=\"a\"/>\n</group>"));
  EXPECT_NE(e.find("test.srdf:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("<chain> needs a 'tip_link' attribute"), std::string::npos) << e;

  e = ParseError(Wrap("<disable_collision link1=\"a\" link2=\"b\"/>"));
  EXPECT_NE(e.find("test.srdf:3: unknown SRDF element <disable_collision>"), std::string::npos)
      << e;

  e =
      ParseError(Wrap("<group_state name=\"home\" group=\"arm\">\n<joint name=\"j1\" "
                      "value=\"zero\"/>\n</group_state>"));
  EXPECT_NE(e.find("test.srdf:4: <joint> value='zero': expected a finite number"),
            std::string::npos)
      << e;

  e = ParseError(Wrap("<disable_collisions link1=\"a\" link2=\"a\"/>"));
  EXPECT_NE(e.find("test.srdf:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("names link 'a' twice"), std::string::npos) << e;

  e =
      ParseError(Wrap("<group_state name=\"s\" group=\"g\"/>\n<group_state name=\"s\" "
                      "group=\"g\"/>"));
  EXPECT_NE(e.find("test.srdf:4: group_state 's' is defined twice"), std::string::npos) << e;

  e = ParseError("<robot name=\"r\">\n<group name=\"arm\">\n</robot>\n");
  EXPECT_NE(e.find("test.srdf:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed XML"), std::string::npos) << e;

  e = ParseError("<?xml version=\"1.0\"?>\n<srdf/>\n");
  EXPECT_NE(e.find("expected a <robot> root element (SRDF)"), std::string::npos) << e;
}

TEST(SrdfTest, TheUrdfsDepthAndSizeLimitsHold) {
  std::string deep = "<robot name=\"r\">\n";
  for (int i = 0; i < 200; ++i) deep += "<group name=\"g\">";
  const std::string e = ParseError(deep);
  EXPECT_NE(e.find("test.srdf:2: element <group> is nested 65 deep, more than the SRDF file "
                   "limit of 64 levels"),
            std::string::npos)
      << e;
  const std::string big = Wrap(std::string(XmlLimits{}.max_file_bytes, ' '));
  EXPECT_NE(ParseError(big).find("more than the SRDF file limit"), std::string::npos);
}

TEST(SrdfTest, NamesTheRobotDoesNotHaveAreListedWithTheirLines) {
  const RobotModel robot = RobotModel::LoadUrdf(TestRobot("overlap_arm/overlap_arm.urdf"));
  const SemanticDescription srdf = ParseSrdf(
      Wrap("<group name=\"arm\"><chain base_link=\"base_link\" tip_link=\"tool0\"/></group>\n"
           "<disable_collisions link1=\"forearm_link\" link2=\"wrist_9_link\"/>\n"
           "<group_state name=\"home\" group=\"legs\"><joint name=\"knee\" value=\"0\"/>"
           "</group_state>"),
      "test.srdf");
  try {
    CheckAgainst(srdf, robot);
    FAIL() << "unknown names accepted";
  } catch (const RobotModelError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("test.srdf: 4 name(s) not in robot 'overlap_arm'"), std::string::npos) << m;
    EXPECT_NE(m.find("line 3: chain tip link 'tool0'"), std::string::npos) << m;
    EXPECT_NE(m.find("line 4: disable_collisions link 'wrist_9_link'"), std::string::npos) << m;
    EXPECT_NE(m.find("line 5: group_state's group 'legs'"), std::string::npos) << m;
    EXPECT_NE(m.find("line 5: group_state joint 'knee'"), std::string::npos) << m;
  }
}

TEST(SrdfTest, GroupStatesAreCheckedAgainstTheJointLimits) {
  const RobotModel robot = RobotModel::LoadUrdf(TestRobot("overlap_arm/overlap_arm.urdf"));
  const SemanticDescription srdf =
      ParseSrdf(Wrap("<group name=\"arm\"><joint name=\"elbow_joint\"/></group>\n"
                     "<group_state name=\"bent\" group=\"arm\"><joint name=\"elbow_joint\" "
                     "value=\"2.7\"/></group_state>"),
                "test.srdf");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(robot.dof());
  try {
    GroupStateJoints(srdf, robot, "bent", zero);
    FAIL() << "a value outside the limits accepted";
  } catch (const RobotModelError& e) {
    EXPECT_NE(std::string(e.what()).find("test.srdf:4: group_state 'bent': joint 'elbow_joint' "
                                         "= 2.7 is outside its limits [-2.6, 2.6]"),
              std::string::npos)
        << e.what();
  }
  try {
    GroupStateJoints(srdf, robot, "ready", zero);
    FAIL() << "an unknown state accepted";
  } catch (const RobotModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no group_state 'ready' (robot.home_joints); the file "
                                         "has 'bent'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosched::planning
