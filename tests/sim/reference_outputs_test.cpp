// Reference outputs: what the shipped scenarios produce today, byte for byte. Each case writes
// one or more outputs and compares them with the files committed under tests/golden/reference/:
//  * table.csv: the paper's table (`robosched table --format csv`, in-process);
//  * run_<scenario>_<scheduler>.{json,csv,trace.csv}: `robosched run` of every shipped scenario
//    (experiments/scenarios/*.yaml and examples/*.yaml) under its own scheduler and under ps,
//    sjf, rr q = 20 and rr q = 60, with the event trace (--trace);
//  * validate_paper_setting1.json: `robosched validate --report` with its default scheduler;
//  * run_02_pick_place_preempt_physics.json: `robosched run --physics` (Bullet).
// The `run` and `validate` cases spawn the command line (the outputs are what users see).
//
// To regenerate after a deliberate change of the model, run
//   ROBOSCHED_UPDATE_REFERENCE=1 ctest --test-dir build -R ReferenceOutputs
// which rewrites the files; review the diff by hand and explain it in the commit message.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "paper_table.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::ReadText;
using testing::SourceDir;

std::filesystem::path ReferenceDir() { return SourceDir() / "tests/golden/reference"; }

bool Updating() {
  const char* update = std::getenv("ROBOSCHED_UPDATE_REFERENCE");
  return update != nullptr && std::string(update) == "1";
}

/// Compares `text` with the reference file `name` (or rewrites it when updating).
void CheckReference(const std::string& name, const std::string& text) {
  const auto path = ReferenceDir() / name;
  if (Updating()) {
    std::filesystem::create_directories(ReferenceDir());
    std::ofstream(path, std::ios::binary) << text;
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(path))
      << path.string() << " is missing; run with ROBOSCHED_UPDATE_REFERENCE=1 to create it";
  EXPECT_TRUE(text == ReadText(path))
      << name << " differs from " << path.string() << "; today's output:\n"
      << text.substr(0, 4000);
}

/// Runs the command line with `args`; returns its standard output and exit status.
std::pair<std::string, int> RunCli(const std::string& args) {
  return testing::RunCommand(std::string("'") + ROBOSCHED_CLI + "' " + args + " 2>/dev/null");
}

struct Shipped {
  const char* name;  ///< Reference file stem.
  const char* path;  ///< Relative to experiments/scenarios.
};
constexpr Shipped kScenarios[] = {
    {"paper_setting1", "paper_setting1.yaml"},
    {"paper_setting2", "paper_setting2.yaml"},
    {"01_two_jobs_rr", "examples/01_two_jobs_rr.yaml"},
    {"02_pick_place_preempt", "examples/02_pick_place_preempt.yaml"},
    {"03_two_deploy_areas", "examples/03_two_deploy_areas.yaml"},
};

struct Schedule {
  const char* name;  ///< Reference file suffix.
  const char* args;  ///< Extra arguments of `run`.
};
constexpr Schedule kSchedules[] = {
    {"own", ""},
    {"ps", "--scheduler ps"},
    {"sjf", "--scheduler sjf"},
    {"rr20", "--scheduler rr --quantum 20"},
    {"rr60", "--scheduler rr --quantum 60"},
};

std::string ScenarioPath(const Shipped& s) {
  return (SourceDir() / "experiments/scenarios" / s.path).string();
}

TEST(ReferenceOutputs, EveryShippedScenarioIsCovered) {
  std::vector<std::string> covered;
  for (const auto& s : kScenarios) covered.push_back(ScenarioPath(s));
  for (const char* dir : {"experiments/scenarios", "experiments/scenarios/examples"}) {
    for (const auto& entry : std::filesystem::directory_iterator(SourceDir() / dir)) {
      if (entry.path().extension() != ".yaml") continue;
      EXPECT_NE(std::find(covered.begin(), covered.end(), entry.path().string()), covered.end())
          << entry.path().string() << " has no reference outputs; add it to kScenarios";
    }
  }
}

TEST(ReferenceOutputs, PaperTableCsv) {
  const Scenario s1 =
      LoadScenario((SourceDir() / "experiments/scenarios/calibrated/paper_setting1.yaml").string());
  const Scenario s2 =
      LoadScenario((SourceDir() / "experiments/scenarios/calibrated/paper_setting2.yaml").string());
  CheckReference("table.csv", experiments::TableCsv(experiments::RunPaperTable(s1, s2, {})));
}

class ReferenceRun : public ::testing::TestWithParam<std::pair<Shipped, Schedule>> {};

TEST_P(ReferenceRun, JsonCsvAndTrace) {
  const auto& [scenario, schedule] = GetParam();
  const std::string stem = std::string("run_") + scenario.name + "_" + schedule.name;
  const testing::TempDir tmp;
  const std::string trace = (tmp.path() / "trace.csv").string();
  const std::string base = "run '" + ScenarioPath(scenario) + "' " + schedule.args;
  const auto [json, json_rc] = RunCli(base + " --format json --trace '" + trace + "'");
  EXPECT_EQ(json_rc, 0);
  CheckReference(stem + ".json", json);
  CheckReference(stem + ".trace.csv", ReadText(trace));
  const auto [csv, csv_rc] = RunCli(base + " --format csv");
  EXPECT_EQ(csv_rc, 0);
  CheckReference(stem + ".csv", csv);
}

std::vector<std::pair<Shipped, Schedule>> AllRuns() {
  std::vector<std::pair<Shipped, Schedule>> out;
  for (const auto& s : kScenarios) {
    for (const auto& k : kSchedules) out.emplace_back(s, k);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Shipped, ReferenceRun, ::testing::ValuesIn(AllRuns()),
                         [](const auto& info) {
                           return std::string(info.param.first.name) + "_" + info.param.second.name;
                         });

TEST(ReferenceOutputs, ValidateReportPaperSetting1) {
  const testing::TempDir tmp;
  const std::string report = (tmp.path() / "report.json").string();
  const auto [out, rc] =
      RunCli("validate '" + ScenarioPath(kScenarios[0]) + "' --quiet --report '" + report + "'");
  EXPECT_EQ(rc, 0) << out;
  CheckReference("validate_paper_setting1.json", ReadText(report));
}

TEST(ReferenceOutputs, RunWithPhysics) {
  const auto [json, rc] =
      RunCli("run '" + ScenarioPath(kScenarios[3]) + "' --physics --format json");
  EXPECT_EQ(rc, 0);
  CheckReference("run_02_pick_place_preempt_physics.json", json);
}

}  // namespace
}  // namespace robosched
