// run and table: the simulator and the paper's experiment on the command line.
#include <fmt/format.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "paper_table.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/common/allocator_tuning.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::cli {
namespace {

/// CPU seconds of this process so far (user + system, all threads): what -v reports per phase.
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

void RegisterCoreCommands(CLI::App& app) {
  // ---- run ----------------------------------------------------------------------------------
  auto* run = app.add_subcommand(
      "run", "Simulate one scenario and print per-process metrics and run totals.");
  struct RunArgs {
    std::string scenario, trace, gantt, format = "text";
    PolicyArgs policy;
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
  AddPolicyOptions(*run, ra->policy);
  run->add_option("--trace", ra->trace,
                  "Write the event trace as CSV (time_s,process,behavior,event,detail)");
  run->add_option("--gantt", ra->gantt,
                  "Draw a Gantt chart PNG of the schedule (needs python3-matplotlib)");
  AddPhysicsFlag(*run, ra->physics,
                 ": the world takes the settled pose, deploy slots are chosen where objects rest "
                 "stably, unstable placements are reported");
  AddChoice(*run, "--format", ra->format,
            "Output: text, csv (one row per process), json, or row (with --from-sweep: the "
            "point's sweep results row)",
            {"text", "csv", "json", "row"});
  run->callback([ra] {
    std::optional<sweep::LoadedPoint> point;
    if (ra->from_sweep.empty() == ra->scenario.empty())
      throw CLI::ValidationError("scenario", "give a scenario file or --from-sweep (not both)");
    if (!ra->from_sweep.empty()) {
      if (ra->policy.given())
        throw CLI::ValidationError("--from-sweep", "the sweep point fixes scheduler and quantum");
      point = sweep::LoadPoint(ra->from_sweep, ra->point);
    } else if (ra->format == "row") {
      throw CLI::ValidationError("--format", "row needs --from-sweep");
    }
    const double cpu_start = CpuSeconds();
    Scenario sc = point ? point->episode.scenario : LoadScenario(ra->scenario);
    const double cpu_loaded = CpuSeconds();
    ApplyPolicyOptions(ra->policy, sc);
    const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
    SimOptions opt;
    opt.record_trace = !ra->trace.empty() || !ra->gantt.empty();
    if (point) opt.motion = point->episode.motion.get();
    const BulletPlacementModel bullet;
    if (ra->physics) opt.placement = &bullet;
    const double cpu_simulating = CpuSeconds();
    const RunResult r = SimulateWithProgress(fmt::format("run {}", sc.name), sc, *policy, opt);
    const double cpu_simulated = CpuSeconds();
    if (point && ra->format == "row") {
      fmt::print("{}{}", point->sweep->csv_header(), sweep::Sweep::Row(point->params, r));
    } else {
      fmt::print("{}", PrintRun(r, ra->format));
    }
    std::fflush(stdout);
    // benchmarks/python/compare_rr.py reads this line (the simulation alone, like its peer's).
    Detail(fmt::format(
        "cpu: load {:.4f} s, simulate {:.4f} s ({} events), output {:.4f} s; {}",
        cpu_loaded - cpu_start, cpu_simulated - cpu_simulating, r.events,
        CpuSeconds() - cpu_simulated,
        AllocatorTuned() ? "allocator tuned for a large input" : "default allocator settings"));
    if (ra->physics) {
      Note(fmt::format("{} placements, {} unstable", r.placements.size(), r.unstable_placements()));
      for (const auto& p : r.placements) {
        if (!p.stable) {
          Note(fmt::format("unstable placement of {} by {} at {:.3f} s: {}", p.object, p.process,
                           p.time.seconds(), p.reason));
        }
      }
    }
    std::string trace_path = ra->trace;
    if (!ra->trace.empty()) {
      learning::WriteTextFile(ra->trace, TraceToCsv(r.trace));
      Detail(fmt::format("wrote trace {}", ra->trace));
    }
    if (!ra->gantt.empty()) {
      if (trace_path.empty()) {
        trace_path = ra->gantt + ".trace.csv";
        learning::WriteTextFile(trace_path, TraceToCsv(r.trace));
      }
      try {
        RunPlotScript("gantt.py",
                      {trace_path, ra->gantt, fmt::format("{} on {}", r.scheduler, sc.name)},
                      ra->gantt);
        Detail(fmt::format("wrote Gantt chart {}", ra->gantt));
      } catch (const std::runtime_error& e) {
        Warn(e.what());
      }
      if (ra->trace.empty()) std::filesystem::remove(trace_path);
    }
    if (r.outcome != RunOutcome::kCompleted) {
      for (const auto& line : r.report) fmt::print(stderr, "robosched: {}\n", line);
      throw CLI::RuntimeError(kExitStuck);
    }
  });

  // ---- table --------------------------------------------------------------------------------
  auto* table = app.add_subcommand("table",
                                   "Run the paper's Section 4 experiment (Settings 1 and 2; PS, "
                                   "SJF, RR(20..160)) beside its numbers.");
  struct TableArgs {
    std::string format = "text", dir;
    bool physics = false, uncalibrated = false;
  };
  auto ta = std::make_shared<TableArgs>();
  AddPhysicsFlag(*table, ta->physics, "");
  table->add_flag("--uncalibrated", ta->uncalibrated,
                  "Run the paper scenarios as written (experiments/scenarios) instead of the "
                  "calibrated ones (experiments/scenarios/calibrated, docs/calibration.md)");
  AddChoice(*table, "--format", ta->format, "Output: text or csv", {"text", "csv"});
  table
      ->add_option("--scenarios", ta->dir,
                   "Folder with paper_setting1.yaml and paper_setting2.yaml (default: the "
                   "calibrated ones)")
      ->check(CLI::ExistingDirectory)
      ->excludes("--uncalibrated");
  table->callback([ta] {
    const std::string dir = !ta->dir.empty()   ? ta->dir
                            : ta->uncalibrated ? ExperimentsDir() + "/scenarios"
                                               : ExperimentsDir() + "/scenarios/calibrated";
    const Scenario s1 = LoadScenario(dir + "/paper_setting1.yaml");
    const Scenario s2 = LoadScenario(dir + "/paper_setting2.yaml");
    const BulletPlacementModel bullet;
    SimOptions opt;
    if (ta->physics) opt.placement = &bullet;
    sweep::Progress progress = StartProgress("table", "runs", 0);
    const auto rows =
        experiments::RunPaperTable(s1, s2, opt, [&progress](std::size_t done, std::size_t total) {
          progress.SetTotal(total);
          progress.Update(done);
        });
    progress.Finish(rows.size());
    fmt::print("{}",
               ta->format == "csv" ? experiments::TableCsv(rows) : experiments::TableText(rows));
  });
}

}  // namespace robosched::cli
