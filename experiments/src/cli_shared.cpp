#include "cli_shared.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <fstream>
#include <locale>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "plot_script.hpp"
#include "robosched/common/csv_writer.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/validation.hpp"
#include "robosched/sim/workcell_robot.hpp"

namespace robosched::cli {
namespace {

/// A value for an error message: at most 80 characters of it.
std::string QuoteValue(const std::string& text) {
  return text.size() <= 80 ? text : text.substr(0, 77) + "...";
}
const char* OutcomeName(RunOutcome o) { return ToString(o); }

/// The number `text` spells, when all of it is one finite number.
std::optional<double> FiniteValue(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::string PrintRun(const RunResult& r, const std::string& format) {
  std::string out;
  if (format == "csv") {
    CsvWriter csv;
    csv.Row({"process", "behavior", "ready_s", "first_active_s", "terminated_s", "flow_s", "wait_s",
             "ready_total_s", "active_s", "preemptions"});
    for (const auto& p : r.processes) {
      csv.Field(p.process)
          .Field(p.behavior)
          .Field(FormatSeconds(p.ready))
          .Field(FormatSeconds(p.first_active))
          .Field(p.finished ? FormatSeconds(p.terminated) : "")
          .Field(p.finished ? FormatSeconds(p.flow()) : "")
          .Field(FormatSeconds(p.wait()))
          .Field(FormatSeconds(p.ready_total))
          .Field(FormatSeconds(p.active_total))
          .Field(p.preemptions)
          .EndRow();
    }
    return csv.Take();
  }
  if (format == "json") {
    // Simulated times are integer nanoseconds, written exactly (kRunLayout); means are doubles.
    Json processes = Json::array();
    for (const auto& p : r.processes) {
      processes.push_back({{"process", p.process},
                           {"behavior", p.behavior},
                           {"ready_s", p.ready.ns()},
                           {"first_active_s", p.first_active.ns()},
                           {"terminated_s", p.terminated.ns()},
                           {"flow_s", p.flow().ns()},
                           {"wait_s", p.wait().ns()},
                           {"ready_total_s", p.ready_total.ns()},
                           {"active_s", p.active_total.ns()},
                           {"preemptions", p.preemptions},
                           {"finished", p.finished},
                           {"failed", p.failed},
                           {"retries", p.retries},
                           {"failure", p.failure}});
    }
    const Json doc = {{"scheduler", r.scheduler},
                      {"outcome", OutcomeName(r.outcome)},
                      {"total_s", r.total.ns()},
                      {"context_switches", r.context_switches()},
                      {"mean_flow_s", r.mean_flow_s()},
                      {"mean_wait_s", r.mean_wait_s()},
                      {"task_motion_s", r.task_motion.ns()},
                      {"switch_motion_s", r.switch_motion.ns()},
                      {"processes", std::move(processes)},
                      {"report", r.report}};
    static const JsonLayout kRunLayout = [] {
      JsonLayout l;
      l.decimals = 9;
      l.nanosecond_members = {"total_s",        "task_motion_s", "switch_motion_s", "ready_s",
                              "first_active_s", "terminated_s",  "flow_s",          "wait_s",
                              "ready_total_s",  "active_s"};
      return l;
    }();
    return WriteJson(doc, kRunLayout);
  }
  out += fmt::format("scheduler {}  outcome {}\n", r.scheduler, OutcomeName(r.outcome));
  out += fmt::format("{:<16} {:<12} {:>10} {:>10} {:>11} {:>10} {:>10} {:>10} {:>10} {:>5}\n",
                     "process", "behavior", "ready_s", "active1_s", "terminated", "flow_s",
                     "wait_s", "ready_tot", "active_s", "pre");
  for (const auto& p : r.processes) {
    out += fmt::format(
        "{:<16} {:<12} {:>10.3f} {:>10.3f} {:>11} {:>10} {:>10.3f} {:>10.3f} {:>10.3f} {:>5}\n",
        p.process, p.behavior, p.ready.seconds(), p.first_active.seconds(),
        p.finished ? fmt::format("{:.3f}", p.terminated.seconds())
        : p.failed ? "failed"
                   : "-",
        p.finished ? fmt::format("{:.3f}", p.flow().seconds()) : "-", p.wait().seconds(),
        p.ready_total.seconds(), p.active_total.seconds(), p.preemptions);
  }
  for (const auto& p : r.processes) {
    if (p.failed)
      out +=
          fmt::format("failed {} at {:.3f} s: {}\n", p.process, p.terminated.seconds(), p.failure);
  }
  out += fmt::format(
      "total {:.3f} s, {} context switches, mean flow {:.3f} s, mean wait {:.3f} s, mean ready "
      "{:.3f} s\n"
      "robot time: task motion {:.3f} s, context-switch motion {:.3f} s\n",
      r.total.seconds(), r.context_switches(), r.mean_flow_s(), r.mean_wait_s(),
      r.mean_ready_total_s(), r.task_motion.seconds(), r.switch_motion.seconds());
  return out;
}

CLI::Validator FiniteNumber(const std::string& what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string {
        if (!FiniteValue(text))
          return fmt::format("'{}' is not a finite number (expected {})", QuoteValue(text), what);
        return "";
      },
      "NUMBER");
}

CLI::Validator PositiveSeconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> v = FiniteValue(text);
        if (!v || *v <= 0.0 || *v > kMaxOptionSeconds) {
          return fmt::format("expected seconds > 0 (at most {:g}), got '{}'", kMaxOptionSeconds,
                             QuoteValue(text));
        }
        return "";
      },
      "SECONDS>0");
}

CLI::Option* AddSeconds(CLI::App& cmd, const std::string& name, double& seconds,
                        const std::string& help) {
  return cmd.add_option(name, seconds, help)->capture_default_str()->check(PositiveSeconds());
}

void AddPolicyOptions(CLI::App& cmd, PolicyArgs& args) {
  cmd.add_option("--scheduler", args.scheduler,
                 "Policy: ps, ps-np, sjf, srtf, rr, fcfs (default: the scenario's)")
      ->check(CLI::IsMember(
          std::vector<std::string>(std::begin(kPolicyNames), std::end(kPolicyNames))));
  cmd.add_option("--quantum", args.quantum, "Round-robin time slice, seconds (> 0)")
      ->check(PositiveSeconds());
}

void ApplyPolicyOptions(const PolicyArgs& args, Scenario& scenario) {
  if (args.scheduler) scenario.scheduler = *args.scheduler;
  if (args.quantum) scenario.quantum_s = *args.quantum;
}

WorkcellBox MakeObstacle(const std::vector<double>& v, std::size_t index) {
  const std::string text = fmt::format("{}", fmt::join(v, ","));
  if (v.size() != 6) {
    throw CLI::ValidationError(
        "--add-obstacle",
        fmt::format("'{}': expected x,y,z,sx,sy,sz (6 numbers, metres), got {}", text, v.size()));
  }
  if (!(v[3] > 0 && v[4] > 0 && v[5] > 0)) {
    throw CLI::ValidationError("--add-obstacle",
                               fmt::format("'{}': sizes sx,sy,sz must be > 0 metres", text));
  }
  WorkcellBox b;
  b.id = fmt::format("obstacle_{}", index + 1);
  b.pose.position = Eigen::Vector3d(v[0], v[1], v[2]);
  b.size_m = Eigen::Vector3d(v[3], v[4], v[5]);
  return b;
}

void AddRobotOptions(CLI::App& cmd, ScheduleArgs& args) {
  cmd.add_option("--robot", args.robot,
                 "Robot URDF (default: the scenario's robot.urdf, else the project's KUKA LWR 4)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--srdf", args.srdf,
                 "The robot's SRDF (MoveIt's semantic description: disable_collisions, groups, "
                 "group_state poses); default: the scenario's robot.srdf")
      ->check(CLI::ExistingFile);
}

void AddScheduleOptions(CLI::App& cmd, ScheduleArgs& args) {
  cmd.add_option("scenario", args.scenario, "Scenario file (YAML; see docs/scenario-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  AddPolicyOptions(cmd, args.policy);
  cmd.add_option("--add-obstacle", args.obstacles,
                 "Extra obstacle box x,y,z,sx,sy,sz for validation: centre and full extents in "
                 "metres, world frame, axis-aligned (repeatable)")
      ->delimiter(',')
      ->check(FiniteNumber("metres"));
  AddRobotOptions(cmd, args);
  cmd.add_option("--motion", args.motion,
                 "Timing of the schedule: robot (TCP limits and the joints' velocity limits, "
                 "default) or line (TCP limits only, as `run`)")
      ->check(CLI::IsMember({"robot", "line"}));
}

Schedule LoadSchedule(const ScheduleArgs& args) {
  Schedule s;
  s.scenario = LoadScenario(args.scenario);
  Scenario& sc = s.scenario;
  ApplyPolicyOptions(args.policy, sc);
  for (std::size_t i = 0; i < args.obstacles.size(); ++i)
    s.obstacles.push_back(MakeObstacle(args.obstacles[i], i));
  s.policy = MakePolicy(sc.scheduler, sc.quantum_s);
  s.urdf = !args.robot.empty() ? args.robot
           : !sc.workcell.robot_urdf.empty()
               ? sc.workcell.robot_urdf
               : ExperimentsDir() + "/robots/kuka_lwr4/kuka_lwr4.urdf";
  if (!args.srdf.empty()) sc.workcell.robot_srdf = args.srdf;
  s.robot = std::make_shared<const planning::RobotModel>(
      planning::RobotModel::LoadUrdf(s.urdf, WorkcellTool(sc.workcell)));
  ReportRobotWarnings(*s.robot);
  WorkcellAllowedCollisions(sc, *s.robot);  // The SRDF and the allowed pairs name its links.
  if (args.motion == "robot") {
    s.timed = std::make_unique<RobotMotionModel>(sc.limits, s.robot, sc.workcell.robot_base,
                                                 HomeJoints(sc, *s.robot));
  }
  return s;
}

std::string RunFingerprint(const ScheduleArgs& args, const Schedule& schedule) {
  const auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const Scenario& sc = schedule.scenario;
  return Fingerprint(fmt::format("{}\nscheduler={} quantum={} motion={} robot={}",
                                 bytes(args.scenario), sc.scheduler, sc.quantum_s, args.motion,
                                 bytes(schedule.urdf)));
}

std::vector<double> ParseNumbers(const std::string& text, std::size_t n, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  ss.imbue(std::locale::classic());
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::istringstream in(item);
    in.imbue(std::locale::classic());
    double d = 0.0;
    in >> d;
    if (in.fail() || !(in >> std::ws).eof() || !std::isfinite(d)) {
      throw std::invalid_argument(fmt::format("{}: '{}' is not a finite number", what, item));
    }
    v.push_back(d);
  }
  if (v.size() != n) {
    throw std::invalid_argument(
        fmt::format("{}: expected {} comma-separated numbers, got '{}'", what, n, text));
  }
  return v;
}

// ---- output level ------------------------------------------------------------------------

namespace {

/// The level -q/-v chose, and whether each was given (anywhere on the command line).
Verbosity g_verbosity = Verbosity::kNormal;
bool g_quiet_given = false, g_verbose_given = false;

void SetVerbosity(bool quiet) {
  (quiet ? g_quiet_given : g_verbose_given) = true;
  if (g_quiet_given && g_verbose_given) {
    throw CLI::ValidationError("-q,--quiet", "-q and -v exclude each other");
  }
  g_verbosity = quiet ? Verbosity::kQuiet : Verbosity::kVerbose;
}

}  // namespace

void AddVerbosityFlags(CLI::App& app) {
  app.add_flag_callback(
      "-q,--quiet", [] { SetVerbosity(true); },
      "Only errors and the requested output: no progress, notes or warnings on stderr");
  app.add_flag_callback(
      "-v,--verbose", [] { SetVerbosity(false); },
      "More detail on stderr: per-item lines (e.g. every validated motion), timings, the files "
      "written");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) AddVerbosityFlags(*sub);
}

Verbosity OutputVerbosity() { return g_verbosity; }

void Note(const std::string& line) {
  if (!Quiet()) fmt::print(stderr, "robosched: {}\n", line);
}

void Warn(const std::string& line) {
  if (!Quiet()) fmt::print(stderr, "robosched: warning: {}\n", line);
}

void Detail(const std::string& line) {
  if (Verbose()) fmt::print(stderr, "robosched: {}\n", line);
}

sweep::Progress StartProgress(std::string label, std::string unit, std::uint64_t total) {
  sweep::ProgressSettings s = sweep::StderrProgress(std::move(label), std::move(unit));
  s.enabled = !Quiet();
  s.summary = Verbose();
  return sweep::Progress(std::move(s), total);
}

RunResult SimulateWithProgress(const std::string& label, const Scenario& scenario,
                               const SchedulingPolicy& policy, SimOptions options) {
  sweep::Progress progress = StartProgress(label, "processes", 0);
  std::size_t ended = 0;
  options.progress = [&](std::size_t done, std::size_t total) {
    ended = done;
    progress.SetTotal(total);
    progress.Update(done);
  };
  RunResult r = Simulate(scenario, policy, options);
  progress.Finish(ended);
  return r;
}

ValidationReport ValidateWithProgress(const std::string& label, const Scenario& scenario,
                                      const RunResult& run,
                                      std::shared_ptr<const planning::RobotModel> robot,
                                      ValidationOptions options) {
  sweep::Progress progress = StartProgress(label, "motions", run.motions.size());
  options.progress = [&](std::size_t done, std::size_t) { progress.Update(done); };
  // The time of the previous motion's line; it outlives the callback that updates it.
  double last = progress.Elapsed();
  if (Verbose()) {
    options.on_motion = [&](const MotionCheck& m) {
      const double now = progress.Elapsed();
      progress.Note(fmt::format(
          "robosched: motion {}/{} ({} of {}, {:.3f}-{:.3f} s): {} in {:.3f} "
          "s{}",
          m.index + 1, run.motions.size(), MotionKindName(m.kind),
          m.process.empty() ? "-" : m.process, m.start_s, m.end_s, MotionStatusName(m.status),
          now - last, m.reason.empty() ? "" : ": " + m.reason));
      last = now;
    };
  }
  ValidationReport report = ValidateSchedule(scenario, run, std::move(robot), options);
  progress.Finish(report.motions.size());
  return report;
}

void ReportRobotWarnings(const planning::RobotModel& robot) {
  std::size_t meshes = 0;
  for (const auto& w : robot.warnings()) {
    if (w.find("visual mesh") != std::string::npos) {
      ++meshes;
      Detail(std::string("warning: ").append(w));
    } else {
      Warn(w);
    }
  }
  if (meshes > 0) {
    std::string line =
        fmt::format("{}: {} visual mesh{} not found, ignored (visual geometry is not used",
                    robot.source(), meshes, meshes == 1 ? "" : "es");
    line += Verbose() ? ")" : "; -v lists them)";
    Warn(line);
  }
}

CLI::Option* AddInputFile(CLI::App& cmd, const std::string& name, std::string& path,
                          const std::string& help, bool required) {
  CLI::Option* o = cmd.add_option(name, path, help)->check(CLI::ExistingFile);
  if (required) o->required();
  return o;
}

CLI::Option* AddChoice(CLI::App& cmd, const std::string& name, std::string& value,
                       const std::string& help, const std::vector<std::string>& choices) {
  return cmd.add_option(name, value, help)->capture_default_str()->check(CLI::IsMember(choices));
}

CLI::Option* AddPositive(CLI::App& cmd, const std::string& name, double& value,
                         const std::string& help) {
  return cmd.add_option(name, value, help)->capture_default_str()->check(CLI::PositiveNumber);
}

CLI::Option* AddTimeScale(CLI::App& cmd, double& scale, const std::string& meaning) {
  std::string help = meaning;
  help.append(
      " (at 50 a 10 s trajectory plays in 0.2 s); execute and fake-robot must use the same");
  return AddPositive(cmd, "--time-scale", scale, help);
}

CLI::Option* AddPhysicsFlag(CLI::App& cmd, bool& physics, const std::string& effect) {
  std::string help = "Settle every released object with Bullet (docs/physics.md)";
  if (!effect.empty()) help += effect;
  return cmd.add_flag("--physics", physics, help);
}

}  // namespace robosched::cli
