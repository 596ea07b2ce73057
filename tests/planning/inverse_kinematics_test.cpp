// Inverse kinematics: round trips over the joint space, the workcell with the tool pointing
// down, path continuity, and failures (out of reach, joint limits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "robosched/common/random.hpp"
#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {
namespace {

constexpr double kPi = std::numbers::pi;

const RobotModel& Lwr() {
  static const RobotModel robot = RobotModel::LoadUrdf(
      std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf");
  return robot;
}

Eigen::VectorXd RandomConfiguration(const RobotModel& r, robosched::Random& rng, double margin) {
  Eigen::VectorXd q(r.dof());
  for (int k = 0; k < r.dof(); ++k) {
    const double lo = r.lower_limits()[k] + margin, hi = r.upper_limits()[k] - margin;
    q[k] = lo + (hi - lo) * rng.Uniform01();
  }
  return q;
}

/// TCP pointing down (w, x, y, z) = (0, 1, 0, 0) at p.
Eigen::Isometry3d Down(const Eigen::Vector3d& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
  t.translation() = p;
  return t;
}

double AngleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
}

/// A pointing-down "ready" posture in front of the robot (j2 + j4 + j6 = 180 deg).
Eigen::VectorXd Ready() {
  Eigen::VectorXd q(7);
  q << 0, 0.5, 0, 1.5, 0, kPi - 2.0, 0;
  return q;
}

TEST(InverseKinematics, RoundTripsFromPerturbedSeeds) {
  const RobotModel& r = Lwr();
  robosched::Random rng(20261213);
  int solved = 0;
  constexpr int kSamples = 300;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::VectorXd q = RandomConfiguration(r, rng, 0.05);
    const Eigen::Isometry3d target = r.TcpPose(q);
    Eigen::VectorXd seed = q;
    for (int k = 0; k < 7; ++k) seed[k] += 0.3 * (2.0 * rng.Uniform01() - 1.0);
    const IkResult res = SolveIk(r, target, seed);
    ASSERT_TRUE(res.ok) << "sample " << i << ": " << res.message;
    EXPECT_TRUE(res.message.empty());
    EXPECT_TRUE(r.WithinLimits(res.q));
    const Eigen::Isometry3d got = r.TcpPose(res.q);
    EXPECT_LT((got.translation() - target.translation()).norm(), 1e-5) << i;
    EXPECT_LT(AngleBetween(got, target), 1e-4) << i;
    EXPECT_LE(res.position_error_m, 1e-5);
    EXPECT_LE(res.orientation_error_rad, 1e-4);
    ++solved;
  }
  EXPECT_EQ(solved, kSamples);
}

TEST(InverseKinematics, IsDeterministic) {
  const RobotModel& r = Lwr();
  const Eigen::Isometry3d target = Down({0.5, 0.2, 0.1});
  const IkResult a = SolveIk(r, target, Eigen::VectorXd::Zero(7));
  const IkResult b = SolveIk(r, target, Eigen::VectorXd::Zero(7));
  ASSERT_TRUE(a.ok) << a.message;
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.iterations, b.iterations);
}

// The workcell: base at the origin, table top z = 0, objects at x 0.25..0.75, y -0.55..0.55,
// z 0..0.45, tool pointing down (0, 1, 0, 0). Pointing down puts the wrist (the j6 axis) 0.198 m
// straight above the TCP, and the wrist must be 0.395..0.79 m from the shoulder (z = 0.31):
// 0.79 = 0.40 + 0.39 stretched, 0.395 = the elbow bent to its 120 deg limit. So the far corners
// (x 0.75, |y| 0.55) and the near edge at table height (x 0.25, y ~ 0) are beyond any LWR 4
// with this tool; everything in between must be reachable, and the rest reported.
double WristDistance(const Eigen::Vector3d& tcp) {
  return std::hypot(std::hypot(tcp.x(), tcp.y()), tcp.z() + 0.198 - 0.31);
}

TEST(InverseKinematics, WorkcellWithToolPointingDown) {
  const RobotModel& r = Lwr();
  int reachable = 0, too_far = 0, too_near = 0;
  for (int ix = 0; ix <= 10; ++ix) {
    for (int iy = 0; iy <= 22; ++iy) {
      for (int iz = 0; iz <= 9; ++iz) {
        const Eigen::Vector3d p(0.25 + 0.05 * ix, -0.55 + 0.05 * iy, 0.05 * iz);
        const double d = WristDistance(p);
        const IkResult res = SolveIk(r, Down(p), Ready());
        if (d >= 0.41 && d <= 0.775) {
          ASSERT_TRUE(res.ok) << p.transpose() << ": " << res.message;
          EXPECT_LT((r.TcpPose(res.q).translation() - p).norm(), 1e-5);
          EXPECT_LT(AngleBetween(r.TcpPose(res.q), Down(p)), 1e-4);
          EXPECT_TRUE(r.WithinLimits(res.q));
          ++reachable;
        } else if (d > 0.80) {
          EXPECT_FALSE(res.ok) << p.transpose();
          EXPECT_NE(res.message.find("out of reach"), std::string::npos) << res.message;
          ++too_far;
        } else if (d < 0.385) {
          EXPECT_FALSE(res.ok) << p.transpose();
          EXPECT_NE(res.message.find("joint limits"), std::string::npos) << res.message;
          EXPECT_NE(res.message.find("lwr_joint_4"), std::string::npos) << res.message;
          ++too_near;
        }
      }
    }
  }
  EXPECT_GT(reachable, 1800);  // Of 2530 grid points.
  EXPECT_GT(too_far, 200);
  EXPECT_GT(too_near, 100);
}

TEST(InverseKinematics, ScenarioObjectPosesWithToolPointingDown) {
  const RobotModel& r = Lwr();
  // Home and the objects of experiments/scenarios/paper_setting1.yaml as of commit 7e65606,
  // grasped from above (object centre + 0.02 m) and approached 0.10 m higher.
  const Eigen::Vector3d points[] = {{0.40, 0.0, 0.40},   {0.32, 0.52, 0.10}, {0.32, -0.52, 0.10},
                                    {0.48, 0.18, 0.045}, {0.55, 0.02, 0.05}, {0.42, -0.34, 0.045},
                                    {0.42, 0.26, 0.045}, {0.60, 0.10, 0.05}, {0.38, -0.38, 0.045}};
  for (const auto& p : points) {
    for (double lift : {0.0, 0.10}) {
      const IkResult res = SolveIk(r, Down(p + Eigen::Vector3d(0, 0, lift)), Ready());
      EXPECT_TRUE(res.ok) << p.transpose() << " +" << lift << ": " << res.message;
    }
  }
  // Outside the LWR 4's reach with the tool pointing down: the deploy area (0.25, -0.05) is too
  // near the base at table height; bins at (0.72, 0.38) (0.81 m out) or in the corners
  // (0.75, +-0.55) are too far.
  const IkResult deploy = SolveIk(r, Down({0.25, -0.05, 0.045}), Ready());
  EXPECT_FALSE(deploy.ok);
  EXPECT_NE(deploy.message.find("joint limits"), std::string::npos) << deploy.message;
  const IkResult bin = SolveIk(r, Down({0.72, 0.38, 0.10}), Ready());
  EXPECT_FALSE(bin.ok);
  EXPECT_NE(bin.message.find("out of reach"), std::string::npos) << bin.message;
  const IkResult corner = SolveIk(r, Down({0.75, -0.55, 0.13}), Ready());
  EXPECT_FALSE(corner.ok);
  EXPECT_NE(corner.message.find("out of reach"), std::string::npos) << corner.message;
}

TEST(InverseKinematics, PathIsContinuous) {
  const RobotModel& r = Lwr();
  // A 0.6 m straight line across the table, 1 mm samples, with a quarter turn about z.
  std::vector<Eigen::Isometry3d> path;
  for (int i = 0; i <= 600; ++i) {
    const double s = i / 600.0;
    Eigen::Isometry3d t = Down({0.45, -0.3 + 0.6 * s, 0.15});
    t.linear() = Eigen::AngleAxisd(0.5 * kPi * s, Eigen::Vector3d::UnitZ()) * t.linear();
    path.push_back(t);
  }
  const PathIkResult res = SolvePathIk(r, path, Ready());
  ASSERT_TRUE(res.ok) << res.message;
  ASSERT_EQ(res.q.size(), path.size());
  EXPECT_EQ(res.failed_index, -1);
  double max_jump = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    EXPECT_LT((r.TcpPose(res.q[i]).translation() - path[i].translation()).norm(), 1e-5);
    if (i > 0) {
      // 1 mm and 0.15 deg per sample (about 0.003 rad of joint motion) plus the null-space
      // drift toward the posture (posture_gain 0.1): no joint may jump.
      const double jump = (res.q[i] - res.q[i - 1]).cwiseAbs().maxCoeff();
      max_jump = std::max(max_jump, jump);
      EXPECT_LT(jump, 0.03) << "sample " << i;
    }
  }
  EXPECT_GT(max_jump, 0.0);
}

TEST(InverseKinematics, PathStopsAtFirstUnreachableSample) {
  const RobotModel& r = Lwr();
  std::vector<Eigen::Isometry3d> path = {Down({0.4, 0, 0.3}), Down({0.45, 0, 0.3}),
                                         Down({3.0, 0, 0.3}), Down({0.5, 0, 0.3})};
  const PathIkResult res = SolvePathIk(r, path, Ready());
  EXPECT_FALSE(res.ok);
  EXPECT_EQ(res.failed_index, 2);
  EXPECT_EQ(res.q.size(), 2u);
  EXPECT_NE(res.message.find("sample 2"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("out of reach"), std::string::npos) << res.message;
}

TEST(InverseKinematics, OutOfReachAndJointLimitFailures) {
  const RobotModel& r = Lwr();
  const IkResult far = SolveIk(r, Down({1.5, 0.5, 0.2}), Ready());
  EXPECT_FALSE(far.ok);
  EXPECT_NE(far.message.find("out of reach"), std::string::npos) << far.message;
  EXPECT_GT(far.position_error_m, 0.1);
  // Just beyond the stretched arm but inside the crude reach bound.
  const IkResult edge = SolveIk(r, Down({0.95, 0.0, 0.0}), Ready());
  EXPECT_FALSE(edge.ok);
  EXPECT_NE(edge.message.find("out of reach"), std::string::npos) << edge.message;
  // A pose the arm reaches only with j1 beyond 170 deg: a one-joint robot shows it plainly.
  const RobotModel one = RobotModel::ParseUrdf(R"(<robot name="one">
      <link name="base"/>
      <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <link name="arm"/>
      <joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/>
        <origin xyz="0.5 0 0"/></joint>
      <link name="tip"/></robot>)",
                                               "one.urdf", ".");
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  target.translation() = 0.5 * Eigen::Vector3d(std::cos(2.0), std::sin(2.0), 0);
  const IkResult lim = SolveIk(one, target, Eigen::VectorXd::Zero(1));
  EXPECT_FALSE(lim.ok);
  EXPECT_NE(lim.message.find("joint limits"), std::string::npos) << lim.message;
  EXPECT_NE(lim.message.find("turn"), std::string::npos) << lim.message;
  EXPECT_NEAR(lim.q[0], 1.0, 1e-9);  // Clamped at the limit, as close as it gets.
}

TEST(InverseKinematics, RejectsBadArguments) {
  const RobotModel& r = Lwr();
  EXPECT_THROW(SolveIk(r, Down({0.4, 0, 0.2}), Eigen::VectorXd::Zero(6)), std::invalid_argument);
  IkOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(SolveIk(r, Down({0.4, 0, 0.2}), Ready(), o), std::invalid_argument);
  o = {};
  o.posture = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(SolveIk(r, Down({0.4, 0, 0.2}), Ready(), o), std::invalid_argument);
}

TEST(InverseKinematics, PostureTermPicksTheElbowOfARedundantArm) {
  const RobotModel& r = Lwr();
  const Eigen::Isometry3d target = Down({0.5, 0.1, 0.2});
  IkOptions a, b;
  a.posture = Ready();
  b.posture = Ready();
  b.posture[2] = 0.8;  // Ask for the upper arm turned about its own axis.
  b.posture_gain = 0.5;
  b.max_iterations = 1000;
  const IkResult ra = SolveIk(r, target, Ready(), a);
  const IkResult rb = SolveIk(r, target, Ready(), b);
  ASSERT_TRUE(ra.ok && rb.ok) << ra.message << rb.message;
  // Same TCP pose, different elbow: j3 moves toward the requested posture.
  EXPECT_GT(rb.q[2], ra.q[2] + 0.05);
}

}  // namespace
}  // namespace robosched::planning
