// `robosched calibrate` end to end: it writes calibrated scenarios that extend their inputs and
// load, a JSON report, the same bytes on every run; --help; bad measurements exit 2 naming the
// line.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "robosched/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ReadText;
using testing::RunCommand;
using testing::SourceDir;

std::string Cli() { return std::string("'") + ROBOSCHED_CALIBRATE_CLI + "'"; }

const char* kMeasured =
    "setting,scheduler,quantum_s,total_s,wait_s\n"
    "1,ps,,330,20\n"
    "1,rr,20,420,25\n"
    "1,sjf,,330,\n";

TEST(CalibrateCli, WritesScenariosThatExtendTheirInputsAndAReport) {
  const testing::TempDir tmp;
  const std::string csv = tmp.Write("measured.csv", kMeasured);
  std::filesystem::create_directories(tmp.path() / "out");
  const std::string scenario =
      (SourceDir() / "experiments/scenarios/examples/02_pick_place_preempt.yaml").string();
  const std::string out = (tmp.path() / "out" / "calibrated.yaml").string();
  const std::string report = (tmp.path() / "report.json").string();
  const std::string cmd = Cli() + " calibrate '" + scenario + "' --measured '" + csv +
                          "' --fit robot.linear_speed_m_per_s,robot.grasp_s --starts 2 -o '" + out +
                          "' --report '" + report + "' -q";
  const auto [stdout_1, rc] = RunCommand(cmd + " 2>&1");
  ASSERT_EQ(rc, 0) << stdout_1;
  EXPECT_NE(stdout_1.find("robot.grasp_s = "), std::string::npos) << stdout_1;
  EXPECT_NE(stdout_1.find("median |sim/measured - 1|"), std::string::npos);
  const std::string text = ReadText(out);
  EXPECT_NE(text.find("# Calibrated by robosched calibrate"), std::string::npos) << text;
  EXPECT_NE(text.find("#   robot.linear_speed_m_per_s = "), std::string::npos) << text;
  // The input, written relative to out/ (wherever the checkout and the temp dir are).
  const std::string relative =
      std::filesystem::path(scenario).lexically_relative(tmp.path() / "out").generic_string();
  EXPECT_EQ(relative.rfind("../", 0), 0u) << relative;
  EXPECT_NE(text.find("\nextends: " + relative + "\n"), std::string::npos) << text;
  const Scenario calibrated = LoadScenario(out);
  const Scenario original = LoadScenario(scenario);
  EXPECT_EQ(calibrated.behaviors.size(), original.behaviors.size());
  EXPECT_EQ(calibrated.objects.size(), original.objects.size());
  const nlohmann::json doc = nlohmann::json::parse(ReadText(report));
  ASSERT_EQ(doc["parameters"].size(), 2u);
  EXPECT_EQ(doc["parameters"][1]["name"], "robot.grasp_s");
  EXPECT_DOUBLE_EQ(doc["parameters"][1]["value"].get<double>(), calibrated.limits.grasp_s);
  EXPECT_DOUBLE_EQ(doc["parameters"][0]["value"].get<double>(),
                   calibrated.limits.linear_speed_m_per_s);
  EXPECT_EQ(doc["cells"].size(), 5u);
  EXPECT_TRUE(doc["worst"].contains("cell"));

  // Deterministic: a second run writes the same bytes.
  const std::string first = text, first_report = ReadText(report);
  ASSERT_EQ(RunCommand(cmd).second, 0);
  EXPECT_EQ(ReadText(out), first);
  EXPECT_EQ(ReadText(report), first_report);
}

TEST(CalibrateCli, HelpAndBadInput) {
  const auto [help, help_rc] = RunCommand(Cli() + " calibrate --help");
  EXPECT_EQ(help_rc, 0);
  EXPECT_NE(help.find("--measured"), std::string::npos);
  EXPECT_NE(help.find("--fit"), std::string::npos);
  const testing::TempDir tmp;
  const std::string scenario =
      (SourceDir() / "experiments/scenarios/examples/02_pick_place_preempt.yaml").string();
  const std::string bad = tmp.Write("bad.csv", "setting,scheduler,total_s\n1,ps,-5\n");
  const std::string base = Cli() + " calibrate '" + scenario + "' --measured '";
  const auto [err, rc] =
      RunCommand(base + bad + "' --fit robot.grasp_s -o '" + tmp.path().string() + "/o.yaml' 2>&1");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(
      err.find(bad + ":2: field 'total_s': expected a finite number of seconds > 0, got '-5'"),
      std::string::npos)
      << err;
  const std::string good = tmp.Write("good.csv", kMeasured);
  const auto [err2, rc2] =
      RunCommand(base + good + "' --fit robot.mass -o '" + tmp.path().string() + "/o.yaml' 2>&1");
  EXPECT_EQ(rc2, 2);
  EXPECT_NE(err2.find("unknown parameter 'robot.mass'"), std::string::npos) << err2;
  const auto [err3, rc3] = RunCommand(base + good + "' --fit robot.grasp_s 2>&1");
  EXPECT_EQ(rc3, 2) << err3;
}

}  // namespace
}  // namespace robosched
