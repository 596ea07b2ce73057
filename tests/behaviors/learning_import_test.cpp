// Importers of recorded demonstrations and the demonstrations learning refuses or warns about.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "learning_test_util.hpp"
#include "robosched/behaviors/learning/demo_generator.hpp"
#include "robosched/behaviors/learning/demo_import.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/behaviors/yaml_error.hpp"

namespace robosched::learning {
namespace {

TEST(LearningImport, RosCsvTakesTheStatedQuaternionOrderAndShiftsTime) {
  const std::string text =
      "time,x,y,z,qx,qy,qz,qw,gripper,extra\n"
      "100.5,0.4,0,0.4,1,0,0,0,0,7\n"
      "100.6,0.41,0.01,0.39,0,0,0,1,1,7\n";
  const Trajectory t = ParseRosPoseCsv(text, "r.csv", QuaternionOrder::kXyzw);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.samples[0].t_s, 0.0);
  EXPECT_NEAR(t.samples[1].t_s, 0.1, 1e-12);
  EXPECT_EQ(t.samples[0].pose.orientation.w(), 0.0);  // (x,y,z,w) = (1,0,0,0) -> w = 0
  EXPECT_EQ(t.samples[0].pose.orientation.x(), 1.0);
  EXPECT_EQ(t.samples[1].pose.orientation.w(), 1.0);
  EXPECT_EQ(t.samples[1].gripper, 1.0);
  EXPECT_EQ(t.samples[1].pose.position, Eigen::Vector3d(0.41, 0.01, 0.39));
  // The header names x first: a stated w-first order is refused, naming the column.
  try {
    ParseRosPoseCsv(text, "r.csv", QuaternionOrder::kWxyz);
    FAIL() << "accepted a contradicting quaternion order";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.field(), "qx");
  }
  // Unnamed quaternion columns: the flag decides.
  const std::string generic =
      "stamp,x,y,z,a,b,c,d\n"
      "1000000000,0,0,0,0,1,0,0\n"
      "1010000000,0,0,0.01,0,1,0,0\n";
  const Trajectory w = ParseRosPoseCsv(generic, "g.csv", QuaternionOrder::kWxyz, "stamp", 1e-9);
  EXPECT_EQ(w.samples[0].pose.orientation.x(), 1.0);
  EXPECT_NEAR(w.samples[1].t_s, 0.01, 1e-12);
  EXPECT_EQ(w.samples[0].gripper, 0.0);
}

TEST(LearningImport, RosCsvRefusesBadInputWithLineAndColumn) {
  auto line_of = [](const std::string& text) {
    try {
      ParseRosPoseCsv(text, "bad.csv", QuaternionOrder::kXyzw);
    } catch (const InputError& e) {
      return std::make_pair(e.line(), e.field());
    }
    return std::make_pair(-1, std::string());
  };
  EXPECT_EQ(line_of("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n"),
            std::make_pair(1, std::string("time")));
  EXPECT_EQ(line_of("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n"),
            std::make_pair(3, std::string("time")));
  EXPECT_EQ(line_of("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,nan,0,0,0,0,1\n"),
            std::make_pair(3, std::string("y")));
  EXPECT_EQ(line_of("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,2\n"),
            std::make_pair(3, std::string("quaternion")));
  EXPECT_EQ(line_of("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,1\n"),
            std::make_pair(3, std::string("row")));
  EXPECT_EQ(line_of("time,x,y,z,qx,qy\n0,0,0,0,0,0\n"),
            std::make_pair(1, std::string("quaternion")));
}

const char* kKeyframes =
    "t,x,y,z,q1,q2,q3,q4,gripper\n"
    "0,0.4,0,0.4,0,1,0,0,0\n"
    "2,0.5,0.2,0.1,0,1,0,0,0\n"
    "3,0.5,0.2,0.1,0,1,0,0,1\n"
    "5,0.3,0.5,0.3,0,0,1,0,1\n";

TEST(LearningImport, KeyframesMinimumJerkRestsAtEveryKeyframe) {
  const Trajectory t = ParseKeyframeCsv(kKeyframes, "k.csv", QuaternionOrder::kWxyz,
                                        KeyframeInterpolation::kMinimumJerk, 100.0);
  ASSERT_EQ(t.size(), 501u);
  EXPECT_EQ(t.samples.back().t_s, 5.0);
  // Through every keyframe, at rest there (speed near 0 at t = 2 s: sample 200).
  EXPECT_LT((t.samples[200].pose.position - Eigen::Vector3d(0.5, 0.2, 0.1)).norm(), 1e-12);
  const double v_at_key =
      (t.samples[201].pose.position - t.samples[199].pose.position).norm() / 0.02;
  const double v_mid = (t.samples[101].pose.position - t.samples[99].pose.position).norm() / 0.02;
  EXPECT_LT(v_at_key, 1e-3);
  EXPECT_GT(v_mid, 0.3);  // 1.875 x the mean 0.19 m/s
  // Symmetric profile: half way in time is half way in space.
  EXPECT_LT((t.samples[100].pose.position - Eigen::Vector3d(0.45, 0.1, 0.25)).norm(), 1e-12);
  // Gripper: the value of the keyframe before, the new one from its keyframe on.
  EXPECT_EQ(t.samples[299].gripper, 0.0);
  EXPECT_EQ(t.samples[300].gripper, 1.0);
  // Orientation: slerp from (0,1,0,0) to (0,0,1,0), unit, at the end exactly the last keyframe.
  EXPECT_NEAR(t.samples.back().pose.orientation.y(), 1.0, 1e-12);
  EXPECT_NEAR(t.samples[400].pose.orientation.norm(), 1.0, 1e-12);
}

TEST(LearningImport, KeyframesLinearMovesAtConstantSpeed) {
  const Trajectory t = ParseKeyframeCsv(kKeyframes, "k.csv", QuaternionOrder::kWxyz,
                                        KeyframeInterpolation::kLinear, 50.0);
  ASSERT_EQ(t.size(), 251u);
  const double v0 = (t.samples[1].pose.position - t.samples[0].pose.position).norm();
  const double v1 = (t.samples[60].pose.position - t.samples[59].pose.position).norm();
  EXPECT_NEAR(v0, v1, 1e-12);
  EXPECT_GT(v0, 0.0);
  // A rate that does not divide the span still ends on the last keyframe.
  const Trajectory odd = ParseKeyframeCsv(kKeyframes, "k.csv", QuaternionOrder::kWxyz,
                                          KeyframeInterpolation::kLinear, 3.0);
  EXPECT_EQ(odd.samples.back().t_s, 5.0);
  EXPECT_LT(odd.samples[odd.size() - 2].t_s, 5.0);
  EXPECT_THROW(ParseKeyframeCsv("t,x,y,z,qw,qx,qy,qz,gripper\n", "k.csv", QuaternionOrder::kWxyz,
                                KeyframeInterpolation::kLinear, 10.0),
               InputError);
  EXPECT_THROW(ParseKeyframeCsv(kKeyframes, "k.csv", QuaternionOrder::kWxyz,
                                KeyframeInterpolation::kLinear, 0.0),
               InputError);
}

// The demonstrations learning refuses (exit 2 on the CLI) or learns with a warning.
TEST(LearningRefusals, DemonstrationsThatCannotBeLearnedAsMeant) {
  const Scene scene = testing::DemoScene("pick_red");
  const Trajectory demo = testing::DemoTrajectory("pick_red");
  // Every object moved 2 m away: the demonstration never comes near them.
  Scene far = scene;
  for (auto& o : far.objects) o.resource.pose.position.x() += 2.0;
  try {
    Learn(demo, far, {});
    FAIL() << "learned a demonstration that touches no object";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("never comes within the hull"), std::string::npos)
        << e.what();
  }
  // Only the cube moved far away: the grasp (over the cube's old place) closes on nothing.
  const Scene no_cube = ShiftObject(scene, "cube_red", {0.0, -0.6, 0.0}, 0.0);
  try {
    Learn(demo, no_cube, {});
    FAIL() << "learned a grasp 0.6 m from the object";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("would grasp nothing"), std::string::npos) << e.what();
  }
  // 10 cm beside the cube, outside its 9.3 cm hull: learned, with a warning.
  const Scene beside = ShiftObject(scene, "cube_red", {0.1, 0.0, 0.0}, 0.0);
  const LearnedDemonstration warned = Learn(demo, beside, {});
  ASSERT_FALSE(warned.warnings.empty());
  EXPECT_NE(warned.warnings.front().find("outside its hull"), std::string::npos);
  // No gripper events: learned (it moves), with a warning; the shipped demo has none.
  Trajectory no_gripper = demo;
  for (auto& s : no_gripper.samples) s.gripper = 0.0;
  const LearnedDemonstration moves = Learn(no_gripper, scene, {});
  ASSERT_EQ(moves.warnings.size(), 1u);
  EXPECT_NE(moves.warnings[0].find("never closes or opens"), std::string::npos);
  EXPECT_TRUE(Learn(demo, scene, {}).warnings.empty());
}

}  // namespace
}  // namespace robosched::learning
