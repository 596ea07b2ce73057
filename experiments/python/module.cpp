// robosched._core: the simulator, validation and single-shot learning for Python (docs/python.md).
// The Python package (robosched/__init__.py) turns the CLI's own text outputs returned here into
// Python values, so results are the CLI's by construction. The GIL is released while C++ works.
#include <fmt/format.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/placement.hpp"
#include "robosched/sim/scenario.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sim/validation.hpp"
#include "robosched/version.hpp"

namespace py = pybind11;

namespace robosched::python {

void RegisterSweep(py::module_& m);  // sweep_binding.cpp

namespace {

/// The check CLI11 runs on an option, with the CLI's message ("NAME: what").
void Check(const CLI::Validator& validator, const std::string& name, std::string value) {
  const std::string err = validator(value);
  if (!err.empty()) throw CLI::ValidationError(name, err);
}

const CLI::Validator& SchedulerNames() {
  static const CLI::IsMember names(
      std::vector<std::string>(std::begin(kPolicyNames), std::end(kPolicyNames)));
  return names;
}

/// A quantum given by Python as the CLI's --quantum: 0 (not given) keeps the scenario's.
double QuantumArg(const std::optional<double>& q) {
  if (!q) return 0.0;
  if (!std::isfinite(*q) || *q <= 0.0)
    throw CLI::ValidationError("--quantum", "the time slice must be > 0 seconds");
  return *q;
}

struct RunTexts {
  std::string json, csv, trace;
};

RunTexts Simulate(const std::string& scenario, const std::optional<std::string>& scheduler,
                  const std::optional<double>& quantum_s, bool physics) {
  Check(CLI::ExistingFile, "scenario", scenario);
  if (scheduler) Check(SchedulerNames(), "--scheduler", *scheduler);
  const double quantum = QuantumArg(quantum_s);
  py::gil_scoped_release release;
  Scenario sc = LoadScenario(scenario);
  if (scheduler) sc.scheduler = *scheduler;
  if (quantum != 0.0) sc.quantum_s = quantum;
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions opt;
  opt.record_trace = true;
  const BulletPlacementModel bullet;
  if (physics) opt.placement = &bullet;
  const RunResult r = robosched::Simulate(sc, *policy, opt);
  RunTexts out{cli::PrintRun(r, "json"), cli::PrintRun(r, "csv"), TraceToCsv(r.trace)};
  return out;
}

std::string Validate(const std::string& scenario, const std::optional<std::string>& scheduler,
                     const std::optional<double>& quantum_s,
                     const std::vector<std::string>& obstacles) {
  Check(CLI::ExistingFile, "scenario", scenario);
  if (scheduler) Check(SchedulerNames(), "--scheduler", *scheduler);
  cli::ScheduleArgs args;
  args.scenario = scenario;
  args.policy.scheduler = scheduler;
  if (QuantumArg(quantum_s) != 0.0) args.policy.quantum = quantum_s;
  for (const std::string& text : obstacles) {
    // "x,y,z,sx,sy,sz" as --add-obstacle takes it: the numbers here, their count and the sizes
    // in MakeObstacle, with the command line's messages.
    const auto count = static_cast<std::size_t>(std::count(text.begin(), text.end(), ',')) + 1;
    std::vector<double> values = cli::ParseNumbers(text, count, "--add-obstacle");
    cli::MakeObstacle(values, args.obstacles.size());
    args.obstacles.push_back(std::move(values));
  }
  py::gil_scoped_release release;
  cli::Schedule schedule = cli::LoadSchedule(args);
  ValidationOptions vo;  // the validate command's defaults (RRTConnect, seed 1, 20000 iterations)
  vo.extra_obstacles = schedule.obstacles;
  SimOptions so;
  so.record_motions = true;
  so.motion = schedule.timed.get();
  const RunResult run = robosched::Simulate(schedule.scenario, *schedule.policy, so);
  if (run.outcome != RunOutcome::kCompleted) {
    std::string msg = fmt::format("the schedule did not complete ({})", ToString(run.outcome));
    for (const auto& line : run.report) msg += "\n" + line;
    throw std::invalid_argument(msg);
  }
  return ValidationReportJson(ValidateSchedule(schedule.scenario, run, schedule.robot, vo));
}

/// A learned behavior: its YAML (SaveBehavior) and name.
struct LearnedBehavior {
  std::string name, yaml;
};

LearnedBehavior Learn(const std::string& demo, const std::string& scene,
                      const std::optional<std::string>& name) {
  Check(CLI::ExistingFile, "DEMO", demo);
  Check(CLI::ExistingFile, "--scene", scene);
  py::gil_scoped_release release;
  learning::LearnOptions opt;
  // Default: the demonstration's folder (experiments/demos/pick_red/demo.csv -> pick_red), as
  // scenarios name the behaviors they learn.
  const std::filesystem::path p(demo);
  opt.name = name ? *name
             : p.stem() == "demo" && p.has_parent_path()
                 ? std::filesystem::absolute(p).parent_path().filename().string()
                 : p.stem().string();
  const learning::LearnedDemonstration learned =
      learning::Learn(learning::LoadTrajectoryCsv(demo), learning::LoadScene(scene), opt);
  return {opt.name, SaveBehavior(learned.behavior)};
}

/// `robosched generalize`: the reproduced trajectory as its CSV text.
std::string Generalize(const std::string& behavior_yaml, const std::string& source,
                       const std::string& scene_path, const std::vector<std::string>& shifts,
                       const std::optional<std::string>& transform, double blend_window_s) {
  Check(CLI::ExistingFile, "--scene", scene_path);
  if (!(blend_window_s >= 0.0))
    throw CLI::ValidationError("--blend-window", "Value must be a non-negative number");
  py::gil_scoped_release release;
  constexpr double kDegToRad = std::numbers::pi / 180.0;
  const Behavior behavior = ParseBehavior(behavior_yaml, source);
  const learning::Scene original = learning::LoadScene(scene_path);
  learning::Scene scene = original;
  for (const auto& s : shifts) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(fmt::format("--shift '{}': expected ID=dx,dy,dz,dyaw_deg", s));
    const std::string id = s.substr(0, eq);
    const auto v = cli::ParseNumbers(s.substr(eq + 1), 4, fmt::format("--shift {}", id));
    scene = learning::ShiftObject(scene, id, {v[0], v[1], v[2]}, v[3] * kDegToRad);
  }
  if (transform) {
    const auto v = cli::ParseNumbers(*transform, 4, "--transform-scene");
    scene = learning::TransformScene(scene, {v[0], v[1], v[2]}, v[3] * kDegToRad);
  }
  learning::GeneralizeOptions opt;
  opt.blend_window_s = blend_window_s;
  const learning::SceneMatch match = learning::MatchScene(behavior, scene, &original);
  return learning::FormatTrajectoryCsv(learning::Reproduce(behavior, match.poses, opt));
}

}  // namespace
}  // namespace robosched::python

PYBIND11_MODULE(_core, m) {
  using namespace robosched::python;
  m.doc() = "robosched's C++ core; use the robosched package, not this module.";
  m.attr("__version__") = robosched::kVersion;
  m.attr("DEFAULT_BLEND_WINDOW_S") = robosched::learning::GeneralizeOptions{}.blend_window_s;

  // Input errors raise ValueError with the CLI's message (what `robosched: error:` prints).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CLI::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const robosched::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::out_of_range& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::runtime_error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def(
      "simulate",
      [](const std::string& scenario, const std::optional<std::string>& scheduler,
         const std::optional<double>& quantum_s, bool physics) {
        const RunTexts t = Simulate(scenario, scheduler, quantum_s, physics);
        return py::make_tuple(t.json, t.csv, t.trace);
      },
      py::arg("scenario"), py::arg("scheduler") = py::none(), py::arg("quantum_s") = py::none(),
      py::arg("physics") = false,
      "(run --format json, run --format csv, trace CSV) of one simulation.");
  m.def("validate", &Validate, py::arg("scenario"), py::arg("scheduler") = py::none(),
        py::arg("quantum_s") = py::none(), py::arg("obstacles") = std::vector<std::string>{},
        "The validate command's JSON report.");
  m.def(
      "learn",
      [](const std::string& demo, const std::string& scene,
         const std::optional<std::string>& name) {
        const LearnedBehavior b = Learn(demo, scene, name);
        return py::make_tuple(b.name, b.yaml);
      },
      py::arg("demo_csv"), py::arg("scene_yaml"), py::arg("name") = py::none(),
      "(name, behavior YAML) learned from one demonstration.");
  m.def("generalize", &Generalize, py::arg("behavior_yaml"), py::arg("source"),
        py::arg("scene_yaml"), py::arg("shifts") = std::vector<std::string>{},
        py::arg("transform") = py::none(),
        py::arg("blend_window_s") = robosched::learning::GeneralizeOptions{}.blend_window_s,
        "The reproduced trajectory as CSV text (t,x,y,z,qw,qx,qy,qz,gripper).");
  RegisterSweep(m);
}
