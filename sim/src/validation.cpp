#include "robosched/sim/validation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "robosched/common/csv_writer.hpp"
#include "robosched/common/json_writer.hpp"
#include "robosched/planning/collision_scene.hpp"
#include "robosched/planning/joint_planner.hpp"
#include "robosched/sim/layout_warnings.hpp"
#include "robosched/sim/workcell_robot.hpp"

namespace robosched {

const char* MotionStatusName(MotionStatus s) {
  switch (s) {
    case MotionStatus::kOk:
      return "ok";
    case MotionStatus::kReplanned:
      return "replanned";
    case MotionStatus::kFailed:
      return "failed";
  }
  return "?";
}

namespace {

using planning::CollisionScene;
using planning::Geometry;

/// 0.1 mm and 1 mrad: well inside what a real controller tracks.
planning::IkOptions IkSettings() {
  planning::IkOptions o;
  o.position_tolerance_m = 1e-4;
  o.orientation_tolerance_rad = 1e-3;
  return o;
}

bool Replannable(MotionKind k) { return k != MotionKind::kTask; }

/// The collision shape of a scene object, shrunk by the resting-contact tolerance.
Geometry ObjectShape(const std::string& type, const Eigen::Vector3d& size, double shrink,
                     const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d s = (size.array() - 2.0 * shrink).max(1e-4).matrix();
  if (type.find("cylinder") != std::string::npos) {
    return planning::CylinderShape(std::min(s.x(), s.y()) / 2.0, s.z(), pose);
  }
  return planning::BoxShape(s, pose);
}

/// The gripper's bodies: `tool` (shapes of RobotModel::tool()) and the links rigidly fixed to
/// the last movable joint before the TCP (the flange and a gripper written in the URDF).
std::vector<std::string> GripperBodies(const planning::RobotModel& robot) {
  std::vector<std::string> out = {"tool"};
  int link = robot.tool_link();
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  while (link >= 0) {
    const int j = links[static_cast<std::size_t>(link)].parent_joint;
    if (j < 0 || joints[static_cast<std::size_t>(j)].type != planning::JointType::kFixed) break;
    link = joints[static_cast<std::size_t>(j)].parent_link;
  }
  if (link < 0) return out;
  std::vector<int> stack = {link};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    out.push_back(links[static_cast<std::size_t>(l)].name);
    for (const auto& jt : joints) {
      if (jt.parent_link == l && jt.type == planning::JointType::kFixed)
        stack.push_back(jt.child_link);
    }
  }
  return out;
}

Geometry BoxOf(const WorkcellBox& b) { return planning::BoxShape(b.size_m, b.pose.ToIsometry()); }

/// TCP samples of a recorded motion with their times; free moves are straight lines sampled
/// finely enough for IK to follow them, timed on their rest-to-rest law under the scenario's
/// TCP acceleration limits (without them: at constant speed).
void Samples(const MotionRecord& m, const ValidationOptions& o, const RobotLimits& limits,
             std::vector<Pose>* poses, std::vector<double>* times,
             std::vector<std::size_t>* index_of_record_pose) {
  const bool free_move = m.kind != MotionKind::kTask && m.kind != MotionKind::kTransfer;
  poses->clear();
  times->clear();
  index_of_record_pose->clear();
  for (std::size_t k = 0; k < m.poses.size(); ++k) {
    if (k > 0) {
      const Pose& a = m.poses[k - 1];
      const Pose& b = m.poses[k];
      const int n =
          std::max({1, static_cast<int>(std::ceil(TranslationDistance(a, b) / o.line_step_m)),
                    static_cast<int>(std::ceil(RotationDistance(a, b) / o.line_step_rad))});
      const double t0 = m.times[k - 1].seconds(), t1 = m.times[k].seconds();
      const bool ramps = free_move && limits.accelerated() && n > 1;
      const RestToRestLaw law =
          ramps ? FreeMoveLaw(limits, a, b).StretchedTo(t1 - t0) : RestToRestLaw{};
      for (int i = 1; i < n; ++i) {
        const double s = static_cast<double>(i) / n;
        poses->push_back(Interpolate(a, b, s));
        times->push_back(ramps ? t0 + law.TimeAt(s) : t0 + s * (t1 - t0));
      }
    }
    index_of_record_pose->push_back(poses->size());
    poses->push_back(m.poses[k]);
    times->push_back(m.times[k].seconds());
  }
}

struct Validator {
  const Scenario& sc;
  const RunResult& run;
  std::shared_ptr<const planning::RobotModel> robot;
  const ValidationOptions& opt;
  Eigen::Isometry3d base;
  CollisionScene fixed;
  std::vector<std::string> gripper;
  std::optional<Eigen::VectorXd> joint_accel;  ///< robot.joint_accel_rad_per_s2, if given.

  Validator(const Scenario& s, const RunResult& r, std::shared_ptr<const planning::RobotModel> rb,
            const ValidationOptions& o)
      : sc(s),
        run(r),
        robot(std::move(rb)),
        opt(o),
        base(s.workcell.robot_base.ToIsometry()),
        fixed(robot, base),
        gripper(GripperBodies(*robot)),
        joint_accel(JointAccelerationLimits(s.limits, *robot)) {
    if (sc.workcell.table) {
      const WorkcellBox& t = *sc.workcell.table;
      fixed.AddTable(t.id, t.pose.position.z() + t.size_m.z() / 2.0, t.size_m,
                     t.pose.position.head<2>());
    }
    for (const auto& b : sc.workcell.obstacles) fixed.AddObstacle(b.id, BoxOf(b));
    for (const auto& b : opt.extra_obstacles) fixed.AddObstacle(b.id, BoxOf(b));
    fixed.AllowCollisions(WorkcellAllowedCollisions(sc, *robot));
    // The SRDF's end effector (fingers on their own joints) touches what it holds, too.
    if (const auto srdf = WorkcellSrdf(sc.workcell, *robot)) {
      for (const auto& link : planning::EndEffectorLinks(*srdf, *robot)) {
        if (std::find(gripper.begin(), gripper.end(), link) == gripper.end())
          gripper.push_back(link);
      }
    }
  }

  /// The objects of the motion's frame and whatever rests on them (parts already dropped
  /// into a bin): placing onto a support may touch what is already on it.
  std::vector<std::string> Contacts(const MotionRecord& m) const {
    std::vector<std::string> out = m.contacts;
    for (const auto& c : m.world) {
      if (std::find(m.contacts.begin(), m.contacts.end(), c.id) == m.contacts.end()) continue;
      for (const auto& o : m.world) {
        if (o.id == c.id) continue;
        const Eigen::Vector3d d =
            c.pose.orientation.inverse() * (o.pose.position - c.pose.position);
        if (std::abs(d.x()) <= c.size_m.x() / 2 && std::abs(d.y()) <= c.size_m.y() / 2 &&
            d.z() > -c.size_m.z() / 2) {
          out.push_back(o.id);
        }
      }
    }
    return out;
  }

  /// Bodies the held object may touch: the gripper and the objects of the motion.
  std::vector<std::string> HeldIgnores(const std::vector<std::string>& contacts) const {
    std::vector<std::string> out = contacts;
    for (const auto& g : gripper) {
      if (g != "tool") out.push_back(g);
    }
    return out;
  }

  Eigen::Isometry3d ToRoot(const Pose& world) const { return base.inverse() * world.ToIsometry(); }

  Eigen::VectorXd HomeConfiguration() const {
    const Eigen::VectorXd q = HomeJoints(sc, *robot);
    RefuseSelfCollision(q);
    try {
      fixed.ValidateStartState(q);
    } catch (const planning::CollisionSceneError& e) {
      throw ValidationError(fmt::format("the robot's start configuration: {}", e.what()));
    }
    return q;
  }

  /// Why no replanning can help: the motion's start or goal configuration itself collides.
  static std::string EndpointInCollision(const CollisionScene& scene, const Eigen::VectorXd& from,
                                         const Eigen::VectorXd& to) {
    for (const auto& [q, which] : {std::pair{&from, "start"}, std::pair{&to, "goal"}}) {
      const planning::CollisionReport r = scene.CheckState(*q);
      if (r.collision) {
        return fmt::format(
            ": its {} configuration itself is in collision ({} with {}), so no path can avoid it",
            which, r.body_a, r.body_b);
      }
    }
    return "";
  }

  /// Two robot bodies in contact at the start: the message names them and how to allow the
  /// pair when their collision shapes always overlap.
  void RefuseSelfCollision(const Eigen::VectorXd& q) const {
    const std::vector<std::string> bodies = fixed.robot_body_names();
    auto is_robot = [&](const std::string& n) {
      return std::find(bodies.begin(), bodies.end(), n) != bodies.end();
    };
    for (const planning::CollisionReport& c : fixed.AllContacts(q)) {
      if (!is_robot(c.body_a) || !is_robot(c.body_b)) continue;
      const std::string where = sc.workcell.robot_srdf.empty()
                                    ? std::string("an SRDF (robot.srdf or --srdf)")
                                    : fmt::format("the SRDF {}", sc.workcell.robot_srdf);
      throw ValidationError(fmt::format(
          "the robot's start configuration is in self-collision: links '{}' and '{}' overlap "
          "(depth {:.4f} m). If their collision shapes always overlap, allow the pair in {} "
          "with <disable_collisions link1=\"{}\" link2=\"{}\" reason=\"Never\"/>, or in the "
          "scenario with robot.allowed_collisions: [[{}, {}]]",
          c.body_a, c.body_b, c.penetration_depth_m, where, c.body_a, c.body_b, c.body_a,
          c.body_b));
    }
  }

  /// The scene a motion moves through: fixed geometry, the other objects, the held object.
  CollisionScene SceneFor(const MotionRecord& m) const {
    CollisionScene scene = fixed;
    for (const auto& o : m.world) {
      scene.AddObstacle(o.id,
                        ObjectShape(o.type, o.size_m, opt.resting_contact_m, o.pose.ToIsometry()));
    }
    for (const auto& c : Contacts(m)) {
      for (const auto& g : gripper) scene.AllowCollision(g, c);
    }
    if (!m.held.empty()) {
      std::string type;
      Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
      for (const auto& o : sc.objects) {
        if (o.resource.id == m.held) {
          type = o.resource.type;
          size = o.resource.size_m;
        }
      }
      scene.AttachObject(m.held,
                         ObjectShape(type, size, opt.resting_contact_m, m.held_offset.ToIsometry()),
                         HeldIgnores(Contacts(m)));
    }
    return scene;
  }

  ValidationReport Run() {
    ValidationReport report;
    for (int ji : robot->movable_joints())
      report.joint_names.push_back(robot->joints()[static_cast<std::size_t>(ji)].name);
    Eigen::VectorXd q = HomeConfiguration();
    for (std::size_t i = 0; i < run.motions.size(); ++i) {
      MotionCheck c = Check(i, &q);
      switch (c.status) {
        case MotionStatus::kOk:
          ++report.ok;
          break;
        case MotionStatus::kReplanned:
          ++report.replanned;
          break;
        case MotionStatus::kFailed:
          ++report.failed;
          break;
      }
      if (opt.on_motion) opt.on_motion(c);
      report.motions.push_back(std::move(c));
      if (opt.progress) opt.progress(i + 1, run.motions.size());
    }
    return report;
  }

  MotionCheck Check(std::size_t index, Eigen::VectorXd* q) {
    const MotionRecord& m = run.motions[index];
    MotionCheck c;
    c.index = index;
    c.process = m.process;
    c.kind = m.kind;
    c.start_s = m.start.seconds();
    c.end_s = m.end.seconds();
    std::vector<Pose> poses;
    std::vector<double> times;
    std::vector<std::size_t> record_index;
    Samples(m, opt, sc.limits, &poses, &times, &record_index);
    std::vector<Eigen::Isometry3d> targets;
    targets.reserve(poses.size());
    for (const auto& p : poses) targets.push_back(ToRoot(p));
    const planning::PathIkResult ik = planning::SolvePathIk(*robot, targets, *q, IkSettings());
    if (!ik.ok) {
      const std::size_t k = static_cast<std::size_t>(std::max(ik.failed_index, 0));
      c.unreachable = UnreachableFinding{times[k], poses[k], ik.message};
      if (JointSpaceMove(m, targets.back(), times, q, &c)) return c;
      c.status = MotionStatus::kFailed;
      c.reason = fmt::format("unreachable TCP pose at {:.3f} s: {}", times[k], ik.message);
      return c;
    }
    // Pieces between tool changes: the held object changes only at their ends.
    CollisionScene scene = SceneFor(m);
    std::vector<std::size_t> cuts = {0};
    for (const auto& t : m.tools)
      cuts.push_back(record_index[std::min(t.after_pose, record_index.size() - 1)]);
    cuts.push_back(ik.q.size() - 1);
    std::vector<Eigen::VectorXd> out_q;
    std::vector<double> out_t;
    double delay = 0.0;  // A replanned piece that takes longer than scheduled.
    for (std::size_t p = 0; p + 1 < cuts.size(); ++p) {
      const std::size_t a = cuts[p], b = std::max(cuts[p], cuts[p + 1]);
      std::vector<Eigen::VectorXd> piece(ik.q.begin() + static_cast<std::ptrdiff_t>(a),
                                         ik.q.begin() + static_cast<std::ptrdiff_t>(b) + 1);
      const planning::MotionReport r = scene.CheckPath(piece);
      bool replaced = false;
      if (r.collision) {
        const std::size_t seg = static_cast<std::size_t>(std::max(r.segment, 0));
        const std::size_t k0 = std::min(a + seg, times.size() - 1);
        const std::size_t k1 = std::min(k0 + 1, times.size() - 1);
        const double t = times[k0] + r.fraction * (times[k1] - times[k0]);
        if (!c.collision) {
          c.collision = CollisionFinding{t, r.body_a, r.body_b, std::max(0.0, -r.clearance_m)};
        }
        if (!Replannable(m.kind)) {
          c.status = MotionStatus::kFailed;
          c.reason = fmt::format(
              "{} collides with {} at {:.3f} s in an object-frame segment (not replanned)",
              r.body_a, r.body_b, t);
        } else {
          auto plan = Replan(scene, piece.front(), piece.back());
          if (!plan) {
            c.status = MotionStatus::kFailed;
            c.reason = fmt::format("{} collides with {} at {:.3f} s and replanning found no path",
                                   r.body_a, r.body_b, t);
            c.reason += EndpointInCollision(scene, piece.front(), piece.back());
          } else {
            replaced = true;
            if (c.status == MotionStatus::kOk) c.status = MotionStatus::kReplanned;
            const double window = times[b] - times[a];
            const double duration = plan->t.back();
            c.planned_duration_s += duration;
            // Slower than planned is always allowed: stretch a short plan to the window.
            const double scale = duration < window && duration > 0 ? window / duration : 1.0;
            delay += std::max(0.0, duration - window);
            for (std::size_t k = 0; k < plan->q.size(); ++k) {
              if (!out_q.empty() && k == 0) continue;
              out_q.push_back(plan->q[k]);
              out_t.push_back(times[a] + plan->t[k] * scale);
            }
            if (c.reason.empty()) {
              c.reason = fmt::format("{} collided with {} at {:.3f} s; replanned ({:.3f} s)",
                                     r.body_a, r.body_b, t, duration);
            }
          }
        }
      }
      if (!replaced) {
        for (std::size_t k = a; k <= b; ++k) {
          if (!out_q.empty() && k == a) continue;
          out_q.push_back(ik.q[k]);
          out_t.push_back(times[k] + delay);
        }
      }
      // The tool change at the end of this piece.
      if (p < m.tools.size()) {
        const auto& tool = m.tools[p];
        if (tool.close && !tool.object.empty()) {
          if (scene.HasObstacle(tool.object))
            scene.AttachObstacle(tool.object, ik.q[b], HeldIgnores(Contacts(m)));
        } else if (!tool.close && scene.has_held_object()) {
          scene.PlaceHeldObject(ik.q[b]);
          // The released object rests on what it was placed on, touching the gripper.
          for (const auto& ct : HeldIgnores(Contacts(m))) scene.AllowCollision(tool.object, ct);
        }
      }
    }
    if (m.end.seconds() > out_t.back()) {
      out_t.push_back(m.end.seconds() + delay);
      out_q.push_back(out_q.back());
    }
    c.trajectory = JointTrajectory{std::move(out_t), std::move(out_q)};
    *q = ik.q.back();
    return c;
  }

  /// A free move whose straight TCP line leaves the reachable workspace (or the joint limits)
  /// is made in joint space instead, when its goal is reachable: planned, collision-free.
  bool JointSpaceMove(const MotionRecord& m, const Eigen::Isometry3d& goal,
                      const std::vector<double>& times, Eigen::VectorXd* q, MotionCheck* c) {
    // Only when the robot is at the start: the first sample was reached.
    if (!Replannable(m.kind) || m.poses.size() != 2 || !c->unreachable ||
        c->unreachable->time_s <= times.front()) {
      return false;
    }
    for (const auto& t : m.tools) {
      if (t.after_pose + 1 < m.poses.size()) return false;  // a tool change mid-way
    }
    const planning::IkResult end = planning::SolveIk(*robot, goal, *q, IkSettings());
    if (!end.ok) return false;
    CollisionScene scene = SceneFor(m);
    auto plan = Replan(scene, *q, end.q);
    if (!plan) return false;
    c->status = MotionStatus::kReplanned;
    c->planned_duration_s = plan->t.back();
    const double window = times.back() - times.front();
    const double scale = c->planned_duration_s < window && c->planned_duration_s > 0
                             ? window / c->planned_duration_s
                             : 1.0;
    for (std::size_t k = 0; k < plan->q.size(); ++k) {
      c->trajectory.t.push_back(times.front() + plan->t[k] * scale);
      c->trajectory.q.push_back(plan->q[k]);
    }
    if (m.end.seconds() > c->trajectory.t.back()) {
      c->trajectory.t.push_back(m.end.seconds());
      c->trajectory.q.push_back(end.q);
    }
    c->reason = fmt::format(
        "the straight TCP line is not reachable at {:.3f} s ({}); moved in joint space ({:.3f} s)",
        c->unreachable->time_s, c->unreachable->message, c->planned_duration_s);
    *q = end.q;
    return true;
  }

  std::optional<JointTrajectory> Replan(const CollisionScene& scene, const Eigen::VectorXd& from,
                                        const Eigen::VectorXd& to) const {
    planning::PlannerOptions po;
    po.planner = opt.planner;
    po.seed = static_cast<std::uint32_t>(opt.seed);
    po.max_iterations = opt.max_iterations;
    const planning::JointPlanner planner(scene, po, cache);
    const planning::PlanResult plan = planner.Plan(from, to);
    if (!plan.ok()) return std::nullopt;
    // With joint acceleration limits: the time-optimal parameterisation of the whole path.
    const planning::JointTrajectory traj =
        joint_accel
            ? planning::TimeOptimalParameterize(plan.path, robot->velocity_limits(), *joint_accel)
            : planning::TimeParameterize(plan.path, robot->velocity_limits());
    return JointTrajectory{traj.t, traj.q};
  }
  std::shared_ptr<planning::PlanCache> cache = std::make_shared<planning::PlanCache>();
};

/// {"position": [x, y, z], "orientation": [w, x, y, z]}.
Json PoseJson(const Pose& p) {
  return {{"position", {p.position.x(), p.position.y(), p.position.z()}},
          {"orientation",
           {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()}}};
}

}  // namespace

Eigen::VectorXd HomeJoints(const Scenario& sc, const planning::RobotModel& robot) {
  Eigen::VectorXd seed;
  if (!sc.workcell.home_joints.empty()) {
    if (static_cast<int>(sc.workcell.home_joints.size()) != robot.dof()) {
      throw ValidationError(
          fmt::format("{}: robot.home_joints has {} values, the robot has {} joints", sc.source,
                      sc.workcell.home_joints.size(), robot.dof()));
    }
    seed = Eigen::Map<const Eigen::VectorXd>(sc.workcell.home_joints.data(), robot.dof());
  } else {
    seed = (robot.lower_limits() + robot.upper_limits()) / 2.0;
  }
  if (!sc.workcell.home_state.empty()) {
    const auto srdf = WorkcellSrdf(sc.workcell, robot);
    if (!srdf) {
      throw ValidationError(
          fmt::format("{}: robot.home_joints names the SRDF group_state '{}', but there is no SRDF "
                      "(robot.srdf or --srdf)",
                      sc.source, sc.workcell.home_state));
    }
    seed = planning::GroupStateJoints(*srdf, robot, sc.workcell.home_state, seed);
  }
  const Eigen::Isometry3d target =
      sc.workcell.robot_base.ToIsometry().inverse() * sc.home.ToIsometry();
  const planning::IkResult ik = planning::SolveIk(robot, target, seed, IkSettings());
  if (!ik.ok) throw ValidationError(fmt::format("the home pose is not reachable: {}", ik.message));
  return ik.q;
}

ValidationReport ValidateSchedule(const Scenario& scenario, const RunResult& run,
                                  std::shared_ptr<const planning::RobotModel> robot,
                                  const ValidationOptions& options) {
  Validator v(scenario, run, std::move(robot), options);
  ValidationReport report = v.Run();
  report.warnings = LayoutWarnings(scenario);
  report.placements = run.placements;
  report.unstable = run.unstable_placements();
  for (const auto& p : run.processes) {
    if (p.failed) report.failed_processes.emplace_back(p.process, p.failure);
  }
  return report;
}

std::string ValidationReportJson(const ValidationReport& r) {
  Json motions = Json::array();
  for (const MotionCheck& m : r.motions) {
    Json j = {
        {"index", m.index},     {"process", m.process}, {"kind", MotionKindName(m.kind)},
        {"start_s", m.start_s}, {"end_s", m.end_s},     {"status", MotionStatusName(m.status)}};
    if (m.status != MotionStatus::kOk) {
      if (m.collision) {
        j["collision"] = {{"time_s", m.collision->time_s},
                          {"bodies", {m.collision->body_a, m.collision->body_b}},
                          {"depth_m", m.collision->depth_m}};
      }
      if (m.unreachable) {
        Json u = {{"time_s", m.unreachable->time_s}};
        u.update(PoseJson(m.unreachable->pose));
        u["message"] = m.unreachable->message;
        j["unreachable"] = std::move(u);
      }
      if (m.status == MotionStatus::kReplanned) j["planned_duration_s"] = m.planned_duration_s;
      j["reason"] = m.reason;
    }
    motions.push_back(std::move(j));
  }
  Json failed = Json::array();
  for (const auto& [process, failure] : r.failed_processes)
    failed.push_back({{"process", process}, {"failure", failure}});
  Json placements = Json::array();
  for (const PlacementRecord& p : r.placements) {
    Json j = {{"process", p.process}, {"object", p.object},       {"time_s", p.time.seconds()},
              {"deploy", p.deploy},   {"pose", PoseJson(p.pose)}, {"stable", p.stable}};
    if (!p.stable) j["reason"] = p.reason;
    placements.push_back(std::move(j));
  }
  Json doc = {{"passed", r.passed()},
              {"counts", {{"ok", r.ok}, {"replanned", r.replanned}, {"failed", r.failed}}},
              {"joints", r.joint_names},
              {"motions", std::move(motions)},
              {"unstable_placements", r.unstable},
              {"failed_processes", std::move(failed)},
              {"placements", std::move(placements)}};
  // Layout warnings (docs/robot-model.md) only when there are any, one a line.
  if (!r.warnings.empty()) doc["warnings"] = r.warnings;
  static const JsonLayout kLayout = [] {
    JsonLayout l;
    l.decimals = 6;
    l.break_top_level = true;
    l.broken_arrays = {"motions", "placements", "warnings"};
    return l;
  }();
  return WriteJson(doc, kLayout);
}

std::string JointTrajectoryCsv(const ValidationReport& r) {
  CsvWriter csv;
  csv.Field("t");
  for (const auto& n : r.joint_names) csv.Field(n);
  csv.EndRow();
  double last = -1.0;
  for (const auto& m : r.motions) {
    for (std::size_t k = 0; k < m.trajectory.t.size(); ++k) {
      const double t = m.trajectory.t[k];
      if (t <= last) continue;  // consecutive motions share their end/start sample
      last = t;
      csv.Fixed(t, 6);
      for (int j = 0; j < m.trajectory.q[k].size(); ++j) csv.Fixed(m.trajectory.q[k][j], 9);
      csv.EndRow();
    }
  }
  return csv.Take();
}

}  // namespace robosched
