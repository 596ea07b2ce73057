// Deploy areas anywhere on the table: the layout warnings about slots off the table, slots
// overlapping an obstacle, an object or a slot of another area (slots turned with their area),
// none for the shipped example with two areas on opposite sides; and `robosched validate`
// checking the deposits `robosched run` makes.
#include <gtest/gtest.h>

#include <regex>

#include "robosched/sim/layout_warnings.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

std::string Example() {
  return (testing::SourceDir() / "experiments/scenarios/examples/03_two_deploy_areas.yaml")
      .string();
}

/// A scenario with one 5 cm cube and the deploy areas `areas` (YAML list items).
std::vector<std::string> Warnings(const std::string& areas, const std::string& extra = "") {
  const std::string text =
      "robot:\n  home: {position: [0.40, 0.0, 0.40], orientation: [0, 1, 0, 0]}\n"
      "deploy_areas:\n" +
      areas + "behaviors:\n  - {file: " +
      (testing::SourceDir() / "experiments/behaviors/pick_red.yaml").string() +
      "}\n"
      "objects:\n"
      "  - {id: cube, type: cube, size: [0.05, 0.05, 0.05], pose: {position: [0.48, 0.18, "
      "0.025]}, features: {color: red}}\n" +
      extra;
  return LayoutWarnings(testing::ScenarioFromText(text));
}

TEST(DeployLayout, TwoAreasOnOppositeSidesHaveNoWarnings) {
  EXPECT_TRUE(LayoutWarnings(LoadScenario(Example())).empty());
  EXPECT_TRUE(Warnings("  - {id: left, pose: {position: [0.5, 0.4, 0.025]}, slots: 2}\n"
                       "  - {id: right, pose: {position: [0.5, -0.4, 0.025]}, slots: 2}\n")
                  .empty());
}

TEST(DeployLayout, SlotsOffTheTable) {
  // The default table spans x -0.15..1.05, y -0.7..0.7; a row from y = 0.6 turned 90 deg
  // about z runs along +y: slots at y = 0.6, 0.7 (on the edge) and 0.8, 0.9 (off).
  const auto w = Warnings(
      "  - {id: edge, pose: {position: [0.3, 0.6, 0.025], orientation: [0.7071068, 0, 0, "
      "0.7071068]}, slots: 4, pitch_m: 0.1}\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "deploy area 'edge': 2 of its 4 slots lie off the table (the first, slot 2, at "
            "(0.300, 0.800) m): an object deposited there falls");
  // Without a table nothing is off it.
  EXPECT_TRUE(Warnings("  - {id: edge, pose: {position: [0.3, 0.6, 0.025], orientation: "
                       "[0.7071068, 0, 0, 0.7071068]}, slots: 4, pitch_m: 0.1}\n",
                       "table: none\n")
                  .empty());
}

TEST(DeployLayout, SlotsOverlappingAnObstacleOrAnObject) {
  // Slot 1 of the row from (0.38, 0.18) is at (0.48, 0.18), where the cube lies at t = 0.
  auto w = Warnings("  - {id: row, pose: {position: [0.38, 0.18, 0.025]}, slots: 2}\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "deploy area 'row': slot 1 overlaps object 'cube': a deposit there collides "
            "with it");
  w = Warnings("  - {id: row, pose: {position: [0.3, -0.4, 0.025]}, slots: 3}\n",
               "obstacles:\n  - {id: post, size: [0.04, 0.04, 0.4], pose: {position: [0.5, "
               "-0.4, 0.2]}}\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "deploy area 'row': slot 2 overlaps obstacle 'post': a deposit there collides "
            "with it");
}

TEST(DeployLayout, AreasTakingTheSameSpace) {
  // "b" turned 90 deg from (0.5, -0.5): its slot 1 is at (0.5, -0.4), slot 0 of "a".
  const auto w = Warnings(
      "  - {id: a, pose: {position: [0.5, -0.4, 0.025]}, slots: 2}\n"
      "  - {id: b, pose: {position: [0.5, -0.5, 0.025], orientation: [0.7071068, 0, 0, "
      "0.7071068]}, slots: 2}\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "deploy areas 'a' and 'b' overlap: slot a[0] and slot b[1] take the same space");
  // 6 cm apart: the 5 cm slots do not touch.
  EXPECT_TRUE(Warnings("  - {id: a, pose: {position: [0.5, -0.4, 0.025]}, slots: 2}\n"
                       "  - {id: b, pose: {position: [0.5, -0.34, 0.025]}, slots: 2}\n")
                  .empty());
}

/// "deploy" events of a trace CSV (time_s,process,behavior,event,detail): time and detail.
std::vector<std::pair<std::string, std::string>> TraceDeposits(const std::string& csv) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() >= 5 && f[3] == "deploy") out.emplace_back(f[0], f[4]);
  }
  return out;
}

// `validate --motion line` simulates the schedule `run` does and validates its deposits on the
// LWR 4 (planning-aware); the report's deploy motions start when the run's trace deposits.
TEST(DeployLayout, ValidateChecksTheDepositsOfTheRun) {
  const testing::TempDir tmp;
  const std::string trace = (tmp.path() / "trace.csv").string();
  const std::string report = (tmp.path() / "report.json").string();
  const std::string cli = std::string("'") + ROBOSCHED_CLI + "' ";
  const auto [run_out, run_rc] =
      testing::RunCommand(cli + "run '" + Example() + "' --trace '" + trace + "' 2>&1");
  ASSERT_EQ(run_rc, 0) << run_out;
  const auto [val_out, val_rc] = testing::RunCommand(
      cli + "validate '" + Example() + "' --motion line --brief --report '" + report + "' 2>&1");
  EXPECT_EQ(val_rc, 0) << val_out;
  EXPECT_NE(val_out.find("PASSED"), std::string::npos) << val_out;
  const auto deposits = TraceDeposits(testing::ReadText(trace));
  ASSERT_GE(deposits.size(), 2u);
  // Every deposit names its slot in one of the two areas.
  for (const auto& [t, detail] : deposits) {
    EXPECT_TRUE(std::regex_search(detail, std::regex(R"( -> deploy_(red|blue)\[[01]\] )")))
        << detail;
  }
  // The report's deploy motions, in order, start at the deposit times of the trace.
  const std::string json = testing::ReadText(report);
  static const std::regex kMotion(R"re("kind": ?"deploy"[^}]*?"start_s": ?([0-9.]+))re");
  std::vector<double> starts;
  for (auto it = std::sregex_iterator(json.begin(), json.end(), kMotion);
       it != std::sregex_iterator(); ++it)
    starts.push_back(std::stod((*it)[1]));
  ASSERT_EQ(starts.size(), deposits.size()) << json.substr(0, 2000);
  for (std::size_t i = 0; i < starts.size(); ++i)
    EXPECT_NEAR(starts[i], std::stod(deposits[i].first), 1e-6) << i;
}

}  // namespace
}  // namespace robosched
