// run and table: the simulator and the paper's experiment on the command line.
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "paper_table.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/json_text.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/sim/simulator.hpp"
#include "sweep.hpp"

namespace robosched::cli {
namespace {

std::string Json(const std::string& s) { return JsonString(s); }

const char* OutcomeName(RunOutcome o) {
  switch (o) {
    case RunOutcome::kCompleted:
      return "completed";
    case RunOutcome::kStuck:
      return "stuck";
    case RunOutcome::kTimeLimit:
      return "time_limit";
  }
  return "?";
}

std::string PrintRun(const RunResult& r, const std::string& format) {
  std::string out;
  if (format == "csv") {
    out =
        "process,behavior,ready_s,first_active_s,terminated_s,flow_s,wait_s,ready_total_s,active_s,"
        "preemptions\n";
    for (const auto& p : r.processes) {
      out += fmt::format(
          "{},{},{},{},{},{},{},{},{},{}\n", p.process, p.behavior, FormatSeconds(p.ready),
          FormatSeconds(p.first_active), p.finished ? FormatSeconds(p.terminated) : "",
          p.finished ? FormatSeconds(p.flow()) : "", FormatSeconds(p.wait()),
          FormatSeconds(p.ready_total), FormatSeconds(p.active_total), p.preemptions);
    }
    return out;
  }
  if (format == "json") {
    out = fmt::format(
        "{{\"scheduler\": {}, \"outcome\": \"{}\", \"total_s\": {}, \"context_switches\": {}, ",
        Json(r.scheduler), OutcomeName(r.outcome), FormatSeconds(r.total), r.context_switches());
    out += fmt::format(
        "\"mean_flow_s\": {:.9f}, \"mean_wait_s\": {:.9f}, \"task_motion_s\": {}, "
        "\"switch_motion_s\": {}, ",
        r.mean_flow_s(), r.mean_wait_s(), FormatSeconds(r.task_motion),
        FormatSeconds(r.switch_motion));
    out += "\"processes\": [";
    for (std::size_t i = 0; i < r.processes.size(); ++i) {
      const auto& p = r.processes[i];
      out += fmt::format(
          "{}{{\"process\": {}, \"behavior\": {}, \"ready_s\": {}, \"first_active_s\": {}, "
          "\"terminated_s\": {}, "
          "\"flow_s\": {}, \"wait_s\": {}, \"ready_total_s\": {}, \"active_s\": {}, "
          "\"preemptions\": {}, "
          "\"finished\": {}, \"failed\": {}, \"retries\": {}, \"failure\": {}}}",
          i ? ", " : "", Json(p.process), Json(p.behavior), FormatSeconds(p.ready),
          FormatSeconds(p.first_active), FormatSeconds(p.terminated), FormatSeconds(p.flow()),
          FormatSeconds(p.wait()), FormatSeconds(p.ready_total), FormatSeconds(p.active_total),
          p.preemptions, p.finished ? "true" : "false", p.failed ? "true" : "false", p.retries,
          Json(p.failure));
    }
    out += "], \"report\": [";
    for (std::size_t i = 0; i < r.report.size(); ++i) out += (i ? ", " : "") + Json(r.report[i]);
    out += "]}\n";
    return out;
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

}  // namespace

void RegisterCoreCommands(CLI::App& app) {
  // ---- run ----------------------------------------------------------------------------------
  auto* run = app.add_subcommand(
      "run", "Simulate one scenario and print per-process metrics and run totals.");
  struct RunArgs {
    std::string scenario, scheduler, trace, gantt, format = "text";
    double quantum = 0.0;
    std::string from_sweep;  // run --from-sweep SWEEP.yaml --point N (docs/sweeps.md)
    std::uint64_t point = 0;
    bool physics = false;
  };
  auto ra = std::make_shared<RunArgs>();
  run->add_option("scenario", ra->scenario, "Scenario file (YAML; see docs/scenario-format.md)")
      ->check(CLI::ExistingFile);
  run->add_option("--from-sweep", ra->from_sweep,
                  "Instead of a scenario: point --point of this sweep file (docs/sweeps.md)")
      ->check(CLI::ExistingFile);
  run->add_option("--point", ra->point, "With --from-sweep: the point index");
  run->add_option("--scheduler", ra->scheduler,
                  "Policy: ps, ps-np, sjf, srtf, rr, fcfs (default: the scenario's)")
      ->check(CLI::IsMember(
          std::vector<std::string>(std::begin(kPolicyNames), std::end(kPolicyNames))));
  run->add_option("--quantum", ra->quantum, "Round-robin time slice, seconds (> 0)");
  run->add_option("--trace", ra->trace,
                  "Write the event trace as CSV (time_s,process,behavior,event,detail)");
  run->add_option("--gantt", ra->gantt,
                  "Draw a Gantt chart PNG of the schedule (needs python3-matplotlib)");
  run->add_flag("--physics", ra->physics,
                "Settle every released object with Bullet (docs/physics.md): the world takes the "
                "settled pose, deploy slots are chosen where objects rest stably, unstable "
                "placements are reported");
  run->add_option("--format", ra->format,
                  "Output: text, csv (one row per process), json, or row (with --from-sweep: the "
                  "point's sweep results row)")
      ->check(CLI::IsMember({"text", "csv", "json", "row"}));
  run->callback([ra] {
    std::optional<sweep::LoadedPoint> point;
    if (ra->from_sweep.empty() == ra->scenario.empty())
      throw CLI::ValidationError("scenario", "give a scenario file or --from-sweep (not both)");
    if (!ra->from_sweep.empty()) {
      if (!ra->scheduler.empty() || ra->quantum != 0.0)
        throw CLI::ValidationError("--from-sweep", "the sweep point fixes scheduler and quantum");
      point = sweep::LoadPoint(ra->from_sweep, ra->point);
    } else if (ra->format == "row") {
      throw CLI::ValidationError("--format", "row needs --from-sweep");
    }
    Scenario sc = point ? point->episode.scenario : LoadScenario(ra->scenario);
    if (!ra->scheduler.empty()) sc.scheduler = ra->scheduler;
    if (ra->quantum != 0.0) sc.quantum_s = ra->quantum;
    if (ra->quantum < 0.0)
      throw CLI::ValidationError("--quantum", "the time slice must be > 0 seconds");
    const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
    SimOptions opt;
    opt.record_trace = !ra->trace.empty() || !ra->gantt.empty();
    if (point) opt.motion = point->episode.motion.get();
    const BulletPlacementModel bullet;
    if (ra->physics) opt.placement = &bullet;
    const RunResult r = Simulate(sc, *policy, opt);
    if (point && ra->format == "row") {
      fmt::print("{}{}", sweep::CsvHeader(), sweep::Sweep::Row(point->params, r));
    } else {
      fmt::print("{}", PrintRun(r, ra->format));
    }
    if (ra->physics) {
      fmt::print(stderr, "robosched: {} placements, {} unstable\n", r.placements.size(),
                 r.unstable_placements());
      for (const auto& p : r.placements) {
        if (!p.stable) {
          fmt::print(stderr, "robosched: unstable placement of {} by {} at {:.3f} s: {}\n",
                     p.object, p.process, p.time.seconds(), p.reason);
        }
      }
    }
    std::string trace_path = ra->trace;
    if (!ra->trace.empty()) learning::WriteTextFile(ra->trace, TraceToCsv(r.trace));
    if (!ra->gantt.empty()) {
      if (trace_path.empty()) {
        trace_path = ra->gantt + ".trace.csv";
        learning::WriteTextFile(trace_path, TraceToCsv(r.trace));
      }
      try {
        RunPlotScript("gantt.py",
                      {trace_path, ra->gantt, fmt::format("{} on {}", r.scheduler, sc.name)},
                      ra->gantt);
      } catch (const std::runtime_error& e) {
        fmt::print(stderr, "robosched: warning: {}\n", e.what());
      }
      if (ra->trace.empty()) std::filesystem::remove(trace_path);
    }
    if (r.outcome != RunOutcome::kCompleted) {
      for (const auto& line : r.report) fmt::print(stderr, "robosched: {}\n", line);
      throw CLI::RuntimeError(3);
    }
  });

  // ---- table --------------------------------------------------------------------------------
  auto* table = app.add_subcommand("table",
                                   "Run the paper's Section 4 experiment (Settings 1 and 2; PS, "
                                   "SJF, RR(20..160)) beside its numbers.");
  struct TableArgs {
    std::string format = "text", dir;
    bool physics = false;
  };
  auto ta = std::make_shared<TableArgs>();
  table->add_flag("--physics", ta->physics,
                  "Settle every released object with Bullet (docs/physics.md)");
  table->add_option("--format", ta->format, "Output: text or csv")
      ->check(CLI::IsMember({"text", "csv"}));
  table
      ->add_option("--scenarios", ta->dir,
                   "Folder with paper_setting1.yaml and paper_setting2.yaml")
      ->check(CLI::ExistingDirectory);
  table->callback([ta] {
    const std::string dir = ta->dir.empty() ? ExperimentsDir() + "/scenarios" : ta->dir;
    const Scenario s1 = LoadScenario(dir + "/paper_setting1.yaml");
    const Scenario s2 = LoadScenario(dir + "/paper_setting2.yaml");
    const BulletPlacementModel bullet;
    SimOptions opt;
    if (ta->physics) opt.placement = &bullet;
    const auto rows = experiments::RunPaperTable(s1, s2, opt);
    fmt::print("{}",
               ta->format == "csv" ? experiments::TableCsv(rows) : experiments::TableText(rows));
  });
}

}  // namespace robosched::cli
