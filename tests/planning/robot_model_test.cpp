// URDF loading and forward kinematics: the default robot against hand-computed poses, the
// Jacobian against finite differences, the third-party robots, and bad input.
#include "robosched/planning/robot_model.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>

namespace robosched::planning {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::string DefaultUrdf() {
  return std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf";
}
std::string SharedRobots() { return std::string(ROBOSCHED_SHARED_DIR) + "/robots"; }

const RobotModel& Lwr() {
  static const RobotModel robot = RobotModel::LoadUrdf(DefaultUrdf());
  return robot;
}

Eigen::VectorXd Q(std::initializer_list<double> deg) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(deg.size()));
  int i = 0;
  for (double d : deg) q[i++] = d * kDeg;
  return q;
}

void ExpectPose(const Eigen::Isometry3d& pose, const Eigen::Vector3d& p,
                const Eigen::Quaterniond& q, double tol = 1e-9) {
  EXPECT_LT((pose.translation() - p).norm(), tol)
      << "position " << pose.translation().transpose() << " expected " << p.transpose();
  const Eigen::Quaterniond got(pose.linear());
  EXPECT_LT(got.angularDistance(q), tol)
      << "orientation w,x,y,z " << got.w() << " " << got.x() << " " << got.y() << " " << got.z();
}

std::string ErrorOf(const std::string& xml, const std::string& base_dir = ".",
                    const std::string& source = "test.urdf", Tool tool = {}) {
  try {
    RobotModel::ParseUrdf(xml, source, base_dir, std::move(tool));
  } catch (const RobotModelError& e) {
    return e.what();
  }
  return "(no error)";
}

// ---------------------------------------------------------------- the default robot

TEST(DefaultRobot, StructureAndLimits) {
  const RobotModel& r = Lwr();
  EXPECT_EQ(r.name(), "kuka_lwr4");
  ASSERT_EQ(r.dof(), 7);
  EXPECT_EQ(r.links().front().name, "lwr_link_0");
  EXPECT_EQ(r.links()[static_cast<std::size_t>(r.tool_link())].name, "tcp");
  EXPECT_EQ(r.tool().attach_link, "tcp");
  const double lim[] = {170, 120, 170, 120, 170, 120, 170};
  const double vel[] = {1.92, 1.92, 2.23, 2.23, 3.56, 3.21, 3.21};
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ()};
  for (int k = 0; k < 7; ++k) {
    const Joint& j =
        r.joints()[static_cast<std::size_t>(r.movable_joints()[static_cast<std::size_t>(k)])];
    EXPECT_EQ(j.name, "lwr_joint_" + std::to_string(k + 1));
    EXPECT_EQ(j.dof_index, k);
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_NEAR(j.upper, lim[k] * kDeg, 1e-5);
    EXPECT_NEAR(j.lower, -lim[k] * kDeg, 1e-5);
    EXPECT_DOUBLE_EQ(j.velocity, vel[k]);
    EXPECT_EQ(j.axis, axes[k]);
  }
  EXPECT_NEAR(r.velocity_limits()[4], 3.56, 1e-12);
  EXPECT_TRUE(r.warnings().empty());
  // Only primitives, ~0.06-0.07 m radius; the gripper is boxes.
  for (const Link& l : r.links()) {
    for (const Geometry& g : l.collision) {
      EXPECT_NE(g.kind, Geometry::Kind::kMesh) << l.name;
      if (g.kind == Geometry::Kind::kCylinder && l.name != "lwr_link_7" && l.name != "lwr_link_6") {
        EXPECT_GE(g.radius, 0.06);
        EXPECT_LE(g.radius, 0.07);
      }
    }
  }
  const Link& gripper = r.links()[static_cast<std::size_t>(r.LinkIndex("tool_link"))];
  ASSERT_EQ(gripper.collision.size(), 3u);
  for (const Geometry& g : gripper.collision) EXPECT_EQ(g.kind, Geometry::Kind::kBox);
}

TEST(DefaultRobot, LinksAndJointsAreOrderedParentsFirst) {
  const RobotModel& r = Lwr();
  for (std::size_t l = 1; l < r.links().size(); ++l) {
    const Joint& pj = r.joints()[static_cast<std::size_t>(r.links()[l].parent_joint)];
    EXPECT_LT(pj.parent_link, static_cast<int>(l));
    EXPECT_EQ(pj.child_link, static_cast<int>(l));
  }
  for (std::size_t j = 0; j < r.joints().size(); ++j) {
    const int parent_joint =
        r.links()[static_cast<std::size_t>(r.joints()[j].parent_link)].parent_joint;
    EXPECT_LT(parent_joint, static_cast<int>(j));
  }
}

/// The default robot's TCP frame is the flange's turned 180 degrees about z.
const Eigen::Quaterniond kTcpTurn(0, 0, 0, 1);

TEST(DefaultRobot, ZeroPoseIsStraightUp) {
  const RobotModel& r = Lwr();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  // 0.11 + 0.20 + 0.20 + 0.20 + 0.20 + 0.19 + 0.078 = 1.178 to the flange, + 0.12 to the TCP.
  ExpectPose(r.TcpPose(q), {0, 0, 1.298}, kTcpTurn);
  ExpectPose(r.LinkPose(q, r.LinkIndex("lwr_link_7")), {0, 0, 1.178},
             Eigen::Quaterniond::Identity());
  ExpectPose(r.LinkPose(q, r.LinkIndex("lwr_link_2")), {0, 0, 0.31},
             Eigen::Quaterniond::Identity());
  ExpectPose(r.LinkPose(q, r.LinkIndex("lwr_link_4")), {0, 0, 0.71},
             Eigen::Quaterniond::Identity());
  ExpectPose(r.LinkPose(q, r.LinkIndex("lwr_link_6")), {0, 0, 1.10},
             Eigen::Quaterniond::Identity());
}

TEST(DefaultRobot, HandWorkedConfigurations) {
  const RobotModel& r = Lwr();
  const double s = std::sqrt(0.5);
  // j1 = 90 deg turns the whole arm about z; the straight arm stays on the axis.
  ExpectPose(r.TcpPose(Q({90, 0, 0, 0, 0, 0, 0})), {0, 0, 1.298},
             Eigen::Quaterniond(s, 0, 0, s) * kTcpTurn);
  // j2 = 90 deg folds everything above the shoulder (z = 0.31) to horizontal along +x:
  // 0.40 + 0.39 + 0.078 + 0.12 = 0.988 m out, TCP z axis along +x.
  ExpectPose(r.TcpPose(Q({0, 90, 0, 0, 0, 0, 0})), {0.988, 0, 0.31},
             Eigen::Quaterniond(s, 0, s, 0) * kTcpTurn);
  // ... and j1 = 90 deg swings that to +y.
  ExpectPose(r.TcpPose(Q({90, 90, 0, 0, 0, 0, 0})), {0, 0.988, 0.31},
             Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY())) *
                 kTcpTurn);
  // Upper arm horizontal, elbow -90 deg: the forearm points up from the elbow at (0.4, 0, 0.31).
  ExpectPose(r.TcpPose(Q({0, 90, 0, -90, 0, 0, 0})), {0.40, 0, 0.31 + 0.588}, kTcpTurn);
  ExpectPose(r.LinkPose(Q({0, 90, 0, -90, 0, 0, 0}), r.LinkIndex("lwr_link_4")), {0.40, 0, 0.31},
             Eigen::Quaterniond::Identity());
  // j2 = 90, j4 = -90, j6 = 90: the tool points along +x again from the wrist at
  // (0.4, 0, 0.31 + 0.39).
  ExpectPose(r.TcpPose(Q({0, 90, 0, -90, 0, 90, 0})), {0.40 + 0.198, 0, 0.70},
             Eigen::Quaterniond(s, 0, s, 0) * kTcpTurn);
  // j2 = 90, j3 = 90: the rest of the arm is along +x, and j3 turns the frames about x only.
  ExpectPose(r.TcpPose(Q({0, 90, 90, 0, 0, 0, 0})), {0.988, 0, 0.31},
             Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ())) *
                 kTcpTurn);
  // Tool pointing down: j2 + j4 + j6 = 180 deg. Elbow 0.4 (sin 30, 0, cos 30) above the shoulder,
  // forearm horizontal (+x), wrist turns the flange straight down: flange Ry(180 deg), TCP
  // Ry(180) Rz(180) = Rx(180), the workcell's "pointing down" (0, 1, 0, 0).
  const Eigen::Vector3d elbow(0.4 * 0.5, 0, 0.31 + 0.4 * std::sqrt(3.0) / 2);
  ExpectPose(r.TcpPose(Q({0, 30, 0, 60, 0, 90, 0})), elbow + Eigen::Vector3d(0.39, 0, -0.198),
             Eigen::Quaterniond(0, 1, 0, 0));
  ExpectPose(r.LinkPose(Q({0, 30, 0, 60, 0, 90, 0}), r.LinkIndex("lwr_link_7")),
             elbow + Eigen::Vector3d(0.39, 0, -0.078), Eigen::Quaterniond(0, 0, 1, 0));
}

TEST(DefaultRobot, ForwardKinematicsOfAllLinksMatchesLinkPose) {
  const RobotModel& r = Lwr();
  const Eigen::VectorXd q = Q({10, -20, 30, 40, -50, 60, -70});
  std::vector<Eigen::Isometry3d> poses;
  r.ForwardKinematics(q, &poses);
  ASSERT_EQ(poses.size(), r.links().size());
  for (std::size_t l = 0; l < poses.size(); ++l) {
    EXPECT_TRUE(poses[l].isApprox(r.LinkPose(q, static_cast<int>(l)), 1e-12)) << l;
  }
  EXPECT_TRUE(poses[static_cast<std::size_t>(r.tool_link())].isApprox(r.TcpPose(q), 1e-12));
  EXPECT_TRUE(poses[static_cast<std::size_t>(r.LinkIndex("lwr_link_7"))].isApprox(
      r.TcpPose(q) * kTcpTurn.inverse() * Eigen::Translation3d(0, 0, -0.12), 1e-12));
  EXPECT_THROW(r.ForwardKinematics(Eigen::VectorXd::Zero(6), &poses), std::invalid_argument);
}

TEST(DefaultRobot, JacobianMatchesFiniteDifferences) {
  const RobotModel& r = Lwr();
  for (const Eigen::VectorXd& q : {Q({10, -20, 30, 40, -50, 60, -70}), Q({0, 30, 0, 60, 0, 90, 0}),
                                   Q({-80, 5, 120, -100, 3, -45, 160})}) {
    const auto jac = r.TcpJacobian(q);
    ASSERT_EQ(jac.cols(), 7);
    const Eigen::Isometry3d t0 = r.TcpPose(q);
    const double h = 1e-6;
    for (int k = 0; k < 7; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Eigen::Isometry3d tp = r.TcpPose(qp), tm = r.TcpPose(qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd d(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d w = d.angle() * d.axis() / (2 * h);
      EXPECT_LT((jac.block<3, 1>(0, k) - v).norm(), 1e-6) << "joint " << k;
      EXPECT_LT((jac.block<3, 1>(3, k) - w).norm(), 1e-6) << "joint " << k;
    }
    Eigen::Isometry3d tcp;
    Eigen::Matrix<double, 6, Eigen::Dynamic> j2;
    r.TcpJacobian(q, &tcp, &j2);
    EXPECT_TRUE(j2.isApprox(jac, 1e-14));
    EXPECT_TRUE(tcp.isApprox(t0, 1e-14));
  }
}

TEST(DefaultRobot, WithinLimitsAndAdjacentPairs) {
  const RobotModel& r = Lwr();
  EXPECT_TRUE(r.WithinLimits(Eigen::VectorXd::Zero(7)));
  EXPECT_FALSE(r.WithinLimits(Q({0, 121, 0, 0, 0, 0, 0})));
  EXPECT_TRUE(r.WithinLimits(r.upper_limits()));
  const auto pairs = r.AdjacentLinkPairs();
  auto has = [&](const std::string& a, const std::string& b) {
    int ia = r.LinkIndex(a), ib = r.LinkIndex(b);
    return std::find(pairs.begin(), pairs.end(),
                     std::make_pair(std::min(ia, ib), std::max(ia, ib))) != pairs.end();
  };
  EXPECT_TRUE(has("lwr_link_0", "lwr_link_1"));
  EXPECT_TRUE(has("lwr_link_6", "lwr_link_7"));
  EXPECT_TRUE(has("lwr_link_7", "tool_link"));  // Fixed joint.
  EXPECT_TRUE(has("lwr_link_6", "tool_link"));  // Through the fixed joint to the flange.
  EXPECT_FALSE(has("lwr_link_1", "lwr_link_3"));
  EXPECT_FALSE(has("lwr_link_5", "tool_link"));
  for (const auto& [a, b] : pairs) EXPECT_LT(a, b);
}

TEST(DefaultRobot, ExplicitToolAndUnknownAttachLink) {
  Tool tool;
  tool.attach_link = "lwr_link_7";
  tool.tcp.translation() = Eigen::Vector3d(0, 0, 0.05);
  const RobotModel r = RobotModel::LoadUrdf(DefaultUrdf(), tool);
  EXPECT_EQ(r.tool_link(), r.LinkIndex("lwr_link_7"));
  ExpectPose(r.TcpPose(Eigen::VectorXd::Zero(7)), {0, 0, 1.228}, Eigen::Quaterniond::Identity());
  tool.attach_link = "no_such_link";
  try {
    RobotModel::LoadUrdf(DefaultUrdf(), tool);
    FAIL() << "expected an error";
  } catch (const RobotModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_link"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("kuka_lwr4.urdf"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.LinkIndex("no_such_link"), -1);
}

// ---------------------------------------------------------------- third-party robots

TEST(ThirdPartyRobots, KukaLwrBullet3LoadsWithBinaryStlMeshes) {
  if (!std::filesystem::exists(std::string(ROBOSCHED_SHARED_DIR) + "/robots"))
    GTEST_SKIP() << "third-party robots not found (configure with -DROBOSCHED_SHARED_DIR=...)";

  const RobotModel r = RobotModel::LoadUrdf(SharedRobots() + "/kuka_lwr4_bullet3/kuka.urdf");
  ASSERT_EQ(r.dof(), 7);
  EXPECT_EQ(r.links().front().name, "calib_kuka_arm_base_link");
  EXPECT_EQ(r.links()[static_cast<std::size_t>(r.tool_link())].name, "kuka_arm_7_link");
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(
        r.joints()[static_cast<std::size_t>(r.movable_joints()[static_cast<std::size_t>(k)])].name,
        "kuka_arm_" + std::to_string(k) + "_joint");
  }
  EXPECT_NEAR(r.upper_limits()[1], 1.571, 1e-3);
  EXPECT_NEAR(r.velocity_limits()[5], 3.142, 1e-3);
  // README: offsets along z 0.11, 0.20, 0.20, 0.20, 0.20, 0.19, 0.078.
  const double sum = 0.11 + 0.20 + 0.20 + 0.20 + 0.20 + 0.19 + 0.078;
  ExpectPose(r.TcpPose(Eigen::VectorXd::Zero(7)), {0, 0, sum}, Eigen::Quaterniond::Identity());
  int meshes = 0;
  for (const Link& l : r.links()) {
    for (const Geometry& g : l.collision) {
      ASSERT_EQ(g.kind, Geometry::Kind::kMesh) << l.name;
      ASSERT_TRUE(g.mesh);
      EXPECT_GE(g.mesh->triangles.size(), 44u) << g.mesh->source;
      EXPECT_LE(g.mesh->triangles.size(), 118u) << g.mesh->source;
      EXPECT_NE(g.mesh->source.find("convex"), std::string::npos);
      for (const auto& t : g.mesh->triangles) {
        for (int v : t) ASSERT_LT(v, static_cast<int>(g.mesh->vertices.size()));
      }
      ++meshes;
    }
  }
  EXPECT_EQ(meshes, 8);
}

/// Reads the panda's joint origins straight from the file text (independent of urdfdom).
Eigen::Isometry3d PandaChainFromText(const std::string& path, const std::string& last_joint) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const std::regex joint(R"re(<joint name="([^"]+)"[\s\S]*?</joint>)re");
  const std::regex origin(R"re(<origin rpy="([^"]+)" xyz="([^"]+)"/>)re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), joint);
       it != std::sregex_iterator(); ++it) {
    const std::string body = (*it)[0];
    std::smatch m;
    if (!std::regex_search(body, m, origin)) continue;
    double r, p, y, x, yy, z;
    std::istringstream(m[1].str()) >> r >> p >> y;
    std::istringstream(m[2].str()) >> x >> yy >> z;
    Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
    o.translation() = Eigen::Vector3d(x, yy, z);
    o.linear() = (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t = t * o;
    if ((*it)[1] == last_joint) break;
  }
  return t;
}

TEST(ThirdPartyRobots, FrankaPandaLoadsWithObjMeshesAndPackagePaths) {
  if (!std::filesystem::exists(std::string(ROBOSCHED_SHARED_DIR) + "/robots"))
    GTEST_SKIP() << "third-party robots not found (configure with -DROBOSCHED_SHARED_DIR=...)";

  const std::string path = SharedRobots() + "/franka_panda_pybullet/panda.urdf";
  const RobotModel r = RobotModel::LoadUrdf(path);
  ASSERT_EQ(r.dof(), 9);  // 7 arm joints and two prismatic fingers (independent dofs).
  const char* names[] = {"panda_joint1", "panda_joint2",        "panda_joint3",
                         "panda_joint4", "panda_joint5",        "panda_joint6",
                         "panda_joint7", "panda_finger_joint1", "panda_finger_joint2"};
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(
        r.joints()[static_cast<std::size_t>(r.movable_joints()[static_cast<std::size_t>(k)])].name,
        names[k]);
  }
  EXPECT_EQ(r.joints()[static_cast<std::size_t>(r.movable_joints()[7])].type,
            JointType::kPrismatic);
  EXPECT_NEAR(r.upper_limits()[7], 0.04, 1e-12);
  EXPECT_NEAR(r.lower_limits()[3], -3.1416, 1e-12);
  EXPECT_NEAR(r.upper_limits()[5], 3.8223, 1e-12);
  // The default tool: past the last revolute joint through the unique fixed children.
  EXPECT_EQ(r.links()[static_cast<std::size_t>(r.tool_link())].name, "panda_grasptarget");
  // Visual meshes are not shipped: warnings, not errors.
  EXPECT_FALSE(r.warnings().empty());
  EXPECT_NE(r.warnings().front().find("visual mesh"), std::string::npos);
  // Zero pose: the composition of the joint origins read from the file, and the known value
  // (flange 0.088 m forward, 0.333 + 0.316 + 0.384 - 0.107 = 0.926 m up, pointing down).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(9);
  const Eigen::Isometry3d link8 = r.LinkPose(zero, r.LinkIndex("panda_link8"));
  EXPECT_TRUE(link8.isApprox(PandaChainFromText(path, "panda_joint8"), 1e-9));
  EXPECT_LT((link8.translation() - Eigen::Vector3d(0.088, 0, 0.926)).norm(), 1e-9);
  EXPECT_LT((link8.linear() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_LT((r.TcpPose(zero).translation() - Eigen::Vector3d(0.088, 0, 0.821)).norm(), 1e-9);
  // Prismatic finger: moves along its axis.
  Eigen::VectorXd q = zero;
  q[7] = 0.03;
  const int left = r.LinkIndex("panda_leftfinger");
  EXPECT_NEAR((r.LinkPose(q, left).translation() - r.LinkPose(zero, left).translation()).norm(),
              0.03, 1e-12);
  for (const Link& l : r.links()) {
    for (const Geometry& g : l.collision) {
      ASSERT_EQ(g.kind, Geometry::Kind::kMesh);
      EXPECT_NE(g.mesh->source.find("meshes/collision/"), std::string::npos);
      EXPECT_GT(g.mesh->triangles.size(), 10u);
    }
  }
}

// ---------------------------------------------------------------- bad input

constexpr const char* kTwoLinks = R"(<robot name="r">
  <link name="a"/>
  <joint name="j" type="%TYPE%">
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>%LIMIT%
  </joint>
  <link name="b">%GEOM%</link>
</robot>)";

std::string TwoLinks(const std::string& type, const std::string& limit, const std::string& geom) {
  std::string s = kTwoLinks;
  s.replace(s.find("%TYPE%"), 6, type);
  s.replace(s.find("%LIMIT%"), 7, limit);
  s.replace(s.find("%GEOM%"), 6, geom);
  return s;
}
const std::string kLimit = R"(<limit lower="-1" upper="1" effort="1" velocity="2"/>)";

TEST(BadUrdf, MalformedXmlNamesFileAndLine) {
  const std::string e = ErrorOf("<robot name=\"r\">\n  <link name=\"a\">\n</robot>", ".", "x.urdf");
  EXPECT_NE(e.find("x.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed XML"), std::string::npos) << e;
  EXPECT_NE(e.find("line"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("<notarobot/>").find("<robot>"), std::string::npos);
}

TEST(BadUrdf, JointWithoutLimitsNamesTheJoint) {
  const std::string e = ErrorOf(TwoLinks("revolute", "", ""));
  EXPECT_NE(e.find("'j'"), std::string::npos) << e;
  EXPECT_NE(e.find("<limit"), std::string::npos) << e;
  EXPECT_NE(ErrorOf(TwoLinks("prismatic", "", "")).find("'j'"), std::string::npos);
  // Continuous joints need none: -pi..pi.
  const RobotModel r = RobotModel::ParseUrdf(TwoLinks("continuous", "", ""), "t", ".");
  EXPECT_EQ(r.dof(), 1);
  EXPECT_DOUBLE_EQ(r.upper_limits()[0], kPi);
  EXPECT_NE(ErrorOf(TwoLinks("revolute", R"(<limit lower="-1" upper="1" effort="1"/>)", ""))
                .find("velocity"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(TwoLinks("revolute", R"(<limit lower="1" upper="-1" effort="1" velocity="1"/>)", ""))
          .find("lower limit"),
      std::string::npos);
}

TEST(BadUrdf, RevoluteAndPrismaticLimitsNeedLowerAndUpper) {
  // URDF's defaults (0 and 0) would give a joint that cannot move.
  for (const char* type : {"revolute", "prismatic"}) {
    const std::string no_lower =
        ErrorOf(TwoLinks(type, R"(<limit upper="1" effort="1" velocity="2"/>)", ""));
    EXPECT_NE(no_lower.find("'j'"), std::string::npos) << no_lower;
    EXPECT_NE(no_lower.find("needs lower and upper"), std::string::npos) << no_lower;
    EXPECT_NE(no_lower.find("'lower'"), std::string::npos) << no_lower;
    const std::string no_upper =
        ErrorOf(TwoLinks(type, R"(<limit lower="-1" effort="1" velocity="2"/>)", ""));
    EXPECT_NE(no_upper.find("'upper'"), std::string::npos) << no_upper;
  }
  // A continuous joint's <limit> carries only effort and velocity.
  const RobotModel r = RobotModel::ParseUrdf(
      TwoLinks("continuous", R"(<limit effort="1" velocity="2"/>)", ""), "t", ".");
  EXPECT_DOUBLE_EQ(r.velocity_limits()[0], 2.0);
}

TEST(BadUrdf, FloatingAndPlanarJointsAreRejected) {
  for (const char* type : {"floating", "planar"}) {
    const std::string e = ErrorOf(TwoLinks(type, "", ""));
    EXPECT_NE(e.find(type), std::string::npos) << e;
    EXPECT_NE(e.find("'j'"), std::string::npos) << e;
    EXPECT_NE(e.find("supports revolute"), std::string::npos) << e;
  }
  EXPECT_NE(ErrorOf(TwoLinks("spherical", "", "")).find("unknown type"), std::string::npos);
}

TEST(BadUrdf, MissingCollisionMeshNamesLinkAndPath) {
  const std::string e = ErrorOf(
      TwoLinks("revolute", kLimit,
               R"(<collision><geometry><mesh filename="meshes/gone.stl"/></geometry></collision>)"),
      "/nonexistent_dir");
  EXPECT_NE(e.find("link 'b'"), std::string::npos) << e;
  EXPECT_NE(e.find("meshes/gone.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  const std::string p = ErrorOf(TwoLinks(
      "revolute", kLimit,
      R"(<collision><geometry><mesh filename="package://pkg/m.obj"/></geometry></collision>)"));
  EXPECT_NE(p.find("package://pkg/m.obj"), std::string::npos) << p;
}

TEST(BadUrdf, MissingVisualMeshIsAWarning) {
  const RobotModel r = RobotModel::ParseUrdf(
      TwoLinks("revolute", kLimit,
               R"(<visual><geometry><mesh filename="gone.dae"/></geometry></visual>)"),
      "v.urdf", "/nonexistent_dir");
  ASSERT_EQ(r.warnings().size(), 1u);
  EXPECT_NE(r.warnings()[0].find("gone.dae"), std::string::npos);
  EXPECT_NE(r.warnings()[0].find("'b'"), std::string::npos);
}

TEST(BadUrdf, UnknownChildLinkAndMissingFile) {
  std::string xml = TwoLinks("revolute", kLimit, "");
  xml.replace(xml.find("<child link=\"b\"/>"), 17, "<child link=\"zz\"/>");
  const std::string e = ErrorOf(xml, ".", "c.urdf");
  EXPECT_NE(e.find("c.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("zz"), std::string::npos) << e;
  try {
    RobotModel::LoadUrdf("/nonexistent_dir/robot.urdf");
    FAIL();
  } catch (const RobotModelError& err) {
    EXPECT_NE(std::string(err.what()).find("/nonexistent_dir/robot.urdf"), std::string::npos);
  }
}

TEST(Meshes, RelativePackageAndScaledMeshesResolveAgainstTheUrdfFolder) {
  const fs::path dir =
      fs::temp_directory_path() / ("robosched_robot_model_test." + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "urdf");
  fs::create_directories(dir / "mypkg" / "meshes");
  {
    std::ofstream(dir / "mypkg" / "meshes" / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::ofstream(dir / "urdf" / "local.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  const std::string geom =
      R"(<collision><geometry><mesh filename="package://mypkg/meshes/tri.obj" scale="2 3 4"/></geometry></collision>
         <collision><geometry><mesh filename="local.obj"/></geometry></collision>)";
  const std::string xml = TwoLinks("revolute", kLimit, geom);
  { std::ofstream(dir / "urdf" / "r.urdf") << xml; }
  const RobotModel r = RobotModel::LoadUrdf((dir / "urdf" / "r.urdf").string());
  const Link& b = r.links()[static_cast<std::size_t>(r.LinkIndex("b"))];
  ASSERT_EQ(b.collision.size(), 2u);
  EXPECT_EQ(b.collision[0].mesh->vertices[1], Eigen::Vector3d(2, 0, 0));
  EXPECT_EQ(b.collision[0].mesh->vertices[2], Eigen::Vector3d(0, 3, 0));
  EXPECT_EQ(b.collision[1].mesh->vertices[1], Eigen::Vector3d(1, 0, 0));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace robosched::planning
