// robosched::calibrate: reading measured runs (each refusal), the parameter registry, and the
// fit: hidden parameters recovered from runs simulated with them, the same result every time.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/calibrate/fit.hpp"
#include "robosched/calibrate/output.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/common/random.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace robosched::calibrate {
namespace {

using testing::SourceDir;

/// The error message of parsing `text`, or "" when it parses.
std::string ParseError(const std::string& text) {
  try {
    ParseMeasuredRuns(text, "m.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MeasuredRuns, ReadsAnySubsetOfColumnsAndEmptyCells) {
  const MeasuredRuns m = ParseMeasuredRuns(
      "scheduler,setting,total_s,quantum_s,wait_s\nps,1,100.5,,\nrr,2,,20,3\nrr,2,80,40,\n",
      "m.csv");
  ASSERT_EQ(m.runs.size(), 3u);
  EXPECT_EQ(m.columns, (std::vector<Metric>{Metric::kTotal, Metric::kWait}));
  EXPECT_EQ(m.runs[0].scheduler, "ps");
  EXPECT_DOUBLE_EQ(*m.runs[0].values[0], 100.5);
  EXPECT_FALSE(m.runs[1].values[0].has_value());
  EXPECT_EQ(m.runs[1].setting, 2);
  EXPECT_DOUBLE_EQ(m.runs[2].quantum_s, 40.0);
  EXPECT_EQ(m.runs[2].line, 4);
  EXPECT_EQ(m.runs[2].Label(), "setting 2 rr(40)");
}

TEST(MeasuredRuns, RefusesBadMeasurementsNamingFileLineAndField) {
  const std::string h = "setting,scheduler,quantum_s,total_s,wait_s,switches\n";
  const std::pair<std::string, std::string> cases[] = {
      {h + "1,lottery,,10,1,0\n", "m.csv:2: field 'scheduler': expected one of ps, ps-np"},
      {h + "1,ps,,nan,1,0\n",
       "m.csv:2: field 'total_s': expected a finite number of seconds > 0, got 'nan'"},
      {h + "1,ps,,10,inf,0\n", "m.csv:2: field 'wait_s': expected a finite number"},
      {h + "1,ps,,-3,1,0\n",
       "m.csv:2: field 'total_s': expected a finite number of seconds > 0, got '-3'"},
      {h + "1,ps,,10,1,2.5\n",
       "m.csv:2: field 'switches': expected a whole number >= 0, got '2.5'"},
      {h + "0,ps,,10,1,0\n", "m.csv:2: field 'setting': expected a scenario number"},
      {h + "1,rr,,10,1,0\n", "m.csv:2: field 'quantum_s': expected a quantum > 0 for rr"},
      {h + "1,ps,20,10,1,0\n", "m.csv:2: field 'quantum_s': expected no quantum for ps"},
      {h + "1,ps,,10,1,0\n1,sjf,,10,1,0\n1,ps,,11,1,0\n",
       "m.csv:4: field 'scheduler': expected each run once, got setting 1 ps again (first on line "
       "2)"},
      {h + "1,ps,,10\n", "m.csv:2: field '': expected 6 fields (as the header), got 4"},
      {"setting,scheduler,speed\n1,ps,3\n",
       "m.csv:1: field 'speed': unknown column; expected setting"},
      {"scheduler,total_s\nps,3\n", "m.csv:1: field 'setting': missing required column"},
      {"setting,total_s\n1,3\n", "m.csv:1: field 'scheduler': missing required column"},
      {"setting,scheduler\n1,ps\n",
       "m.csv:1: field 'total_s': expected at least one measured column"},
      {"setting,scheduler,total_s,total_s\n1,ps,3,3\n",
       "m.csv:1: field 'total_s': expected each column once"},
      {h + "1,ps,,,,\n", "m.csv:2: field '': expected at least one measured value"},
      {h, "m.csv:1: field '': expected at least one measured run"},
      {"", "m.csv:1: field 'setting': expected a header line"},
  };
  for (const auto& [text, message] : cases) {
    const std::string got = ParseError(text);
    EXPECT_EQ(got.rfind(message, 0), 0u) << "input:\n" << text << "got: " << got;
  }
}

TEST(MeasuredRuns, ShippedPaperTableReads) {
  const MeasuredRuns m =
      ReadMeasuredRuns((SourceDir() / "experiments/measured/paper_table.csv").string());
  EXPECT_EQ(m.runs.size(), 14u);
  EXPECT_EQ(m.columns.size(), 4u);
}

TEST(Parameters, RegistryResolvesRobotAndDeployAreaKeys) {
  const Scenario s = LoadScenario(
      (SourceDir() / "experiments/scenarios/examples/02_pick_place_preempt.yaml").string());
  const std::vector<Scenario> v = {s};
  const Parameter speed = ResolveParameter("robot.linear_speed_m_per_s", v);
  EXPECT_DOUBLE_EQ(speed.start, 0.01);
  EXPECT_GT(speed.lower, 0.0);
  const Parameter y = ResolveParameter("deploy_areas.deploy.y", v);
  EXPECT_EQ(y.id, "deploy");
  EXPECT_DOUBLE_EQ(y.start, -0.05);
  EXPECT_NEAR(y.lower, -0.25, 1e-12);  // relative bounds: start -+ 0.2 m
  Scenario c = s;
  const Parameter yaw = ResolveParameter("deploy_areas.deploy.yaw", v);
  yaw.Set(c, 0.5);
  EXPECT_NEAR(yaw.Get(c), 0.5, 1e-12);
  EXPECT_THROW(ResolveParameter("robot.mass", v), std::invalid_argument);
  EXPECT_THROW(ResolveParameter("deploy_areas.nowhere.x", v), std::invalid_argument);
  for (const ParameterInfo& info : ParameterRegistry())
    EXPECT_LT(info.lower, info.upper) << info.name;
}

/// A measured-runs CSV of `scenario` simulated as it is, each time with a seeded Gaussian noise
/// of 1 % (a measurement's), to 1 ms. No per_process_s: it is total_s / processes, the same
/// information twice.
std::string SimulatedCsv(const Scenario& scenario) {
  Random noise(7);
  const auto noisy = [&noise](double v) { return v * (1.0 + 0.01 * noise.Normal()); };
  CsvWriter csv;
  csv.Row({"setting", "scheduler", "quantum_s", "total_s", "wait_s", "switches"});
  const std::pair<const char*, double> runs[] = {{"ps", 0}, {"sjf", 0}, {"rr", 20}, {"rr", 60}};
  for (const auto& [name, q] : runs) {
    const RunResult r = Simulate(scenario, *MakePolicy(name, q));
    csv.Field(1).Field(name);
    if (q > 0) {
      csv.Field(q);
    } else {
      csv.Field("");
    }
    csv.Fixed(noisy(r.total.seconds()), 3);
    if (r.mean_wait_s() >= 0.0005) {
      csv.Fixed(noisy(r.mean_wait_s()), 3);
    } else {
      csv.Field("");  // relative residuals need a wait > 0: not measured
    }
    csv.Field(r.context_switches()).EndRow();
  }
  return csv.Take();
}

struct Recovery {
  Scenario start;
  std::vector<Parameter> params;
  std::string csv;
};

Recovery HiddenValues() {
  Recovery r;
  r.start = LoadScenario(
      (SourceDir() / "experiments/scenarios/examples/02_pick_place_preempt.yaml").string());
  Scenario hidden = r.start;
  hidden.limits.linear_speed_m_per_s = 0.016;
  hidden.limits.grasp_s = 3.5;
  r.csv = SimulatedCsv(hidden);
  r.params = {ResolveParameter("robot.linear_speed_m_per_s", {r.start}),
              ResolveParameter("robot.grasp_s", {r.start})};
  return r;
}

FitResult FitRecovery(const Recovery& r) {
  const MeasuredRunsSource source(ParseMeasuredRuns(r.csv, "hidden.csv"), 1, 0.0);
  FitOptions options;
  options.starts = 3;
  options.relative_step = 0.01;
  options.max_iterations = 100;
  return Fit({r.start}, r.params, {&source}, options);
}

TEST(Fit, RecoversHiddenParametersWithinTheirUncertainty) {
  const Recovery r = HiddenValues();
  const FitResult fit = FitRecovery(r);
  ASSERT_EQ(fit.parameters.size(), 2u);
  const double truth[] = {0.016, 3.5};
  for (std::size_t i = 0; i < 2; ++i) {
    const FittedParameter& p = fit.parameters[i];
    ASSERT_TRUE(p.sigma.has_value()) << p.name;
    EXPECT_GT(*p.sigma, 0.0) << p.name;
    EXPECT_LE(std::abs(p.value - truth[i]), 3.0 * *p.sigma)
        << p.name << " = " << p.value << " +- " << *p.sigma;
    EXPECT_LT(*p.sigma, 0.5 * truth[i]) << p.name;  // and the uncertainty says something
  }
  EXPECT_LT(fit.median_abs_deviation, 0.03);  // the noise
  EXPECT_GE(fit.cells.size(), 8u);            // 4 runs: total, switches, most waits
  EXPECT_EQ(fit.scenarios.front().limits.grasp_s, fit.parameters[1].value);
}

TEST(Fit, SameInputsGiveTheSameBytes) {
  const Recovery r = HiddenValues();
  const FitResult a = FitRecovery(r), b = FitRecovery(r);
  EXPECT_EQ(ReportJson(a, "cmd"), ReportJson(b, "cmd"));
  EXPECT_EQ(CalibratedScenarioText(a, a.scenarios[0], "base.yaml", "cmd"),
            CalibratedScenarioText(b, b.scenarios[0], "base.yaml", "cmd"));
}

TEST(Fit, UncertaintyIsNotAvailableWhenAParameterHasNoEffect) {
  // Jobs have fixed durations: the speed changes nothing, the Jacobian is rank-deficient.
  const Scenario s = testing::ScenarioFromText(
      "jobs:\n  - {id: a, burst_s: 5}\n  - {id: b, burst_s: 7, arrival_s: 1}\n");
  const MeasuredRunsSource source(
      ParseMeasuredRuns("setting,scheduler,total_s,wait_s\n1,ps,12.5,2\n1,sjf,12,2.5\n", "j.csv"),
      1, 0.0);
  FitOptions options;
  options.starts = 1;
  const FitResult fit =
      Fit({s}, {ResolveParameter("robot.linear_speed_m_per_s", {s})}, {&source}, options);
  EXPECT_FALSE(fit.parameters[0].sigma.has_value());
  EXPECT_NE(ReportJson(fit, "cmd").find("\"sigma\": null"), std::string::npos);
  EXPECT_NE(CalibratedScenarioText(fit, fit.scenarios[0], "b.yaml", "cmd").find("+- n/a m/s"),
            std::string::npos);
}

TEST(Fit, RefusesASettingWithoutScenario) {
  try {
    MeasuredRunsSource(ParseMeasuredRuns("setting,scheduler,total_s\n1,ps,3\n3,ps,4\n", "m.csv"), 2,
                       0.0);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "m.csv:3: field 'setting': expected a setting from 1 to 2 (one per scenario given), "
              "got 3");
  }
}

}  // namespace
}  // namespace robosched::calibrate
