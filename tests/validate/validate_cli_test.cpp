// `robosched validate` through the built executable: exit codes, the report and the export.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "robosched/scheduler/policy.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Validate(const std::string& args) {
  // Not a TempDir: the caller's TempDir of the same test would be wiped by a second one.
  // Per process: CTest runs the tests of this file in parallel.
  const std::string tag = std::to_string(::getpid());
  const auto out =
      std::filesystem::temp_directory_path() / ("robosched_validate_cli." + tag + ".out");
  const auto err =
      std::filesystem::temp_directory_path() / ("robosched_validate_cli." + tag + ".err");
  const std::string cmd = std::string(ROBOSCHED_CLI) + " validate " + args + " > " + out.string() +
                          " 2> " + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadText(out),
          testing::ReadText(err)};
}

std::string Paper() {
  return (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
}

/// "x,y,z,sx,sy,sz" of a 4 cm box half-way along the first transfer of the PS schedule.
std::string BoxOnFirstTransfer() {
  const Scenario sc = LoadScenario(Paper());
  const auto policy = MakePolicy("ps", 0.0);
  SimOptions o;
  o.record_motions = true;
  const RunResult r = Simulate(sc, *policy, o);
  for (const auto& m : r.motions) {
    if (m.kind != MotionKind::kTransfer) continue;
    // Half-way along the path length (samples may crowd where the robot dwells).
    double length = 0.0;
    for (std::size_t k = 1; k < m.poses.size(); ++k)
      length += TranslationDistance(m.poses[k - 1], m.poses[k]);
    double walked = 0.0;
    Eigen::Vector3d p = m.poses.back().position;
    for (std::size_t k = 1; k < m.poses.size(); ++k) {
      walked += TranslationDistance(m.poses[k - 1], m.poses[k]);
      if (walked >= length / 2) {
        p = m.poses[k].position;
        break;
      }
    }
    std::ostringstream s;
    s.precision(17);
    s << p.x() << "," << p.y() << "," << p.z() << ",0.04,0.04,0.04";
    return s.str();
  }
  return "";
}

TEST(ValidateCli, DefaultScenarioPassesAndWritesReportAndExport) {
  testing::TempDir dir;
  const auto report = dir.path() / "report.json";
  const auto exp = dir.path() / "export";
  const CliRun r = Validate(Paper() + " --scheduler rr --quantum 80 --report " + report.string() +
                            " --export " + exp.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos);
  const std::string json = testing::ReadText(report);
  for (const char* key : {"\"motions\"", "\"process\"", "\"kind\"", "\"start_s\"", "\"end_s\"",
                          "\"status\"", "\"placements\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_NE(json.find("\"kind\": \"deploy\""), std::string::npos);
  const std::string csv = testing::ReadText(exp / "trajectory.csv");
  EXPECT_EQ(csv.rfind("t,lwr_joint_1,lwr_joint_2,lwr_joint_3,lwr_joint_4,lwr_joint_5,"
                      "lwr_joint_6,lwr_joint_7\n",
                      0),
            0u);
}

TEST(ValidateCli, ObstacleOnATransferIsReplannedAndStillPasses) {
  const std::string box = BoxOnFirstTransfer();
  ASSERT_FALSE(box.empty());
  testing::TempDir dir;
  const auto report = dir.path() / "report.json";
  const CliRun r = Validate(Paper() + " --add-obstacle " + box + " --report " + report.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string json = testing::ReadText(report);
  EXPECT_NE(json.find("\"status\": \"replanned\""), std::string::npos);
  EXPECT_NE(json.find("\"obstacle_1\""), std::string::npos);
  EXPECT_NE(json.find("\"collision\""), std::string::npos);
}

TEST(ValidateCli, ObstacleEnclosingAnObjectFailsWithExitCodeOne) {
  const Scenario sc = LoadScenario(Paper());
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (const auto& o : sc.objects) {
    if (o.resource.id == "cube_red_1") at = o.resource.pose.position;
  }
  std::ostringstream cage;
  cage << at.x() << "," << at.y() << "," << at.z() << ",0.16,0.16,0.16";
  const CliRun r = Validate(Paper() + " --quiet --add-obstacle " + cage.str());
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("failed"), std::string::npos);
  EXPECT_NE(r.out.find("obstacle_1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAILED"), std::string::npos);
}

TEST(ValidateCli, BadInputIsAClearErrorNotACrash) {
  // An obstacle on the robot's start configuration.
  CliRun r = Validate(Paper() + " --add-obstacle 0,0,0.35,0.2,0.2,0.2");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("obstacle_1"), std::string::npos) << r.err;
  // Malformed obstacle boxes.
  r = Validate(Paper() + " --add-obstacle 1,2,3");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("x,y,z,sx,sy,sz"), std::string::npos) << r.err;
  r = Validate(Paper() + " --add-obstacle 0.5,0,0.1,0.1,-0.1,0.1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("> 0"), std::string::npos) << r.err;
  // An unknown planner.
  r = Validate(Paper() + " --planner NoSuchPlanner --add-obstacle " + BoxOnFirstTransfer());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("RRTConnect"), std::string::npos) << r.err;
  // A malformed robot description.
  testing::TempDir dir;
  const std::string urdf = dir.Write("bad.urdf", "<robot name='x'><link name='a'></robot>");
  r = Validate(Paper() + " --robot " + urdf);
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("bad.urdf"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace robosched
