// Motion timing with acceleration limits (robot.linear_accel_m_per_s2,
// robot.angular_accel_rad_per_s2): the rest-to-rest law of free moves, the ramps of task
// trajectories, a resume paying the acceleration again, and the switch overhead
// (robot.switch_overhead_s) on a hand-worked schedule. Without the keys every time is today's
// (the reference outputs check that on every shipped scenario).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../support/behavior_fixtures.hpp"
#include "../support/test_support.hpp"
#include "robosched/sim/engine/process_context.hpp"
#include "robosched/sim/engine/switch_planner.hpp"
#include "robosched/sim/motion_model.hpp"

namespace robosched {
namespace {

using testing::ProcessNamed;
using testing::RunScenario;
using testing::S;
using testing::TempDir;

Pose At(double x, double y = 0.0, double z = 0.0) {
  return Pose{Eigen::Vector3d(x, y, z), Eigen::Quaterniond::Identity()};
}

Pose Turned(double x, double angle) {
  return Pose{Eigen::Vector3d(x, 0, 0),
              Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()))};
}

RobotLimits Accelerated(double v, double a, double omega = 1.0, double alpha = 0.0) {
  RobotLimits l;
  l.linear_speed_m_per_s = v;
  l.angular_speed_rad_per_s = omega;
  l.linear_accel_m_per_s2 = a;
  l.angular_accel_rad_per_s2 = alpha;
  return l;
}

// ---- the rest-to-rest law -------------------------------------------------------------------

TEST(RestToRestLaw, TrapezoidAndTriangleTimes) {
  // d = 0.5 m, v = 0.1 m/s, a = 0.2 m/s^2: v^2/a = 0.05 <= d: t = d/v + v/a = 5.5 s.
  const StraightLineMotionModel model(Accelerated(0.1, 0.2));
  EXPECT_EQ(model.MoveDuration(At(0), At(0.5)), S(5.5));
  // d = 0.02 m < v^2/a: a triangle, t = 2 sqrt(d/a) = 2 sqrt(0.1) s.
  EXPECT_EQ(model.MoveDuration(At(0), At(0.02)), SimTime::Seconds(2.0 * std::sqrt(0.1)));
  // d = v^2/a exactly: both formulas agree, 2 v/a = 1 s.
  EXPECT_NEAR(model.MoveDuration(At(0), At(0.05)).seconds(), 1.0, 1e-9);
  // Without the limits: d / v.
  const StraightLineMotionModel flat(Accelerated(0.1, 0.0));
  EXPECT_EQ(flat.MoveDuration(At(0), At(0.5)), S(5));
  EXPECT_EQ(model.MoveDuration(At(0.3), At(0.3)), SimTime::Zero());
}

TEST(RestToRestLaw, FractionAndTimeAreInversesAndMonotone) {
  for (const RestToRestLaw& law : {RestToRestLaw::Fastest(0.5, 0.3), RestToRestLaw::Fastest(2, 1),
                                   RestToRestLaw::Fastest(0.5, 0.3).StretchedTo(9.0)}) {
    double last = 0.0;
    for (int k = 0; k <= 100; ++k) {
      const double t = law.duration_s * k / 100.0;
      const double u = law.FractionAt(t);
      EXPECT_GE(u, last);
      last = u;
      EXPECT_NEAR(law.TimeAt(u), t, 1e-9);
    }
    EXPECT_DOUBLE_EQ(law.FractionAt(law.duration_s), 1.0);
    // Starts and ends at rest: the first and last 1 ms cover almost nothing.
    EXPECT_LT(law.FractionAt(1e-3), 1e-5);
    EXPECT_GT(law.FractionAt(law.duration_s - 1e-3), 1.0 - 1e-5);
  }
  const RestToRestLaw stretched = RestToRestLaw::Fastest(0.5, 0.3).StretchedTo(9.0);
  EXPECT_DOUBLE_EQ(stretched.duration_s, 9.0);
}

TEST(RestToRestLaw, LinearAndAngularShareOneLawTheSlowerSetsTheTime) {
  // 0.4 m at 0.1 m/s, 0.1 m/s^2: 4 + 1 = 5 s. 0.5 rad at 1 rad/s, 1 rad/s^2: 0.5 + 1 = 1.5 s.
  const RobotLimits l = Accelerated(0.1, 0.1, 1.0, 1.0);
  const RestToRestLaw law = FreeMoveLaw(l, At(0), Turned(0.4, 0.5));
  EXPECT_NEAR(law.duration_s, 5.0, 1e-12);
  // The rotation follows the same fraction: halfway in time, halfway in both.
  EXPECT_NEAR(law.FractionAt(2.5), 0.5, 1e-12);
  // Peak rates within both limits: du/dt <= min(v/d, omega/theta), d2u/dt2 <= min(a/d,
  // alpha/theta).
  EXPECT_LE(law.accel * law.ramp_s, 0.1 / 0.4 + 1e-12);
  EXPECT_LE(law.accel, 0.1 / 0.4 + 1e-12);
  // The rotation is the slower one when it is large: 3 rad: 3 + 1 = 4 s > 0.1 m linear (1 + 1).
  EXPECT_NEAR(FreeMoveLaw(l, At(0), Turned(0.1, 3.0)).duration_s, 4.0, 1e-9);
}

// ---- task trajectories ----------------------------------------------------------------------

/// A world-frame action along x through `xs`, samples `dt` s apart, a grasp at `grasp_at`.
Transition Straight(const std::vector<double>& xs, double dt, int grasp_at = -1) {
  Transition t;
  t.action.frame.kind = FrameSpec::Kind::kWorld;
  for (std::size_t k = 0; k < xs.size(); ++k)
    t.action.segment.samples.push_back({dt * static_cast<double>(k), At(xs[k]), 0.0});
  if (grasp_at >= 0)
    t.action.tools.push_back({static_cast<std::size_t>(grasp_at), ToolCommand::Kind::kClose, ""});
  return t;
}

engine::TimedPath Timed(const Transition& t, const RobotLimits& l) {
  const StraightLineMotionModel model(l);
  return engine::BuildTimedPath(
      t, [](const std::string&) { return Pose::Identity(); }, nullptr, model, l);
}

TEST(TaskTrajectory, RampsAtTheStartAndTheEndOfTheWholeSegment) {
  // 11 samples 0.1 m and 1 s apart: 0.1 m/s for D = 10 s; a = 0.05 m/s^2: ramp R = 2 s.
  // Rest to rest: D + R = 12 s; each sample at the trapezoid time of its constant-speed time.
  std::vector<double> xs;
  for (int k = 0; k <= 10; ++k) xs.push_back(0.1 * k);
  const engine::TimedPath p = Timed(Straight(xs, 1.0), Accelerated(1.0, 0.05));
  EXPECT_EQ(p.duration, S(12).ns());
  // Sample 1 (1 s at constant speed) lies in the ramp: u = 0.1 = (1/2)(1/(10*2)) t^2, t = 2 s.
  EXPECT_NEAR(static_cast<double>(p.arrive[1]) * 1e-9, 2.0, 1e-9);
  // Sample 5 in the cruise: 5 + R/2 = 6 s.
  EXPECT_NEAR(static_cast<double>(p.arrive[5]) * 1e-9, 6.0, 1e-9);
  // Without the limits: the demonstration's 10 s.
  EXPECT_EQ(Timed(Straight(xs, 1.0), Accelerated(1.0, 0.0)).duration, S(10).ns());
}

TEST(TaskTrajectory, ShortSegmentIsATriangleAndAToolCommandIsARest) {
  // 0.1 m in 1 s with a = 0.05: R = 2 s > D = 1 s: 2 sqrt(D R) = 2 sqrt(2) s.
  const engine::TimedPath p = Timed(Straight({0, 0.1}, 1.0), Accelerated(1.0, 0.05));
  EXPECT_EQ(p.duration, SimTime::Seconds(2.0 * std::sqrt(2.0)).ns());
  // Two such steps with a grasp (0.5 s) at the middle sample: two triangles and the dwell.
  RobotLimits l = Accelerated(1.0, 0.05);
  l.grasp_s = 0.5;
  const engine::TimedPath g = Timed(Straight({0, 0.1, 0.2}, 1.0, 1), l);
  const double tri = 2.0 * std::sqrt(2.0);
  EXPECT_NEAR(static_cast<double>(g.arrive[1]) * 1e-9, tri, 1e-9);
  EXPECT_NEAR(static_cast<double>(g.tools[0].at) * 1e-9, tri + 0.5, 1e-9);
  EXPECT_NEAR(static_cast<double>(g.duration) * 1e-9, 2 * tri + 0.5, 1e-8);
}

TEST(TaskTrajectory, AResumeFromRestPaysTheAccelerationAgain) {
  // The 12 s segment above, halted at 6.5 s (constant-speed time 5.5 s, x = 0.55 m) and resumed:
  // the rest (4.5 s at constant speed) is a new trapezoid, 4.5 + 2 = 6.5 s: 13 s in all.
  std::vector<double> xs;
  for (int k = 0; k <= 10; ++k) xs.push_back(0.1 * k);
  engine::TimedPath p = Timed(Straight(xs, 1.0), Accelerated(1.0, 0.05));
  const std::int64_t halt = S(6.5).ns();  // between samples 5 (6 s) and 6 (7 s)
  const Pose halted = p.PoseAt(halt);
  const std::vector<std::int64_t> before(p.arrive.begin(), p.arrive.begin() + 6);
  engine::RestartFromRest(p, halt);
  // A sample at the halted pose, the times before it unchanged.
  ASSERT_EQ(p.poses.size(), 12u);
  EXPECT_EQ(p.arrive[6], halt);
  EXPECT_NEAR(p.poses[6].position.x(), halted.position.x(), 1e-12);
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(p.arrive[k], before[k]);
  EXPECT_NEAR(p.PoseAt(halt).position.x(), halted.position.x(), 1e-12);
  // x = 0.55 m at 6.5 s (cruise); 4.5 s of constant-speed motion left: 6.5 + 4.5 + 2 = 13 s.
  EXPECT_NEAR(halted.position.x(), 0.55, 1e-9);
  EXPECT_NEAR(static_cast<double>(p.duration) * 1e-9, 13.0, 1e-8);
  // Times never decrease; a resume at a rest (the start) changes nothing.
  for (std::size_t k = 1; k < p.arrive.size(); ++k) EXPECT_LE(p.arrive[k - 1], p.arrive[k]);
  const std::int64_t d = p.duration;
  engine::RestartFromRest(p, halt);  // the robot is at rest there now
  EXPECT_EQ(p.duration, d);
  // Without the limits there is no law: nothing to do.
  engine::TimedPath flat = Timed(Straight(xs, 1.0), Accelerated(1.0, 0.0));
  engine::RestartFromRest(flat, halt);
  EXPECT_EQ(flat.duration, S(10).ns());
  EXPECT_EQ(flat.poses.size(), 11u);
}

// ---- the robot command follows the same law -------------------------------------------------

TEST(SwitchCommand, SamplesFollowTheFreeMoveLaw) {
  const RobotLimits l = Accelerated(0.1, 0.2);
  const StraightLineMotionModel model(l);
  const engine::ContextSwitchPlanner planner(model, l, /*trajectories=*/true);
  engine::SwitchRequest req;
  req.tcp = At(0);
  req.target = At(0.5);
  req.last_kind = MotionKind::kConnect;
  const engine::SwitchPlan plan = planner.Plan(req);
  EXPECT_EQ(plan.total(), S(5.5));
  ASSERT_GT(plan.samples.size(), 4u);  // ramps sampled
  const RestToRestLaw law = FreeMoveLaw(l, At(0), At(0.5));
  for (const auto& s : plan.samples) {
    EXPECT_NEAR(s.pose.position.x(), 0.5 * law.FractionAt(static_cast<double>(s.t_ns) * 1e-9),
                1e-9);
  }
  EXPECT_EQ(plan.samples.front().t_ns, 0);
  EXPECT_EQ(plan.samples.back().t_ns, plan.total().ns());
  // Without the limits: start and end only, as before.
  const StraightLineMotionModel flat_model(Accelerated(0.1, 0.0));
  const engine::ContextSwitchPlanner flat(flat_model, Accelerated(0.1, 0.0), true);
  EXPECT_EQ(flat.Plan(req).samples.size(), 2u);
}

// ---- the switch overhead on a hand-worked schedule ------------------------------------------

// `long` (priority 2) holds its cube from 0.5 s (grasp at sample 0) and moves it 0.1 m over 10 s;
// `urgent` (priority 1, 2 s, holds nothing) arrives at 4 s and preempts it (ps): the switch at
// 4 s deposits long's cube, the one after urgent regrasps it. With robot.switch_overhead_s: 0.5
// each of the two switches takes exactly 0.5 s more (the robot stops and settles before its
// moves), urgent starts 0.5 s later, long ends 1 s later; the moves themselves are unchanged.
RunResult RunOverhead(const std::string& extra_robot_keys) {
  std::string samples;
  for (int k = 0; k <= 10; ++k) {
    samples += "        - [" + std::to_string(k) + ", " + std::to_string(0.5 + 0.01 * k) +
               ", 0, 0.025, 1, 0, 0, 0, 1]\n";
  }
  samples += "      tools:\n        - {sample: 0, command: close, object: part}\n";
  TempDir dir;
  dir.Write("long.yaml", testing::PickBehavior("long", "red", samples));
  dir.Write("urgent.yaml", testing::PickBehavior("urgent", "blue",
                                                 R"(        - [0, 0.30, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [1, 0.31, 0.3, 0.025, 1, 0, 0, 0, 0]
        - [2, 0.32, 0.3, 0.025, 1, 0, 0, 0, 0]
)"));
  const std::string text =
      testing::RobotBlock("0.5, 0, 0.025") + extra_robot_keys +
      "deploy_areas:\n  - {id: deploy, pose: {position: [0.2, -0.3, 0.025]}, slots: 2, pitch_m: "
      "0.1}\nbehaviors:\n  - {file: long.yaml, priority: 2}\n  - {file: urgent.yaml, priority: "
      "1}\nobjects:\n"
      "  - {id: cube_red, type: cube, pose: {position: [0.5, 0, 0.025]}, features: {color: red}}\n"
      "  - {id: cube_blue, type: cube, pose: {position: [0.3, 0.3, 0.025]}, features: {color: "
      "blue}, arrival_s: 4}\nscheduler: ps\n";
  return RunScenario(LoadScenario(dir.Write("overhead.yaml", text)), /*trace=*/true);
}

SimTime TraceTime(const RunResult& r, const std::string& process, const std::string& event) {
  for (const auto& e : r.trace) {
    if (e.process == process && e.event == event) return e.time;
  }
  ADD_FAILURE() << "no " << event << " of " << process;
  return SimTime::Zero();
}

TEST(SwitchOverhead, EveryDepositOrRegraspSwitchTakesItMore) {
  const RunResult base = RunOverhead("");
  const RunResult with = RunOverhead("  switch_overhead_s: 0.5\n");
  ASSERT_EQ(base.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(with.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(base.switches.size(), 2u);
  ASSERT_EQ(with.switches.size(), 2u);
  // The switch to urgent at 4 s deposits; the one back to long regrasps.
  EXPECT_EQ(with.switches[0].time, S(4));
  EXPECT_GT(with.switches[0].deploy, SimTime::Zero());
  EXPECT_GT(with.switches[1].regrasp, SimTime::Zero());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(with.switches[i].deploy, base.switches[i].deploy);
    EXPECT_EQ(with.switches[i].regrasp, base.switches[i].regrasp);
    EXPECT_EQ(with.switches[i].restore, base.switches[i].restore);
  }
  EXPECT_EQ(with.switches[1].time, base.switches[1].time + S(0.5));
  EXPECT_EQ(TraceTime(with, "urgent#1", "transition_start"),
            TraceTime(base, "urgent#1", "transition_start") + S(0.5));
  EXPECT_EQ(ProcessNamed(with, "long#1").terminated,
            ProcessNamed(base, "long#1").terminated + S(1));
  // The trace shows it as part of the switch.
  int shown = 0;
  for (const auto& e : with.trace) {
    if (e.event == "switch") {
      EXPECT_NE(e.detail.find("overhead 0.500000000 s"), std::string::npos) << e.detail;
      ++shown;
    }
  }
  EXPECT_EQ(shown, 2);
}

TEST(SwitchOverhead, NotAddedToAConnectWithoutDepositOrRegrasp) {
  RobotLimits l;
  l.switch_overhead_s = 0.5;
  const StraightLineMotionModel model(l);
  const engine::ContextSwitchPlanner planner(model, l, /*trajectories=*/false);
  engine::SwitchRequest req;
  req.tcp = At(0);
  req.target = At(0.1);
  EXPECT_EQ(planner.Plan(req).overhead, SimTime::Zero());  // nothing deposited or regrasped
  req.regrasp = engine::SwitchRequest::Regrasp{1, "cube", At(0.2), Pose::Identity()};
  EXPECT_EQ(planner.Plan(req).overhead, S(0.5));
  EXPECT_EQ(planner.Plan(req).moves.front().start, S(0.5));
  req.last_kind = MotionKind::kConnect;  // a grasp back within one process: no switch
  EXPECT_EQ(planner.Plan(req).overhead, SimTime::Zero());
}

// ---- scenario keys --------------------------------------------------------------------------

TEST(RobotTimingKeys, ReadAndChecked) {
  TempDir dir;
  const std::string jobs = "jobs:\n  - {id: A, burst_s: 1}\n";
  const Scenario s =
      LoadScenario(dir.Write("a.yaml",
                             "robot:\n  linear_accel_m_per_s2: 0.5\n  angular_accel_rad_per_s2: 2\n"
                             "  switch_overhead_s: 0.25\n  joint_accel_rad_per_s2: [1, 2, 3]\n" +
                                 jobs));
  EXPECT_DOUBLE_EQ(s.limits.linear_accel_m_per_s2, 0.5);
  EXPECT_DOUBLE_EQ(s.limits.angular_accel_rad_per_s2, 2.0);
  EXPECT_DOUBLE_EQ(s.limits.switch_overhead_s, 0.25);
  EXPECT_EQ(s.limits.joint_accel_rad_per_s2, (std::vector<double>{1, 2, 3}));
  const Scenario one =
      LoadScenario(dir.Write("b.yaml", "robot:\n  joint_accel_rad_per_s2: 4\n" + jobs));
  EXPECT_EQ(one.limits.joint_accel_rad_per_s2, (std::vector<double>{4}));
  const Scenario none = LoadScenario(dir.Write("c.yaml", jobs));
  EXPECT_FALSE(none.limits.accelerated());
  EXPECT_EQ(none.limits.switch_overhead_s, 0.0);
  try {
    LoadScenario(dir.Write("d.yaml", "robot:\n  linear_accel_m_per_s2: -1\n" + jobs));
    ADD_FAILURE() << "a negative acceleration was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.linear_accel_m_per_s2"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.line(), 2);
  }
  EXPECT_THROW(
      LoadScenario(dir.Write("e.yaml", "robot:\n  joint_accel_rad_per_s2: [1, x]\n" + jobs)),
      InputError);
  EXPECT_THROW(LoadScenario(dir.Write("f.yaml", "robot:\n  switch_overhead_s: -2\n" + jobs)),
               InputError);
  EXPECT_THROW(
      LoadScenario(dir.Write("g.yaml", "robot:\n  angular_accel_rad_per_s2: 1e-9\n" + jobs)),
      InputError);
}

}  // namespace
}  // namespace robosched
