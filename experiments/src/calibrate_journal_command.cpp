// calibrate-journal: fit the robot's timing from executor journals (docs/calibration.md, "From
// executor journals"). Reads each journal's header for the run's options, re-simulates the run
// on the journal, fits the speeds and gripper times and writes the calibrated scenario and a
// JSON report.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "robosched/calibrate/journal_fit.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/robot_motion.hpp"

namespace robosched::cli {
namespace {

struct CalibrateJournalArgs {
  static constexpr const char* kHelp =
      "Fit the robot's timing from journals of `robosched execute --journal` runs of SCENARIO: "
      "each run is re-simulated on its journal (its scheduler, quantum and motion model from "
      "the journal's header), then the speeds and gripper times are fitted per motion kind and "
      "pooled by nonlinear least squares on the commands' durations (done - sent). Writes the "
      "scenario with the pooled fit (-o) and a JSON report (--report). Exit code 2 for a bad "
      "or foreign journal.";
  ScheduleArgs schedule;  // scenario and --robot only
  std::vector<std::string> journals, fit;
  std::string out, report;
};

/// The value of `key=` in a journal description ("... scheduler=rr quantum=20 s motion=line
/// driver=..."), up to the next space.
std::string DescriptionValue(const std::string& description, const std::string& key,
                             const std::string& journal) {
  const std::string tag = " " + key + "=";
  const auto at = description.rfind(tag);
  if (at == std::string::npos) {
    throw JournalError(
        fmt::format("{}:1: the header's description has no '{}=' (got '{}'); "
                    "not a journal of `robosched execute`",
                    journal, key, description));
  }
  const auto from = at + tag.size();
  return description.substr(from, description.find(' ', from) - from);
}

/// The schedule of the run `journal` records, checked against its fingerprint.
Schedule RunOf(const CalibrateJournalArgs& a, const std::string& journal) {
  const JournalContents j = ReadJournal(journal);
  ScheduleArgs s = a.schedule;
  s.policy.scheduler = DescriptionValue(j.header.description, "scheduler", journal);
  const std::string quantum = DescriptionValue(j.header.description, "quantum", journal);
  try {
    s.policy.quantum = std::stod(quantum);
  } catch (const std::exception&) {
    throw JournalError(
        fmt::format("{}:1: quantum '{}' in the header is not a number", journal, quantum));
  }
  s.motion = DescriptionValue(j.header.description, "motion", journal);
  if (s.motion != "robot" && s.motion != "line")
    throw JournalError(
        fmt::format("{}:1: motion '{}' in the header: expected robot or line", journal, s.motion));
  Schedule schedule = LoadSchedule(s);
  const std::string run = RunFingerprint(s, schedule);
  if (run != j.header.run) {
    throw JournalError(fmt::format(
        "{}:1: the journal belongs to another run ({}, fingerprint {}); {} with scheduler={} "
        "quantum={} motion={} is run {} (another scenario file, robot or option?)",
        journal, j.header.description, j.header.run, a.schedule.scenario,
        schedule.scenario.scheduler, schedule.scenario.quantum_s, s.motion, run));
  }
  return schedule;
}

std::string Number(double v) { return fmt::format("{:.6g}", v); }

Json ParameterJson(const calibrate::FittedParameter& p) {
  Json j;
  j["name"] = p.name;
  j["kind"] = p.kind;
  j["start"] = p.start;
  j["value"] = p.value;
  j["sigma"] = p.identified ? Json(p.sigma) : Json("n/a");
  j["identified"] = p.identified;
  j["lower"] = p.lower;
  j["upper"] = p.upper;
  j["pieces"] = p.pieces;
  return j;
}

Json ReportJson(const calibrate::JournalFitResult& r, const CalibrateJournalArgs& a) {
  Json doc;
  doc["scenario"] = a.schedule.scenario;
  doc["journals"] = a.journals;
  doc["commands"] = {{"used", r.used},     {"stopped", r.stopped},       {"faulted", r.faulted},
                     {"resent", r.resent}, {"unfinished", r.unfinished}, {"outliers", r.outliers}};
  doc["rms_pooled_s"] = r.rms_pooled_s;
  doc["rms_per_kind_s"] = r.rms_per_kind_s;
  Json pooled = Json::array(), per_kind = Json::array(), kinds = Json::array(),
       cmds = Json::array();
  for (const auto& p : r.pooled) pooled.push_back(ParameterJson(p));
  for (const auto& p : r.per_kind) per_kind.push_back(ParameterJson(p));
  for (const auto& k : r.kinds) {
    kinds.push_back({{"kind", k.kind},
                     {"commands", k.commands},
                     {"rms_s", k.rms_s},
                     {"max_abs_s", k.max_abs_s}});
  }
  for (const auto& c : r.commands) {
    cmds.push_back({{"journal", c.journal},
                    {"line", c.line},
                    {"command", c.command},
                    {"label", c.label},
                    {"kinds", c.kinds},
                    {"measured_s", c.measured_s},
                    {"predicted_s", c.predicted_s},
                    {"residual_s", c.residual_s},
                    {"outlier", c.outlier}});
  }
  doc["pooled"] = std::move(pooled);
  doc["per_kind"] = std::move(per_kind);
  doc["residual_per_kind"] = std::move(kinds);
  doc["residual_per_command"] = std::move(cmds);
  return doc;
}

/// The input scenario with the pooled fit's robot keys (a full copy; comments are not kept).
std::string CalibratedYaml(const CalibrateJournalArgs& a, const calibrate::JournalFitResult& r) {
  YAML::Node root = YAML::LoadFile(a.schedule.scenario);
  std::string header = fmt::format(
      "# Calibrated by `robosched calibrate-journal {}{}` --fit {}\n"
      "# from {} commands ({} stopped, {} faulted, {} resent, {} unfinished, {} outliers left "
      "out); RMS residual {} s (pooled), {} s (per kind).\n",
      a.schedule.scenario,
      [&] {
        std::string s;
        for (const auto& j : a.journals) s += " --journal " + j;
        return s;
      }(),
      fmt::join(a.fit, ","), r.used, r.stopped, r.faulted, r.resent, r.unfinished, r.outliers,
      Number(r.rms_pooled_s), Number(r.rms_per_kind_s));
  for (const auto& p : r.pooled) {
    header +=
        p.identified
            ? fmt::format("# {} = {} +- {} (1 sigma)\n", p.name, Number(p.value), Number(p.sigma))
            : fmt::format("# {}: not identified by the journals, unchanged\n", p.name);
    if (!p.identified || p.name.rfind("robot.", 0) != 0) continue;
    root["robot"][p.name.substr(6)] = Number(p.value);
  }
  YAML::Emitter out;
  out << root;
  return header + out.c_str() + "\n";
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(fmt::format("cannot write {}", path));
}

void RunCalibrateJournal(const CalibrateJournalArgs& a) {
  std::vector<calibrate::JournalCommand> commands;
  RobotLimits limits;
  for (const auto& journal : a.journals) {
    const Schedule s = RunOf(a, journal);
    limits = s.scenario.limits;
    Note(fmt::format("{}: replaying the run ({} {} s, motion {})", journal, s.scenario.scheduler,
                     s.scenario.quantum_s, s.timed ? "robot" : "line"));
    auto c = calibrate::ReplayJournal(s.scenario, *s.policy, s.timed.get(), journal);
    Detail(fmt::format("{}: {} commands", journal, c.size()));
    for (auto& x : c) commands.push_back(std::move(x));
  }
  calibrate::JournalFitOptions fo;
  fo.fit = a.fit;
  const calibrate::JournalFitResult r = calibrate::FitJournalTiming(commands, limits, fo);
  Note(fmt::format(
      "{} commands used; left out: {} stopped, {} faulted, {} resent, {} unfinished, {} outliers",
      r.used, r.stopped, r.faulted, r.resent, r.unfinished, r.outliers));
  for (const auto& p : r.pooled) {
    Note(p.identified ? fmt::format("{} = {} +- {}", p.name, Number(p.value), Number(p.sigma))
                      : fmt::format("{}: not identified", p.name));
  }
  for (const auto& p : r.per_kind) {
    Detail(p.identified ? fmt::format("{} = {} +- {}", p.name, Number(p.value), Number(p.sigma))
                        : fmt::format("{}: not identified", p.name));
  }
  WriteFile(a.out, CalibratedYaml(a, r));
  Detail(fmt::format("wrote {}", a.out));
  if (!a.report.empty()) {
    JsonLayout layout;
    layout.break_top_level = true;
    layout.broken_arrays = {"pooled", "per_kind", "residual_per_kind", "residual_per_command"};
    WriteFile(a.report, WriteJson(ReportJson(r, a), layout));
    Detail(fmt::format("wrote {}", a.report));
  }
}

}  // namespace

void RegisterCalibrateJournalCommand(CLI::App& app) {
  auto [cmd, a] = AddCommand<CalibrateJournalArgs>(app, "calibrate-journal", RunCalibrateJournal);
  AddInputFile(*cmd, "scenario", a->schedule.scenario, "The scenario the journaled runs ran");
  AddRobotOptions(*cmd, a->schedule);
  cmd->add_option("--journal", a->journals,
                  "A journal of `robosched execute --journal` of SCENARIO (repeatable)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--fit", a->fit,
                  "Parameters, comma-separated: robot.linear_speed_m_per_s, "
                  "robot.angular_speed_rad_per_s, robot.grasp_s, robot.release_s, latency_s")
      ->required()
      ->delimiter(',');
  cmd->add_option("-o,--output", a->out, "The calibrated scenario (YAML)")->required();
  cmd->add_option("--report", a->report,
                  "JSON report: fitted values and uncertainties, residuals per kind and command");
}

}  // namespace robosched::cli
