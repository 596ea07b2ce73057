// Layout warnings: an obstacle on an object or a bin, objects overlapping at t = 0, deploy
// slots narrower than the largest object; none for the shipped paper settings.
#include "robosched/sim/layout_warnings.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace robosched {
namespace {

const char* kBase = R"(
name: layout
robot:
  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}
deploy_areas:
  - {id: deploy, pose: {position: [0.25, -0.05, 0.025]}, slots: 3, pitch_m: PITCH}
behaviors:
  - {file: BEHAVIOR}
objects:
  - {id: bin_red, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.32, 0.52, 0.04]}, features: {color: red}}
  - {id: cube_in_bin, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.32, 0.52, 0.025]}, features: {color: red}}
  - {id: cube_a, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, 0.18, 0.025]}, features: {color: red}}
  - {id: cube_b, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, B_Y, 0.025], orientation: [0.9238795, 0, 0, 0.3826834]}, features: {color: red}}
  - {id: part, type: box, size: [PART, 0.04, 0.04], pose: {position: [0.60, -0.30, 0.02]}, features: {color: red}, arrival_s: 10}
OBSTACLES
)";

std::vector<std::string> Warnings(const std::string& pitch, const std::string& b_y,
                                  const std::string& part, const std::string& obstacles) {
  std::string text = kBase;
  auto put = [&](const std::string& key, const std::string& value) {
    text.replace(text.find(key), key.size(), value);
  };
  put("PITCH", pitch);
  put("B_Y", b_y);
  put("PART", part);
  put("OBSTACLES", obstacles);
  put("BEHAVIOR", (testing::SourceDir() / "experiments/behaviors/pick_red.yaml").string());
  return LayoutWarnings(testing::ScenarioFromText(text));
}

TEST(LayoutWarningsTest, AGoodLayoutHasNone) {
  EXPECT_TRUE(Warnings("0.08", "0.30", "0.05", "").empty());
  for (const char* file :
       {"paper_setting1.yaml", "paper_setting2.yaml", "examples/02_pick_place_preempt.yaml"}) {
    const Scenario sc =
        LoadScenario((testing::SourceDir() / "experiments/scenarios" / file).string());
    EXPECT_TRUE(LayoutWarnings(sc).empty()) << file;
  }
}

TEST(LayoutWarningsTest, ObstacleOnAnObjectOrABin) {
  const auto w = Warnings("0.08", "0.30", "0.05",
                          "obstacles:\n  - {id: post, size: [0.04, 0.04, 0.4], pose: {position: "
                          "[0.40, 0.52, 0.2]}}\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "obstacle 'post' overlaps bin 'bin_red': the robot cannot reach into it");
}

TEST(LayoutWarningsTest, ObjectsOverlappingAtTheStart) {
  // cube_b turned 45 deg: its corner reaches 0.0354 m from its centre, into cube_a.
  auto w = Warnings("0.08", "0.23", "0.05", "");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "objects 'cube_a' and 'cube_b' overlap at t = 0");
  w = Warnings("0.08", "0.245", "0.05", "");  // 0.065 m apart: 0.025 + 0.0354 < 0.065
  EXPECT_TRUE(w.empty());
}

TEST(LayoutWarningsTest, DeploySlotsNarrowerThanTheLargestObject) {
  const auto w = Warnings("0.08", "0.30", "0.18", "");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "deploy area 'deploy': its slots are 0.080 m apart, narrower than 'part' (0.180 m "
            "across): an object deposited there touches its neighbours (pitch_m >= 0.180)");
}

}  // namespace
}  // namespace robosched
