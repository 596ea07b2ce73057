// validate: check and replan every motion of a schedule on the robot model.
#include <fmt/format.h>

#include <filesystem>
#include <sstream>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/robot_motion.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sim/validation.hpp"

namespace robosched::cli {
namespace {

std::string DefaultRobot() { return ExperimentsDir() + "/robots/kuka_lwr4/kuka_lwr4.urdf"; }

}  // namespace

void RegisterValidateCommands(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validate",
      "Run a schedule on the robot model: map every motion to joint space, check reachability, "
      "joint limits and collisions (continuously between samples), replan colliding transfers "
      "and context-switch moves with OMPL. Exit code 0 only when every motion is ok or "
      "replanned, 1 when one failed.");
  struct Args {
    std::string scenario, scheduler, report, export_dir, robot, planner = "RRTConnect";
    double quantum = 0.0;
    std::uint64_t seed = 1;
    int iterations = 20000;
    std::vector<std::string> obstacles;
    bool quiet = false;
    std::string motion = "robot";
    bool physics = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("scenario", a->scenario, "Scenario file (YAML; see docs/scenario-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--scheduler", a->scheduler,
                  "Policy: ps, ps-np, sjf, srtf, rr, fcfs (default: the scenario's)")
      ->check(CLI::IsMember(
          std::vector<std::string>(std::begin(kPolicyNames), std::end(kPolicyNames))));
  cmd->add_option("--quantum", a->quantum, "Round-robin time slice, seconds (> 0)");
  cmd->add_option("--add-obstacle", a->obstacles,
                  "Extra obstacle box x,y,z,sx,sy,sz: centre and full extents in metres, world "
                  "frame, axis-aligned (repeatable)");
  cmd->add_option("--robot", a->robot,
                  "Robot URDF (default: the scenario's robot.urdf, else the project's KUKA LWR 4)")
      ->check(CLI::ExistingFile);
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
  cmd->add_option("--motion", a->motion,
                  "Timing of the schedule: robot (TCP limits and the joints' velocity limits, "
                  "default) or line (TCP limits only, as `run`)")
      ->check(CLI::IsMember({"robot", "line"}));
  cmd->add_flag("--physics", a->physics,
                "Settle every released object with Bullet; an unstable placement fails validation "
                "(docs/physics.md)");
  cmd->add_flag("--quiet", a->quiet, "Print only the summary and the motions that are not ok");
  cmd->callback([a] {
    Scenario sc = LoadScenario(a->scenario);
    if (!a->scheduler.empty()) sc.scheduler = a->scheduler;
    if (a->quantum < 0.0)
      throw CLI::ValidationError("--quantum", "the time slice must be > 0 seconds");
    if (a->quantum != 0.0) sc.quantum_s = a->quantum;
    ValidationOptions vo;
    vo.planner = a->planner;
    vo.seed = a->seed;
    vo.max_iterations = a->iterations;
    for (std::size_t i = 0; i < a->obstacles.size(); ++i)
      vo.extra_obstacles.push_back(ParseObstacle(a->obstacles[i], i));
    const std::string urdf =
        !a->robot.empty()
            ? a->robot
            : (!sc.workcell.robot_urdf.empty() ? sc.workcell.robot_urdf : DefaultRobot());
    auto robot = std::make_shared<const planning::RobotModel>(planning::RobotModel::LoadUrdf(urdf));
    for (const auto& w : robot->warnings()) fmt::print(stderr, "robosched: warning: {}\n", w);

    const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
    SimOptions so;
    so.record_motions = true;
    std::unique_ptr<RobotMotionModel> timed;
    if (a->motion == "robot") {
      timed = std::make_unique<RobotMotionModel>(sc.limits, robot, sc.workcell.robot_base,
                                                 HomeJoints(sc, *robot));
      so.motion = timed.get();
    }
    const BulletPlacementModel bullet;
    if (a->physics) so.placement = &bullet;
    const RunResult run = Simulate(sc, *policy, so);
    if (run.outcome != RunOutcome::kCompleted) {
      for (const auto& line : run.report) fmt::print(stderr, "robosched: {}\n", line);
      throw CLI::RuntimeError(3);
    }
    const ValidationReport report = ValidateSchedule(sc, run, robot, vo);
    fmt::print("validate {} with {} on {} ({} motions)\n", sc.name, run.scheduler, urdf,
               report.motions.size());
    fmt::print("{:>5} {:<9} {:<16} {:>10} {:>10}  {}\n", "#", "kind", "process", "start_s", "end_s",
               "status");
    for (const auto& m : report.motions) {
      if (a->quiet && m.status == MotionStatus::kOk) continue;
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
    if (!a->report.empty()) learning::WriteTextFile(a->report, ValidationReportJson(report));
    if (!a->export_dir.empty()) {
      std::filesystem::create_directories(a->export_dir);
      learning::WriteTextFile(a->export_dir + "/trajectory.csv", JointTrajectoryCsv(report));
    }
    if (!report.passed()) throw CLI::RuntimeError(1);
  });
}

}  // namespace robosched::cli
