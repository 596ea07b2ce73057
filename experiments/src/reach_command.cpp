// reach: can the robot reach every pose a scenario's schedule needs, collision-free and with
// what margin to its joint limits? With --suggest-base, where should its base stand?
// (docs/robot-model.md, "Your own robot").
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/planning/collision_scene.hpp"
#include "robosched/planning/shape_distance.hpp"
#include "robosched/sim/layout_warnings.hpp"
#include "robosched/sim/validation.hpp"
#include "robosched/sim/workcell_robot.hpp"

namespace robosched::cli {
namespace {

using planning::RobotModel;

/// A TCP pose the schedule needs, world frame.
struct NeededPose {
  std::string label;  ///< "home", "grasp cube_red_1", "drop cube_red_1", "slot deploy[2]", ...
  Pose pose;
};

/// The verdict on one pose at one base placement.
struct Verdict {
  bool reachable = false;
  double margin_rad = std::numeric_limits<double>::infinity();  ///< Smallest distance to a limit.
  double manipulability = 0.0;  ///< sqrt(det(J J^T)) of the TCP Jacobian.
  std::string reason;           ///< Why not, empty when reachable.
};

/// The validator's tolerances: 0.1 mm and 1 mrad.
planning::IkOptions IkSettings() {
  planning::IkOptions o;
  o.position_tolerance_m = 1e-4;
  o.orientation_tolerance_rad = 1e-3;
  return o;
}

/// Grasps, releases and deposits of the simulated schedule, every deploy slot and home.
std::vector<NeededPose> NeededPoses(const Scenario& sc, const SchedulingPolicy& policy) {
  std::vector<NeededPose> out = {{"home", sc.home}};
  auto add = [&](const std::string& label, const Pose& p) {
    for (const auto& n : out) {
      if (n.label == label && TranslationDistance(n.pose, p) < 1e-3 &&
          RotationDistance(n.pose, p) < 1e-3) {
        return;
      }
    }
    out.push_back({label, p});
  };
  SimOptions so;
  so.record_motions = true;
  const RunResult run = Simulate(sc, policy, so);
  const Pose* grasp_offset = nullptr;
  for (const MotionRecord& m : run.motions) {
    for (const auto& t : m.tools) {
      if (t.object.empty()) continue;
      const Pose& p = m.poses[std::min(t.after_pose, m.poses.size() - 1)];
      if (t.close) {
        if (grasp_offset == nullptr) grasp_offset = &t.offset;
        add((m.kind == MotionKind::kRegrasp ? "regrasp " : "grasp ") + t.object, p);
      } else {
        add((m.kind == MotionKind::kDeploy ? "deposit " : "drop ") + t.object, p);
      }
    }
  }
  // An object deposited in a slot sits at the slot pose, turned with its area: the TCP holds it
  // as at the first grasp (without one, pointing as at home, turned with the area).
  for (const DeployArea& a : sc.deploy_areas) {
    for (int i = 0; i < a.slots; ++i) {
      Pose p = a.SlotPose(i);
      if (grasp_offset != nullptr) {
        p = p * grasp_offset->Inverse();
      } else {
        p.orientation = a.pose.orientation * sc.home.orientation;
      }
      std::string label = "slot ";
      label.append(a.id).append("[").append(std::to_string(i)).append("]");
      add(label, p);
    }
  }
  return out;
}

/// The revolute joints between the root and the TCP (not fingers beside the chain): the joints
/// whose margin to their limits (rad) decides whether a pose is comfortably reachable.
std::vector<int> ArmJoints(const RobotModel& r) {
  std::vector<int> out;
  for (int l = r.tool_link(); l > 0;) {
    const int pj = r.links()[static_cast<std::size_t>(l)].parent_joint;
    if (pj < 0) break;
    if (r.joints()[static_cast<std::size_t>(pj)].type == planning::JointType::kRevolute)
      out.push_back(pj);
    l = r.joints()[static_cast<std::size_t>(pj)].parent_link;
  }
  return out;
}

/// The robot in the scenario's fixed workcell (table, obstacles, allowed pairs) at one base.
class ReachChecker {
 public:
  ReachChecker(const Schedule& s, const planning::AllowedCollisionMatrix& allowed, const Pose& base)
      : robot_(s.robot), base_(base.ToIsometry()), scene_(s.robot, base_) {
    const Workcell& w = s.scenario.workcell;
    if (w.table) {
      scene_.AddTable(w.table->id, w.table->pose.position.z() + w.table->size_m.z() / 2.0,
                      w.table->size_m, w.table->pose.position.head<2>());
    }
    for (const auto* list : {&w.obstacles, &s.obstacles}) {
      for (const auto& b : *list)
        scene_.AddObstacle(b.id, planning::BoxShape(b.size_m, b.pose.ToIsometry()));
    }
    scene_.AllowCollisions(allowed);
  }

  /// IK from `seed`, then mid-range, then `extra_seeds` seeded random starts, until a
  /// collision-free solution within the limits is found.
  Verdict Check(const Pose& world, const Eigen::VectorXd& seed, int extra_seeds) const {
    const RobotModel& r = *robot_;
    const Eigen::Isometry3d target = base_.inverse() * world.ToIsometry();
    std::vector<Eigen::VectorXd> seeds = {seed, (r.lower_limits() + r.upper_limits()) / 2.0};
    std::mt19937_64 rng(0x7eac4ULL);
    for (int k = 0; k < extra_seeds; ++k) {
      Eigen::VectorXd q(r.dof());
      for (int i = 0; i < r.dof(); ++i) {
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        const double lo = std::max(r.lower_limits()[i], -std::numbers::pi);
        const double hi = std::min(r.upper_limits()[i], std::numbers::pi);
        q[i] = lo + (hi - lo) * u;
      }
      seeds.push_back(q);
    }
    Verdict v;
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      planning::IkOptions o = IkSettings();
      if (k > 0) o.restarts = 0;  // The first start already tried the solver's own restarts.
      const planning::IkResult ik = planning::SolveIk(r, target, seeds[k], o);
      if (!ik.ok) {
        if (v.reason.empty()) v.reason = ik.message;
        continue;
      }
      const planning::CollisionReport c = scene_.CheckState(ik.q);
      if (c.collision) {
        v.reason = fmt::format(
            "every configuration found collides; '{}' with '{}' (depth {:.4f} m) at the last",
            c.body_a, c.body_b, c.penetration_depth_m);
        continue;
      }
      v.reachable = true;
      v.reason.clear();
      for (int ji : ArmJoints(r)) {
        const auto& j = r.joints()[static_cast<std::size_t>(ji)];
        v.margin_rad =
            std::min({v.margin_rad, ik.q[j.dof_index] - j.lower, j.upper - ik.q[j.dof_index]});
      }
      const Eigen::Matrix<double, 6, Eigen::Dynamic> jac = r.TcpJacobian(ik.q);
      v.manipulability = std::sqrt(std::max(0.0, (jac * jac.transpose()).determinant()));
      return v;
    }
    return v;
  }

 private:
  std::shared_ptr<const RobotModel> robot_;
  Eigen::Isometry3d base_;
  planning::CollisionScene scene_;
};

/// Seed of every IK: the home configuration when it is reachable, else mid-range.
Eigen::VectorXd Seed(const Scenario& sc, const RobotModel& robot) {
  try {
    return HomeJoints(sc, robot);
  } catch (const ValidationError&) {
    return (robot.lower_limits() + robot.upper_limits()) / 2.0;
  }
}

struct Placement {
  Pose base;
  std::vector<Verdict> verdicts;
  int failed = 0;
  double worst_margin = std::numeric_limits<double>::infinity();
  /// Better: fewer unreachable poses, then a larger worst-case margin.
  bool BetterThan(const Placement& o) const {
    return failed != o.failed ? failed < o.failed : worst_margin > o.worst_margin + 1e-12;
  }
};

Placement Evaluate(const Schedule& s, const planning::AllowedCollisionMatrix& allowed,
                   const std::vector<NeededPose>& poses, const Pose& base, int extra_seeds) {
  Scenario moved = s.scenario;
  moved.workcell.robot_base = base;
  const Eigen::VectorXd seed = Seed(moved, *s.robot);
  const ReachChecker checker(s, allowed, base);
  Placement p;
  p.base = base;
  for (const auto& n : poses) {
    p.verdicts.push_back(checker.Check(n.pose, seed, extra_seeds));
    const Verdict& v = p.verdicts.back();
    if (!v.reachable) ++p.failed;
    if (v.reachable) p.worst_margin = std::min(p.worst_margin, v.margin_rad);
  }
  return p;
}

/// Base positions on a square grid around the scenario's base (same height and orientation).
Placement SuggestBase(const Schedule& s, const planning::AllowedCollisionMatrix& allowed,
                      const std::vector<NeededPose>& poses, double radius, double step) {
  const Pose start = s.scenario.workcell.robot_base;
  const int n = static_cast<int>(std::floor(radius / step + 1e-9));
  constexpr int kMaxPositions = 2500;  // minutes of IK, not hours
  if ((2 * n + 1) * (2 * n + 1) > kMaxPositions) {
    throw std::invalid_argument(fmt::format(
        "--search-radius {} / --grid-step {}: {} x {} base positions, more than {}; take a "
        "coarser step or a smaller radius",
        radius, step, 2 * n + 1, 2 * n + 1, kMaxPositions));
  }
  Placement best = Evaluate(s, allowed, poses, start, 2);
  for (int ix = -n; ix <= n; ++ix) {
    for (int iy = -n; iy <= n; ++iy) {
      if (ix == 0 && iy == 0) continue;
      Pose b = start;
      b.position += Eigen::Vector3d(ix * step, iy * step, 0.0);
      Placement p = Evaluate(s, allowed, poses, b, 2);
      if (p.BetterThan(best)) best = std::move(p);
    }
  }
  return best;
}

std::string Margin(double m) { return std::isfinite(m) ? fmt::format("{:.4f}", m) : "-"; }
Json PoseJson(const Pose& p) {
  return {{"position", {p.position.x(), p.position.y(), p.position.z()}},
          {"orientation",
           {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()}}};
}

void PrintText(const Schedule& s, const std::vector<NeededPose>& poses, const Placement& at,
               const Placement* suggested) {
  const Eigen::Vector3d& b = at.base.position;
  fmt::print(
      "reach {} on {} (base at [{:.3f}, {:.3f}, {:.3f}] m): {} poses, {} reachable; "
      "worst joint-limit margin {} rad\n",
      s.scenario.name, s.urdf, b.x(), b.y(), b.z(), poses.size(),
      poses.size() - static_cast<std::size_t>(at.failed), Margin(at.worst_margin));
  fmt::print("{:<28} {:>24}  {:<9} {:>12} {:>14}  {}\n", "pose", "position [m]", "reachable",
             "margin [rad]", "manipulability", "why not");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Verdict& v = at.verdicts[i];
    const Eigen::Vector3d& p = poses[i].pose.position;
    fmt::print("{:<28} {:>7.3f} {:>7.3f} {:>8.3f}  {:<9} {:>12} {:>14}  {}\n", poses[i].label,
               p.x(), p.y(), p.z(), v.reachable ? "yes" : "NO", Margin(v.margin_rad),
               v.reachable ? fmt::format("{:.4f}", v.manipulability) : "-", v.reason);
  }
  if (suggested == nullptr) return;
  const Eigen::Vector3d& sb = suggested->base.position;
  fmt::print(
      "suggested base: position [{:.3f}, {:.3f}, {:.3f}] m: {} of {} poses reachable, "
      "worst joint-limit margin {} rad (robot.base: {{position: [{:.3f}, {:.3f}, {:.3f}]}})\n",
      sb.x(), sb.y(), sb.z(), poses.size() - static_cast<std::size_t>(suggested->failed),
      poses.size(), Margin(suggested->worst_margin), sb.x(), sb.y(), sb.z());
}

Json PlacementJson(const std::vector<NeededPose>& poses, const Placement& p) {
  Json list = Json::array();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Verdict& v = p.verdicts[i];
    list.push_back({{"label", poses[i].label},
                    {"pose", PoseJson(poses[i].pose)},
                    {"reachable", v.reachable},
                    {"margin_rad", v.margin_rad},
                    {"manipulability", v.reachable ? Json(v.manipulability) : Json(nullptr)},
                    {"reason", v.reason}});
  }
  return {{"base", PoseJson(p.base)},
          {"reachable", poses.size() - static_cast<std::size_t>(p.failed)},
          {"unreachable", p.failed},
          {"worst_margin_rad", p.worst_margin},
          {"poses", std::move(list)}};
}

}  // namespace

void RegisterReachCommand(CLI::App& app) {
  struct Args {
    ScheduleArgs schedule;
    std::string format = "text";
    bool suggest = false;
    double radius = 0.2, step = 0.05;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "reach",
      "Check every TCP pose a scenario's schedule needs (home, each object's grasp, each drop "
      "into a bin, every deploy slot) on the robot model: whether inverse kinematics finds a "
      "collision-free configuration within the joint limits (TCP tolerance 0.1 mm / 1 mrad), "
      "its joint-limit margin (smallest distance of a revolute joint between the root and the TCP "
      "to its limits, rad), its "
      "manipulability (sqrt(det(J J^T)) of the TCP Jacobian) and, where a pose fails, why and "
      "by how much. Positions in metres, world frame. Exit code 0 when every pose is reachable "
      "at the scenario's base, 1 otherwise.");
  cmd->add_option("scenario", a->schedule.scenario, "Scenario file (YAML; docs/scenario-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  AddRobotOptions(*cmd, a->schedule);
  cmd->add_option("--format", a->format,
                  "text: a table; json: {\"scenario\", \"robot\", \"at\": {\"base\", "
                  "\"reachable\", \"unreachable\", \"worst_margin_rad\", \"poses\": [{\"label\", "
                  "\"pose\", \"reachable\", \"margin_rad\", \"manipulability\", \"reason\"}]}, "
                  "and with --suggest-base \"suggested\" of the same shape}")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
  cmd->add_flag("--suggest-base", a->suggest,
                "Also search base positions on a square grid around the scenario's robot.base "
                "(same height and orientation) and propose the one where the fewest poses fail "
                "and, among those, the worst-case joint-limit margin is largest");
  cmd->add_option("--search-radius", a->radius,
                  "Half-width of the --suggest-base grid, metres (default 0.2; at most 2500 "
                  "positions in all)")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--grid-step", a->step,
                  "Spacing of the --suggest-base grid, metres (default 0.05)")
      ->check(CLI::Range(0.005, 5.0));
  cmd->callback([a] {
    a->schedule.motion = "line";  // The poses do not depend on the timing model.
    const Schedule s = LoadSchedule(a->schedule);
    const planning::AllowedCollisionMatrix allowed =
        WorkcellAllowedCollisions(s.scenario, *s.robot);
    for (const auto& w : LayoutWarnings(s.scenario)) Warn(w);
    const std::vector<NeededPose> poses = NeededPoses(s.scenario, *s.policy);
    const Placement at = Evaluate(s, allowed, poses, s.scenario.workcell.robot_base, 6);
    std::unique_ptr<Placement> suggested;
    if (a->suggest) {
      suggested = std::make_unique<Placement>(SuggestBase(s, allowed, poses, a->radius, a->step));
    }
    if (a->format == "json") {
      Json doc = {
          {"scenario", s.scenario.name}, {"robot", s.urdf}, {"at", PlacementJson(poses, at)}};
      if (suggested) doc["suggested"] = PlacementJson(poses, *suggested);
      // One member a line; numbers with 6 decimals (m, rad), NaN/inf as null.
      JsonLayout layout;
      layout.decimals = 6;
      layout.break_top_level = true;
      fmt::print("{}", WriteJson(doc, layout));
    } else {
      PrintText(s, poses, at, suggested.get());
    }
    if (at.failed > 0) throw CLI::RuntimeError(kExitValidationFailed);
  });
}

}  // namespace robosched::cli
