// A user's own robot through the built executable: a URDF whose links forearm_link and
// wrist_2_link always overlap (tests/planning/robots/overlap_arm) validates with its SRDF or
// robot.allowed_collisions and is refused, the pair named, without; the tool frame and tool
// geometry of the scenario; `robosched reach` in text and JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_support.hpp"

namespace robosched {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Cli(const std::string& args) {
  const std::string tag = std::to_string(::getpid());
  const fs::path out = fs::temp_directory_path() / ("robosched_own_robot_cli." + tag + ".out");
  const fs::path err = fs::temp_directory_path() / ("robosched_own_robot_cli." + tag + ".err");
  const std::string cmd =
      std::string(ROBOSCHED_CLI) + " " + args + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadText(out),
          testing::ReadText(err)};
}

fs::path ArmDir() { return testing::SourceDir() / "tests/planning/robots/overlap_arm"; }
std::string ArmScenario() { return (ArmDir() / "pick_place_overlap_arm.yaml").string(); }
std::string ArmSrdf() { return (ArmDir() / "overlap_arm.srdf").string(); }

constexpr const char* kHomeLine = "  home_joints: [0, 0.3, 1.6, 0, 1.2, 0]\n";

/// The overlap-arm scenario with its robot.home_joints line replaced by `replace` (and, with
/// `tool`, its tool_geometry by that), written to a temporary file with its relative paths
/// made absolute; removed by the destructor.
class ScenarioVariant {
 public:
  explicit ScenarioVariant(const std::string& replace, const std::string& tool = "") {
    std::string text = testing::ReadText(ArmScenario());
    Replace(&text, kHomeLine, replace);
    if (!tool.empty()) {
      const std::size_t own = text.find("  tool_geometry:\n");
      const std::size_t end = text.find("  linear_speed_m_per_s", own);
      EXPECT_NE(own, std::string::npos);
      text.replace(own, end - own, tool);
    }
    Replace(&text, "urdf: overlap_arm.urdf", "urdf: " + (ArmDir() / "overlap_arm.urdf").string());
    Replace(&text, "srdf: overlap_arm.srdf", "srdf: " + ArmSrdf());
    for (int k = 0; k < 2; ++k)
      Replace(&text, "../../../../experiments/", (testing::SourceDir() / "experiments/").string());
    std::string name = "robosched_own_robot.";
    name.append(std::to_string(::getpid())).append(".").append(std::to_string(++count_));
    name.append(".yaml");
    path_ = fs::temp_directory_path() / name;
    std::ofstream(path_) << text;
  }
  ~ScenarioVariant() { fs::remove(path_); }
  ScenarioVariant(const ScenarioVariant&) = delete;
  ScenarioVariant& operator=(const ScenarioVariant&) = delete;
  std::string path() const { return path_.string(); }

 private:
  static void Replace(std::string* text, const std::string& from, const std::string& to) {
    const std::size_t at = text->find(from);
    if (at != std::string::npos) text->replace(at, from.size(), to);
  }
  static inline int count_ = 0;
  fs::path path_;
};

TEST(OwnRobotCliTest, AlwaysOverlappingPairIsRefusedWithThePairNamed) {
  const CliRun r = Cli("validate " + ArmScenario() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("start configuration is in self-collision: links 'forearm_link' and "
                       "'wrist_2_link' overlap"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("<disable_collisions link1=\"forearm_link\" link2=\"wrist_2_link\""),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("robot.allowed_collisions: [[forearm_link, wrist_2_link]]"),
            std::string::npos)
      << r.err;
}

TEST(OwnRobotCliTest, ValidatesWithItsSrdf) {
  const CliRun r = Cli("validate " + ArmScenario() + " --quiet --srdf " + ArmSrdf());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("0 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos) << r.out;
}

TEST(OwnRobotCliTest, ValidatesWithRobotSrdfAndANamedHomeState) {
  const ScenarioVariant v("  srdf: overlap_arm.srdf\n  home_joints: home\n");
  const CliRun r = Cli("validate " + v.path() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos) << r.out;
}

TEST(OwnRobotCliTest, ValidatesWithAllowedCollisionsInTheScenario) {
  const ScenarioVariant v(std::string(kHomeLine) +
                          "  allowed_collisions: [[wrist_2_link, forearm_link]]\n");
  const CliRun r = Cli("validate " + v.path() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos) << r.out;
}

TEST(OwnRobotCliTest, UnknownLinksAreNamed) {
  const ScenarioVariant v(std::string(kHomeLine) +
                          "  allowed_collisions: [[forearm_link, wrist_7_link]]\n");
  CliRun r = Cli("validate " + v.path());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("robot.allowed_collisions names 'wrist_7_link'"), std::string::npos)
      << r.err;

  const fs::path srdf =
      fs::temp_directory_path() / ("robosched_own_robot." + std::to_string(::getpid()) + ".srdf");
  std::ofstream(srdf) << "<robot name=\"overlap_arm\">\n"
                         "  <disable_collisions link1=\"forearm_link\" link2=\"wrist_2\"/>\n"
                         "</robot>\n";
  r = Cli("validate " + ArmScenario() + " --srdf " + srdf.string());
  fs::remove(srdf);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("line 2: disable_collisions link 'wrist_2'"), std::string::npos) << r.err;
}

TEST(OwnRobotCliTest, ToolGeometryIsCollisionChecked) {
  // A 0.6 m long tool reaches from the flange through the table at home.
  const ScenarioVariant v(std::string(kHomeLine) + "  srdf: overlap_arm.srdf\n",
                          "  tool_geometry: [{box: [0.02, 0.02, 0.6], pose: {position: [0, 0, "
                          "0.3]}}]\n");
  const CliRun r = Cli("validate " + v.path() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("'tool' intersects 'table'"), std::string::npos) << r.err;
}

TEST(OwnRobotCliTest, ReachReportsEveryNeededPose) {
  const std::string paper =
      (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
  CliRun r = Cli("reach " + paper);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  for (const char* label : {"home ", "grasp cube_red_1 ", "drop cube_red_1 ",
                            "grasp cylinder_green_2 ", "slot deploy[0] ", "slot deploy[3] "}) {
    EXPECT_NE(r.out.find(label), std::string::npos) << label << "\n" << r.out;
  }
  EXPECT_NE(r.out.find("17 poses, 17 reachable"), std::string::npos) << r.out;

  r = Cli("reach " + paper + " --format json");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  {
    const nlohmann::json doc = nlohmann::json::parse(r.out);  // one valid JSON document
    EXPECT_EQ(doc.at("scenario"), "paper_setting1");
    EXPECT_EQ(doc.at("at").at("reachable"), 17);
    EXPECT_EQ(doc.at("at").at("unreachable"), 0);
    const auto& poses = doc.at("at").at("poses");
    ASSERT_EQ(poses.size(), 17u);
    EXPECT_TRUE(std::any_of(poses.begin(), poses.end(),
                            [](const auto& p) { return p.at("label") == "grasp box_blue_2"; }));
    EXPECT_FALSE(doc.contains("suggested"));
  }

  // A base 0.6 m away leaves the far bins out of reach: exit 1, with the reason.
  const ScenarioVariant v(std::string(kHomeLine) + "  srdf: overlap_arm.srdf\n" +
                          "  base: {position: [-0.6, 0, 0]}\n");
  r = Cli("reach " + v.path());
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("NO"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pose out of reach"), std::string::npos) << r.out;
}

TEST(OwnRobotCliTest, ReachSuggestsABaseThatReachesEverything) {
  const ScenarioVariant v(std::string(kHomeLine) + "  srdf: overlap_arm.srdf\n" +
                          "  base: {position: [-0.25, 0, 0]}\n");
  const CliRun r = Cli("reach " + v.path() + " --suggest-base --search-radius 0.3 --grid-step 0.1");
  EXPECT_NE(r.out.find("suggested base: position ["), std::string::npos) << r.out << r.err;
  EXPECT_NE(r.out.find(" poses reachable"), std::string::npos) << r.out;
  const CliRun huge =
      Cli("reach " + v.path() + " --suggest-base --search-radius 5 --grid-step 0.01");
  EXPECT_EQ(huge.code, 2) << huge.out << huge.err;
  EXPECT_NE(huge.err.find("1001 x 1001 base positions, more than 2500"), std::string::npos)
      << huge.err;
}

TEST(OwnRobotCliTest, RobotCommandReadsTheSrdf) {
  const std::string urdf = (ArmDir() / "overlap_arm.urdf").string();
  CliRun r = Cli("robot " + urdf + " --srdf " + ArmSrdf());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("groups arm, gripper; group states home; 2 disabled collision pairs"),
            std::string::npos)
      << r.out;
  r = Cli("robot " + urdf + " --srdf " + ArmSrdf() + " --format json");
  EXPECT_NE(r.out.find("\"srdf\": {\"groups\": [\"arm\", \"gripper\"], \"group_states\": "
                       "[\"home\"], \"disabled_collisions\": 2}}"),
            std::string::npos)
      << r.out;
  const std::string panda = ROBOSCHED_SHARED_DIR "/robots/franka_panda_pybullet/panda.srdf";
  r = Cli("robot " + urdf + " --srdf " + panda);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("not in robot 'overlap_arm'"), std::string::npos) << r.err;
}

TEST(OwnRobotCliTest, PandaExampleValidatesWhereReachPlacedItsBase) {
  // The shipped example with its relative paths made absolute, so that it runs wherever the
  // checkout is (the Panda's URDF comes from the configured shared directory).
  const fs::path example = testing::SourceDir() / "experiments/scenarios/examples/panda";
  const fs::path urdf = ROBOSCHED_SHARED_DIR "/robots/franka_panda_pybullet/panda.urdf";
  if (!fs::exists(urdf)) GTEST_SKIP() << "no " << urdf.string();
  std::string text = testing::ReadText(example / "panda_setting1.yaml");
  const auto replace = [&text](const std::string& from, const std::string& to) {
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
      text.replace(at, from.size(), to);
      at += to.size();
    }
  };
  replace("urdf: ../../../../../shared/robots/franka_panda_pybullet/panda.urdf",
          "urdf: " + urdf.string());
  replace("srdf: panda.srdf", "srdf: " + (example / "panda.srdf").string());
  replace("../../../demos/", (testing::SourceDir() / "experiments/demos/").string());
  std::string name = "robosched_panda.";
  name.append(std::to_string(::getpid())).append(".yaml");
  const fs::path scenario = fs::temp_directory_path() / name;
  std::ofstream(scenario) << text;
  struct Remove {
    fs::path p;
    ~Remove() { fs::remove(p); }
  } remove{scenario};
  CliRun r = Cli("validate " + scenario.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("60 ok, 0 replanned, 0 failed"), std::string::npos) << r.out;
  r = Cli("reach " + scenario.string() + " --format json");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\"base\": {\"position\": [-0.100000, 0.000000, 0.000000]"),
            std::string::npos)
      << r.out;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc.at("at").at("reachable"), 17);
  EXPECT_EQ(doc.at("at").at("unreachable"), 0);
}

}  // namespace
}  // namespace robosched
