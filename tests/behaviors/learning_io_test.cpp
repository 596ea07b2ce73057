// Demonstration input: trajectory CSV and scene YAML, and their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "learning_test_util.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "support/input_error.hpp"

namespace robosched::learning {
namespace {

constexpr const char* kHeader = "t,x,y,z,qw,qx,qy,qz,gripper\n";

using robosched::testing::ExpectInputError;

TEST(LearningCsv, RoundTripsExactly) {
  const Trajectory demo = testing::DemoTrajectory("pick_red");
  ASSERT_GT(demo.size(), 1000u);
  const Trajectory again = ParseTrajectoryCsv(FormatTrajectoryCsv(demo), "mem.csv");
  ASSERT_EQ(again.size(), demo.size());
  for (std::size_t j = 0; j < demo.size(); ++j) {
    EXPECT_EQ(again.samples[j].t_s, demo.samples[j].t_s);
    EXPECT_EQ(again.samples[j].pose.position, demo.samples[j].pose.position);
    EXPECT_EQ(again.samples[j].pose.orientation.coeffs(),
              demo.samples[j].pose.orientation.coeffs());
    EXPECT_EQ(again.samples[j].gripper, demo.samples[j].gripper);
  }
}

TEST(LearningCsv, AcceptsUnevenTimesAndCrlf) {
  const std::string text = std::string("t,x,y,z,qw,qx,qy,qz,gripper\r\n") +
                           "0,0.4,0,0.4,0,1,0,0,0\r\n0.013,0.4,0,0.39,0,1,0,0,0\r\n"
                           "0.017,0.4,0,0.38,0,1,0,0,1\r\n";
  const Trajectory t = ParseTrajectoryCsv(text, "crlf.csv");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t.samples[2].t_s, 0.017);
  EXPECT_EQ(t.samples[2].gripper, 1.0);
  EXPECT_DOUBLE_EQ(t.samples[0].pose.orientation.x(), 1.0);
}

TEST(LearningCsv, WrongHeaderNamesFileAndLine) {
  const auto e = ExpectInputError(
      [] { ParseTrajectoryCsv("t,x,y,z,qx,qy,qz,qw,gripper\n0,0,0,0,1,0,0,0,0\n", "demo.csv"); });
  EXPECT_EQ(e.file(), "demo.csv");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.field(), "header");
  EXPECT_NE(std::string(e.what()).find("demo.csv:1"), std::string::npos) << e.what();
}

TEST(LearningCsv, NanNamesRowAndColumn) {
  const std::string text =
      std::string(kHeader) + "0,0.4,0,0.4,0,1,0,0,0\n0.01,0.4,nan,0.4,0,1,0,0,0\n";
  const auto e = ExpectInputError([&] { ParseTrajectoryCsv(text, "nan.csv"); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "y");
  const auto e2 = ExpectInputError([&] {
    ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n1,inf,0,0,1,0,0,0,0\n",
                       "inf.csv");
  });
  EXPECT_EQ(e2.line(), 3);
  EXPECT_EQ(e2.field(), "x");
}

TEST(LearningCsv, NonIncreasingTimeIsRefused) {
  const std::string text =
      std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n0.5,0,0,0,1,0,0,0,0\n0.5,0,0,0,1,0,0,0,0\n";
  const auto e = ExpectInputError([&] { ParseTrajectoryCsv(text, "time.csv"); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.field(), "t");
}

TEST(LearningCsv, QuaternionNormalisedWithWarningAndNormZeroRefused) {
  ::testing::internal::CaptureStderr();
  const Trajectory t = ParseTrajectoryCsv(
      std::string(kHeader) + "0,0,0,0,2,0,0,0,0\n0.1,0,0,0,1,0,0,0,0\n", "q.csv");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning: q.csv:2"), std::string::npos) << err;
  EXPECT_DOUBLE_EQ(t.samples[0].pose.orientation.w(), 1.0);
  const auto e = ExpectInputError([] {
    ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n0.1,0,0,0,0,0,0,0,0\n", "q0.csv");
  });
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("norm 0"), std::string::npos);
}

TEST(LearningCsv, TooFewSamplesColumnsAndBadGripper) {
  EXPECT_THROW(ParseTrajectoryCsv("", "empty.csv"), InputError);
  EXPECT_THROW(ParseTrajectoryCsv(kHeader, "header_only.csv"), InputError);
  const auto one = ExpectInputError(
      [] { ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n", "one.csv"); });
  EXPECT_EQ(one.field(), "samples");
  const auto cols = ExpectInputError(
      [] { ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0\n", "c.csv"); });
  EXPECT_EQ(cols.line(), 2);
  const auto grip = ExpectInputError([] {
    ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n1,0,0,0,1,0,0,0,2\n", "g.csv");
  });
  EXPECT_EQ(grip.line(), 3);
  EXPECT_EQ(grip.field(), "gripper");
  const auto text = ExpectInputError([] {
    ParseTrajectoryCsv(std::string(kHeader) + "0,0,0,0,1,0,0,0,0\n1,0,abc,0,1,0,0,0,0\n", "a.csv");
  });
  EXPECT_EQ(text.field(), "y");
}

TEST(LearningScene, ParsesObjectsHullsAndDefaults) {
  const Scene s = ParseScene(R"(
tcp_start: {position: [0.4, 0, 0.4], orientation: [0, 1, 0, 0]}
objects:
  - id: cube_red
    type: cube
    size: [0.05, 0.05, 0.05]
    pose: {position: [0.5, 0.1, 0.025]}
    features: {color: red}
    hull_radius_m: 0.12
  - id: bin_red
    type: bin
    size: [0.2, 0.2, 0.08]
    pose: {position: [0.6, -0.3, 0.04], orientation: [1, 0, 0, 0]}
)",
                             "scene.yaml");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].hull_radius_m, 0.12);
  EXPECT_DOUBLE_EQ(s.objects[1].hull_radius_m, 0.5 * std::sqrt(0.04 + 0.04 + 0.0064) + 0.05);
  EXPECT_EQ(s.tcp_hull_radius_m, kDefaultTcpHullRadiusM);
  EXPECT_EQ(std::get<std::string>(s.objects[0].resource.features.at("color")), "red");
  const Scene again = ParseScene(FormatScene(s), "again.yaml");
  EXPECT_EQ(again.objects[1].resource.pose.position, s.objects[1].resource.pose.position);
  EXPECT_EQ(again.objects[0].hull_radius_m, 0.12);
}

TEST(LearningScene, ErrorsNameTheField) {
  const auto none = ExpectInputError([] {
    ParseScene("tcp_start: {position: [0.4, 0, 0.4]}\nobjects: []\n", "empty_scene.yaml");
  });
  EXPECT_EQ(none.field(), "objects");
  EXPECT_EQ(none.line(), 2);
  const auto bad_hull = ExpectInputError([] {
    ParseScene(
        "tcp_start: {position: [0.4, 0, 0.4]}\nobjects:\n  - {id: a, type: cube, pose: "
        "{position: [0, 0, 0]}, hull_radius_m: -1}\n",
        "hull.yaml");
  });
  EXPECT_EQ(bad_hull.field(), "objects[0].hull_radius_m");
  const auto missing =
      ExpectInputError([] { ParseScene("objects:\n  - {id: a, type: cube}\n", "m.yaml"); });
  EXPECT_EQ(missing.field(), "tcp_start");
  const auto reserved = ExpectInputError([] {
    ParseScene(
        "tcp_start: {position: [0.4, 0, 0.4]}\nobjects:\n  - {id: arm, type: cube, pose: "
        "{position: [0, 0, 0]}}\n",
        "r.yaml");
  });
  EXPECT_EQ(reserved.field(), "objects[0].id");
  EXPECT_THROW(LoadScene("/nonexistent/scene.yaml"), InputError);
}

TEST(LearningScene, ShiftAndTransform) {
  const Scene s = testing::DemoScene("pick_red");
  const double yaw = std::numbers::pi / 2;
  const Scene shifted = ShiftObject(s, "cube_red", {0.1, 0.0, 0.0}, yaw);
  EXPECT_NEAR(shifted.Find("cube_red")->resource.pose.position.x(),
              s.Find("cube_red")->resource.pose.position.x() + 0.1, 1e-15);
  EXPECT_EQ(shifted.Find("bin_red")->resource.pose.position,
            s.Find("bin_red")->resource.pose.position);
  EXPECT_THROW(ShiftObject(s, "nope", {0, 0, 0}, 0), std::invalid_argument);
  const Scene moved = TransformScene(s, {0.0, 0.1, 0.0}, yaw);
  // Rz(90 deg) (0.4, 0, 0.4) + (0, 0.1, 0) = (0, 0.5, 0.4)
  EXPECT_NEAR((moved.tcp_start.position - Eigen::Vector3d(0.0, 0.5, 0.4)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace robosched::learning
