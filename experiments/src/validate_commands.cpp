// validate: check and replan every motion of a schedule on the robot model.
#include <fmt/format.h>

#include <filesystem>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/robot_motion.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sim/validation.hpp"

namespace robosched::cli {

void RegisterValidateCommands(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate",
      "Run a schedule on the robot model: map every motion to joint space, check reachability, "
      "joint limits and collisions (continuously between samples), replan colliding transfers "
      "and context-switch moves with OMPL. Exit code 0 only when every motion is ok or "
      "replanned, 1 when one failed.");
  struct Args {
    ScheduleArgs schedule;
    std::string report, export_dir, planner = "RRTConnect";
    std::uint64_t seed = 1;
    int iterations = 20000;
    bool brief = false;
    bool physics = false;
  };
  auto a = std::make_shared<Args>();
  AddScheduleOptions(*cmd, a->schedule);
  cmd->add_option("--planner", a->planner,
                  "OMPL planner for replanning: RRTConnect (default), RRT, RRTstar, PRM, "
                  "KPIECE1, BiTRRT");
  cmd->add_option("--seed", a->seed, "Planner seed (default 1)");
  cmd->add_option("--max-iterations", a->iterations, "Planner iteration bound (default 20000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--report", a->report, "Write the validation report as JSON");
  cmd->add_option("--export", a->export_dir,
                  "Write the validated joint trajectories (CSV: t, then one column per joint; "
                  "seconds, radians) into this folder");
  cmd->add_flag("--physics", a->physics,
                "Settle every released object with Bullet; an unstable placement fails validation "
                "(docs/physics.md)");
  cmd->add_flag("--brief", a->brief, "Print only the summary and the motions that are not ok");
  cmd->callback([a] {
    Schedule schedule = LoadSchedule(a->schedule);
    const Scenario& sc = schedule.scenario;
    ValidationOptions vo;
    vo.planner = a->planner;
    vo.seed = a->seed;
    vo.max_iterations = a->iterations;
    vo.extra_obstacles = schedule.obstacles;
    const std::string& urdf = schedule.urdf;
    const auto& robot = schedule.robot;
    const auto& policy = schedule.policy;
    SimOptions so;
    so.record_motions = true;
    so.motion = schedule.timed.get();
    const BulletPlacementModel bullet;
    if (a->physics) so.placement = &bullet;
    const RunResult run =
        SimulateWithProgress(fmt::format("validate {}: simulation", sc.name), sc, *policy, so);
    if (run.outcome != RunOutcome::kCompleted) {
      for (const auto& line : run.report) fmt::print(stderr, "robosched: {}\n", line);
      throw CLI::RuntimeError(kExitStuck);
    }
    const ValidationReport report =
        ValidateWithProgress(fmt::format("validate {}", sc.name), sc, run, robot, vo);
    for (const auto& w : report.warnings) Warn(w);
    fmt::print("validate {} with {} on {} ({} motions)\n", sc.name, run.scheduler, urdf,
               report.motions.size());
    fmt::print("{:>5} {:<9} {:<16} {:>10} {:>10}  {}\n", "#", "kind", "process", "start_s", "end_s",
               "status");
    for (const auto& m : report.motions) {
      if (a->brief && m.status == MotionStatus::kOk) continue;
      fmt::print("{:>5} {:<9} {:<16} {:>10.3f} {:>10.3f}  {}{}\n", m.index, MotionKindName(m.kind),
                 m.process.empty() ? "-" : m.process, m.start_s, m.end_s,
                 MotionStatusName(m.status), m.reason.empty() ? "" : ": " + m.reason);
    }
    for (const auto& p : report.placements) {
      if (!p.stable) {
        fmt::print("unstable placement of {} by {} at {:.3f} s: {}\n", p.object, p.process,
                   p.time.seconds(), p.reason);
      }
    }
    for (const auto& [process, failure] : report.failed_processes)
      fmt::print("process {} failed: {}\n", process, failure);
    fmt::print("{} ok, {} replanned, {} failed; {} placements, {} unstable: {}\n", report.ok,
               report.replanned, report.failed, report.placements.size(), report.unstable,
               report.passed() ? "PASSED" : "FAILED");
    if (!a->report.empty()) {
      learning::WriteTextFile(a->report, ValidationReportJson(report));
      Detail(fmt::format("wrote report {}", a->report));
    }
    if (!a->export_dir.empty()) {
      std::filesystem::create_directories(a->export_dir);
      learning::WriteTextFile(a->export_dir + "/trajectory.csv", JointTrajectoryCsv(report));
      Detail(fmt::format("wrote {}/trajectory.csv", a->export_dir));
    }
    if (!report.passed()) throw CLI::RuntimeError(kExitValidationFailed);
  });
}

}  // namespace robosched::cli
