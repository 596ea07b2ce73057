// The learn / generalize / demo-generate subcommands, driven as a user would.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "learning_test_util.hpp"
#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"

namespace robosched::learning {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out;
};

CliRun Cli(const std::string& args, const std::string& env = "") {
  // Per process: CTest runs the tests of this file in parallel.
  const fs::path log = fs::temp_directory_path() /
                       ("robosched_learn_cli_test." + std::to_string(::getpid()) + ".log");
  const std::string cmd =
      env + " " + ROBOSCHED_LEARN_CLI + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

class LearningCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("robosched_learn_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(LearningCli, LearnThenGeneralize) {
  const std::string demo = testing::DemoDir("pick_red");
  const CliRun learn = Cli("learn " + demo + "/demo.csv --scene " + demo + "/scene.yaml -o " +
                           P("b.yaml") + " --name pick_red");
  ASSERT_EQ(learn.code, 0) << learn.out;
  EXPECT_NE(learn.out.find("transfer frame f0 -> f1 (cube_red -> bin_red)"), std::string::npos)
      << learn.out;
  EXPECT_EQ(LoadBehavior(P("b.yaml")).name(), "pick_red");
  const CliRun same =
      Cli("generalize " + P("b.yaml") + " --scene " + demo + "/scene.yaml -o " + P("r.csv"));
  ASSERT_EQ(same.code, 0) << same.out;
  const Trajectory r = LoadTrajectoryCsv(P("r.csv"));
  const Trajectory d = testing::DemoTrajectory("pick_red");
  ASSERT_EQ(r.size(), d.size());
  for (std::size_t j = 0; j < r.size(); ++j) {
    ASSERT_LT((r.samples[j].pose.position - d.samples[j].pose.position).norm(), 1e-9);
  }
  const CliRun moved =
      Cli("generalize " + P("b.yaml") + " --scene " + demo + "/scene.yaml -o " + P("m.csv") +
          " --shift cube_red=0.05,-0.1,0,30 --transform-scene 0.02,0,0,15");
  ASSERT_EQ(moved.code, 0) << moved.out;
  EXPECT_GT(
      (LoadTrajectoryCsv(P("m.csv")).samples[300].pose.position - d.samples[300].pose.position)
          .norm(),
      0.01);
}

TEST_F(LearningCli, BadInputNamesFileAndRow) {
  std::ofstream(P("bad.csv"))
      << "t,x,y,z,qw,qx,qy,qz,gripper\n0,0,0,0,1,0,0,0,0\n0,0,0,0,1,0,0,0,0\n";
  const std::string demo = testing::DemoDir("pick_red");
  const CliRun r =
      Cli("learn " + P("bad.csv") + " --scene " + demo + "/scene.yaml -o " + P("b.yaml"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(P("bad.csv") + ":3: field 't'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(P("b.yaml")));
  const CliRun shift =
      Cli("generalize " + P("none.yaml") + " --scene " + demo + "/scene.yaml -o x.csv");
  EXPECT_NE(shift.code, 0);
}

TEST_F(LearningCli, PlotFailureIsReportedAfterTheBehaviorIsWritten) {
  const std::string demo = testing::DemoDir("pick_green");
  const CliRun r = Cli("learn " + demo + "/demo.csv --scene " + demo + "/scene.yaml -o " +
                           P("b.yaml") + " --plot " + P("seg.png"),
                       "ROBOSCHED_PYTHON=/nonexistent/python3");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("could not be made"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(P("b.yaml")));
  EXPECT_TRUE(fs::exists(P("seg_samples.csv")));
}

TEST_F(LearningCli, DemoGenerateReproducesTheShippedDemos) {
  const CliRun r = Cli("demo-generate --out " + P("demos"));
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* task : {"pick_red", "pick_green", "pick_blue"}) {
    for (const char* file : {"demo.csv", "scene.yaml"}) {
      std::ifstream a(P("demos") + "/" + task + "/" + file), b(testing::DemoDir(task) + "/" + file);
      std::stringstream sa, sb;
      sa << a.rdbuf();
      sb << b.rdbuf();
      EXPECT_EQ(sa.str(), sb.str()) << task << "/" << file << " differs from the shipped one";
    }
  }
  EXPECT_NE(Cli("learn --help").out.find("TCP position in m"), std::string::npos);
}

TEST_F(LearningCli, ImportKeyframesLearnReportAndRefuse) {
  {
    std::ofstream k(P("keys.csv"));
    k << testing::kHardCaseKeyframes;
    std::ofstream s(P("scene.yaml"));
    s << "tcp_start: {position: [0.4, 0, 0.4], orientation: [0, 1, 0, 0]}\n"
         "objects:\n"
         "  - {id: cube, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.42, 0.15, "
         "0.025]}, hull_radius_m: 0.09}\n"
         "  - {id: bin, type: bin, size: [0.2, 0.2, 0.08], pose: {position: [0.42, 0.52, 0.04]}, "
         "hull_radius_m: 0.2}\n";
    std::ofstream f(P("far.yaml"));
    f << "tcp_start: {position: [0.4, 0, 0.4], orientation: [0, 1, 0, 0]}\n"
         "objects:\n"
         "  - {id: cube, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [2.42, 0.15, "
         "0.025]}}\n";
  }
  // The quaternion order is required, never guessed.
  EXPECT_NE(Cli("import-demo keyframes " + P("keys.csv") + " -o " + P("d.csv")).code, 0);
  const CliRun imp = Cli("import-demo keyframes " + P("keys.csv") + " -o " + P("d.csv") +
                         " --quaternion-order wxyz --interpolation minimum-jerk --rate 100");
  ASSERT_EQ(imp.code, 0) << imp.out;
  EXPECT_EQ(LoadTrajectoryCsv(P("d.csv")).size(), 1251u);
  const CliRun learn =
      Cli("learn " + P("d.csv") + " --scene " + P("scene.yaml") + " -o " + P("b.yaml"));
  ASSERT_EQ(learn.code, 0) << learn.out;
  EXPECT_NE(learn.out.find("quality  3: transfer cube -> bin (progress)"), std::string::npos)
      << learn.out;
  const CliRun gen = Cli("generalize " + P("b.yaml") + " --scene " + P("scene.yaml") +
                         " --shift cube=0,-0.18,0,90 -o " + P("t.csv") + " --report " +
                         P("r.json") + " --transfer paper");
  ASSERT_EQ(gen.code, 0) << gen.out;
  EXPECT_NE(gen.out.find("warning: segment 3 (transfer cube -> bin (paper)): the path leaves"),
            std::string::npos)
      << gen.out;
  std::ifstream r(P("r.json"));
  std::stringstream rs;
  rs << r.rdbuf();
  EXPECT_NE(rs.str().find("\"stretch\""), std::string::npos);
  EXPECT_NE(rs.str().find("leaves the hull"), std::string::npos);
  // A demonstration that never comes near any object: exit 2 with the reason.
  const CliRun refused =
      Cli("learn " + P("d.csv") + " --scene " + P("far.yaml") + " -o " + P("x.yaml"));
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.out.find("never comes within the hull of any object"), std::string::npos)
      << refused.out;
  EXPECT_FALSE(fs::exists(P("x.yaml")));
}

}  // namespace
}  // namespace robosched::learning
