// calibrate: fit scenario parameters to measured runs (docs/calibration.md). The fitting is
// robosched::calibrate; this file parses the arguments, gathers the residual sources, and
// writes the calibrated scenarios and the report.
#include <fmt/format.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "robosched/calibrate/fit.hpp"
#include "robosched/calibrate/output.hpp"
#include "robosched/calibrate/parameters.hpp"

namespace robosched::cli {
namespace {

struct CalibrateArgs {
  static constexpr const char* kHelp =
      "Fit robot parameters (speeds, gripper times, deploy-area poses) so that the simulated "
      "runs of the scenarios match measured ones; write each calibrated scenario as a file that "
      "extends its input.";
  std::vector<std::string> scenarios, outputs;
  std::string measured, report, fit;
  double switch_weight = 0.0;
  double relative_step = 0.05;
  int starts = 8;
  std::uint64_t seed = 1;
  int max_iterations = 50;
  double loss_scale = 0.0;
};

/// The command as the calibrated files and the report quote it (paths as given).
std::string CommandLine(const CalibrateArgs& a) {
  std::string s = "robosched calibrate";
  for (const std::string& p : a.scenarios) s += " " + p;
  s += " --measured " + a.measured + " --fit " + a.fit;
  if (a.switch_weight != 0.0) s += fmt::format(" --switch-weight {}", a.switch_weight);
  if (a.relative_step != 0.05) s += fmt::format(" --relative-step {}", a.relative_step);
  if (a.starts != 8) s += fmt::format(" --starts {}", a.starts);
  if (a.seed != 1) s += fmt::format(" --seed {}", a.seed);
  if (a.max_iterations != 50) s += fmt::format(" --max-iterations {}", a.max_iterations);
  if (a.loss_scale != 0.0) s += fmt::format(" --loss-scale {}", a.loss_scale);
  for (const std::string& o : a.outputs) s += " -o " + o;
  if (!a.report.empty()) s += " --report " + a.report;
  return s;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(fmt::format("cannot write {}", path));
  Detail("wrote " + path);
}

void RunCalibrate(const CalibrateArgs& a) {
  if (a.outputs.size() != a.scenarios.size())
    throw CLI::ValidationError("-o", fmt::format("expected one -o per scenario ({}), got {}",
                                                 a.scenarios.size(), a.outputs.size()));
  std::vector<Scenario> scenarios;
  for (const std::string& path : a.scenarios) scenarios.push_back(LoadScenario(path));
  std::vector<calibrate::Parameter> parameters;
  std::istringstream names(a.fit);
  for (std::string name; std::getline(names, name, ',');) {
    if (name.empty()) continue;
    for (const auto& p : parameters)
      if (p.name == name) throw CLI::ValidationError("--fit", "parameter " + name + " given twice");
    parameters.push_back(calibrate::ResolveParameter(name, scenarios));
  }
  if (parameters.empty()) throw CLI::ValidationError("--fit", "expected at least one parameter");

  // The residual sources: measured whole runs (more kinds of measurement add theirs here).
  std::vector<std::unique_ptr<calibrate::ResidualSource>> owned;
  owned.push_back(std::make_unique<calibrate::MeasuredRunsSource>(
      calibrate::ReadMeasuredRuns(a.measured), scenarios.size(), a.switch_weight));
  std::vector<const calibrate::ResidualSource*> sources;
  for (const auto& s : owned) sources.push_back(s.get());

  calibrate::FitOptions options;
  options.relative_step = a.relative_step;
  options.starts = a.starts;
  options.seed = a.seed;
  options.max_iterations = a.max_iterations;
  options.loss_scale = a.loss_scale;
  sweep::Progress progress =
      StartProgress("calibrate", "starts", static_cast<std::uint64_t>(a.starts));
  options.on_start = [&progress](int start, int, double cost) {
    progress.Update(static_cast<std::uint64_t>(start));
    Detail(fmt::format("start {}: cost {:.6g}", start, cost));
  };
  const calibrate::FitResult fit = calibrate::Fit(scenarios, parameters, sources, options);
  progress.Finish(static_cast<std::uint64_t>(fit.starts));

  const std::string command = CommandLine(a);
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    WriteFile(a.outputs[i], calibrate::CalibratedScenarioText(
                                fit, fit.scenarios[i],
                                calibrate::RelativeTo(a.scenarios[i], a.outputs[i]), command));
  }
  if (!a.report.empty()) WriteFile(a.report, calibrate::ReportJson(fit, command));
  for (const auto& p : fit.parameters) fmt::print("{} = {}\n", p.name, calibrate::FormatFitted(p));
  fmt::print("median |sim/measured - 1|: {:.3f}", fit.median_abs_deviation);
  if (fit.worst)
    fmt::print(" (worst: {} {:+.3f})", fit.cells[*fit.worst].label,
               fit.cells[*fit.worst].Deviation());
  fmt::print("\n");
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  auto [cmd, args] = AddCommand<CalibrateArgs>(app, "calibrate", RunCalibrate);
  cmd->add_option("scenarios", args->scenarios,
                  "Scenario files (YAML); setting N of the measurements is the N-th")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--measured", args->measured,
                  "Measured runs (CSV: setting,scheduler,quantum_s and any of total_s,wait_s,"
                  "per_process_s,switches; docs/calibration.md)")
      ->required()
      ->check(CLI::ExistingFile);
  std::string names;
  for (const calibrate::ParameterInfo& p : calibrate::ParameterRegistry())
    names.append(names.empty() ? "" : ", ").append(p.name);
  cmd->add_option(
         "--fit", args->fit,
         "Parameters to fit, comma-separated scenario keys (bounds: docs/calibration.md): " + names)
      ->required();
  cmd->add_option("-o,--output", args->outputs,
                  "Calibrated scenario to write, one per scenario in order (extends the input)")
      ->required();
  cmd->add_option("--report", args->report, "Write the JSON report (values, uncertainties, cells)");
  cmd->add_option("--switch-weight", args->switch_weight,
                  "Weight of the switch-count residuals (sim - measured) / max(measured, 1); 0 "
                  "leaves switch counts out of the fit")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--relative-step", args->relative_step,
                  "Relative step of the central differences (large enough to see past the jumps "
                  "of the simulated cost)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
  cmd->add_option("--starts", args->starts,
                  "Multi-start points: the scenario's values, then a Latin hypercube")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--seed", args->seed, "Seed of the Latin hypercube")->capture_default_str();
  cmd->add_option("--loss-scale", args->loss_scale,
                  "Cauchy loss of this scale on the residuals (0: plain least squares): cells "
                  "far off weigh less")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--max-iterations", args->max_iterations, "Solver iterations per start")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
}

}  // namespace robosched::cli
