// The calibrated paper scenarios that ship (experiments/scenarios/calibrated/, made by
// `robosched calibrate` on experiments/measured/paper_table.csv; docs/calibration.md) meet the
// cost model's targets against the paper's table: the median |ours/paper - 1| over the 42
// timing cells at most 0.15, every round-robin switch count within 30 % of the paper's. A model
// change that breaks the calibration fails here (recalibrate with the command in
// docs/calibration.md and regenerate the table reference).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "paper_table.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using testing::SourceDir;

std::vector<experiments::TableRow> Table(const std::string& dir) {
  const auto at = [&](const char* file) {
    return LoadScenario((SourceDir() / "experiments/scenarios" / dir / file).string());
  };
  return experiments::RunPaperTable(at("paper_setting1.yaml"), at("paper_setting2.yaml"), {});
}

TEST(CalibratedTable, MeetsThePaperWithinTheCalibrationTargets) {
  const auto rows = Table("calibrated");
  ASSERT_EQ(rows.size(), 14u);
  for (const auto& r : rows) EXPECT_EQ(r.outcome, RunOutcome::kCompleted) << r.scheduler;
  const experiments::TableDeviation d = experiments::CompareWithPaper(rows);
  EXPECT_EQ(d.cells, 42u);
  EXPECT_LE(d.median, 0.15) << "worst " << d.worst_cell << " " << d.worst;
  ASSERT_EQ(d.switches.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].scheduler.rfind("RR", 0) != 0) continue;
    EXPECT_LE(std::abs(d.switches[i]), 0.30)
        << "E" << rows[i].setting << " " << rows[i].scheduler << ": " << rows[i].switches
        << " switches, paper " << rows[i].paper_switches;
  }
}

// The scenarios as written are far from the paper's numbers: the calibration is what closes it.
TEST(CalibratedTable, TheUncalibratedScenariosAreFarOff) {
  const experiments::TableDeviation d = experiments::CompareWithPaper(Table("."));
  EXPECT_GT(d.median, 0.3);
}

}  // namespace
}  // namespace robosched
