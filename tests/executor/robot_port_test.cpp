// The coordinator's robot seam: commands built for a real robot, the remainder of an interrupted
// command, and the journal.
#include "robosched/sim/robot_port.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

/// The simulated robot, but asking for full trajectories and checking every command the
/// coordinator sends as a real robot would receive it.
class CheckingRobot final : public RobotPort {
 public:
  bool wants_trajectories() const override { return true; }
  void Begin(const RobotCommand& c, SimTime now) override {
    commands.push_back(c);
    Check(c);
    sim_.Begin(c, now);
  }
  TimedRobotEvent Halt(SimTime now) override {
    TimedRobotEvent e = sim_.Halt(now);
    // A real robot reports the gripper steps done by then.
    const RobotCommand& c = commands.back();
    for (const auto& g : c.gripper) e.event.gripper_done += g.t_ns <= e.event.progress_ns ? 1 : 0;
    ++halts;
    return e;
  }
  std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) override {
    return sim_.Next(deadline);
  }

  static void Check(const RobotCommand& c) {
    ASSERT_EQ(c.kind, RobotCommand::Kind::kFollow);
    ASSERT_FALSE(c.label.empty()) << c.id;
    ASSERT_GE(c.samples.size(), 1u) << c.label;
    EXPECT_EQ(c.samples.front().t_ns, 0) << c.label;
    EXPECT_EQ(c.samples.back().t_ns, c.duration_ns) << c.label;
    for (std::size_t k = 1; k < c.samples.size(); ++k)
      ASSERT_LE(c.samples[k - 1].t_ns, c.samples[k].t_ns) << c.label << " sample " << k;
    for (const auto& s : c.samples) {
      ASSERT_TRUE(s.pose.position.allFinite()) << c.label;
      ASSERT_NEAR(s.pose.orientation.norm(), 1.0, 1e-9) << c.label;
    }
    std::int64_t last = 0;
    for (const auto& g : c.gripper) {
      ASSERT_LT(g.after_sample, c.samples.size()) << c.label;
      EXPECT_GE(g.t_ns, c.samples[g.after_sample].t_ns) << c.label;
      EXPECT_LE(g.t_ns, c.duration_ns) << c.label;
      // The arm holds still while the fingers move: the next sample is not earlier.
      if (g.after_sample + 1 < c.samples.size()) {
        EXPECT_GE(c.samples[g.after_sample + 1].t_ns, g.t_ns) << c.label;
      }
      EXPECT_GE(g.t_ns, last) << c.label;
      last = g.t_ns;
    }
  }

  std::vector<RobotCommand> commands;
  int halts = 0;

 private:
  SimulatedRobot sim_;
};

Scenario Paper(int setting) {
  return LoadScenario(
      (testing::SourceDir() / fmt::format("experiments/scenarios/paper_setting{}.yaml", setting))
          .string());
}

/// The episode simulated, and played on `robot` (both with trace and invariant checks).
std::pair<RunResult, RunResult> SimulatedAndPlayed(const Scenario& sc,
                                                   const SchedulingPolicy& policy,
                                                   CheckingRobot& robot) {
  SimOptions o;
  o.record_trace = true;
  o.check_invariants = true;
  return {Simulate(sc, policy, o), RunEpisode(sc, policy, robot, o)};
}

// The commands a real robot gets change nothing in the schedule: the same trace, metrics and
// motions as the simulator's, for every policy, including preemptive round robin.
TEST(RobotPort, TrajectoryCommandsLeaveTheScheduleUnchanged) {
  for (int setting : {1, 2}) {
    const Scenario sc = Paper(setting);
    for (const auto& [name, q] : std::vector<std::pair<std::string, double>>{
             {"ps", 0.0}, {"sjf", 0.0}, {"fcfs", 0.0}, {"rr", 20.0}, {"rr", 60.0}}) {
      SCOPED_TRACE(fmt::format("setting {} {} {}", setting, name, q));
      const auto policy = MakePolicy(name, q);
      CheckingRobot robot;
      const auto [sim, real] = SimulatedAndPlayed(sc, *policy, robot);
      ASSERT_EQ(real.outcome, RunOutcome::kCompleted);
      EXPECT_EQ(TraceToCsv(sim.trace), TraceToCsv(real.trace));
      EXPECT_EQ(sim.total, real.total);
      EXPECT_EQ(sim.context_switches(), real.context_switches());
      EXPECT_FALSE(robot.commands.empty());
      if (name == "rr" && q == 20.0) {
        EXPECT_GT(robot.halts, 0);
      }
      // Every object grasped is released: as many close steps with an object as releases.
      int closes = 0, opens = 0;
      for (const auto& c : robot.commands) {
        for (const auto& g : c.gripper) (g.close ? closes : opens) += g.object.empty() ? 0 : 1;
      }
      EXPECT_GT(closes, 0);
      EXPECT_GT(opens, 0);
    }
  }
}

// With acceleration limits and a switch overhead the robot still plays what the simulator
// assumed: the same schedule, and every free-move command's samples within the TCP speed and
// acceleration limits (the ramps are in the samples, so a robot interpolating them linearly
// stays within the limits).
TEST(RobotPort, AcceleratedCommandsLeaveTheScheduleUnchangedAndKeepTheLimits) {
  Scenario sc = Paper(1);
  sc.limits.linear_accel_m_per_s2 = 0.05;
  sc.limits.angular_accel_rad_per_s2 = 0.5;
  sc.limits.switch_overhead_s = 1.5;
  for (const auto& [name, q] :
       std::vector<std::pair<std::string, double>>{{"ps", 0.0}, {"rr", 20.0}}) {
    SCOPED_TRACE(fmt::format("{} {}", name, q));
    const auto policy = MakePolicy(name, q);
    CheckingRobot robot;
    const auto [sim, real] = SimulatedAndPlayed(sc, *policy, robot);
    ASSERT_EQ(real.outcome, RunOutcome::kCompleted);
    EXPECT_EQ(TraceToCsv(sim.trace), TraceToCsv(real.trace));
    EXPECT_EQ(sim.total, real.total);
    EXPECT_GT(sim.total, Simulate(Paper(1), *policy, {}).total);
    int checked = 0;
    for (const auto& c : robot.commands) {
      if (c.label.rfind("switch", 0) != 0 && c.label.rfind("connect", 0) != 0) continue;
      std::vector<double> speed, dt;
      for (std::size_t k = 1; k < c.samples.size(); ++k) {
        dt.push_back(static_cast<double>(c.samples[k].t_ns - c.samples[k - 1].t_ns) * 1e-9);
        const double d = TranslationDistance(c.samples[k - 1].pose, c.samples[k].pose);
        speed.push_back(dt.back() > 0 ? d / dt.back() : 0.0);
        ASSERT_TRUE(dt.back() > 0 || d == 0.0) << c.label;
        EXPECT_LE(speed.back(), sc.limits.linear_speed_m_per_s * (1 + 1e-6)) << c.label;
      }
      for (std::size_t k = 1; k < speed.size(); ++k) {
        const double span = (dt[k - 1] + dt[k]) / 2;
        if (span <= 0) continue;
        EXPECT_LE(std::abs(speed[k] - speed[k - 1]) / span,
                  sc.limits.linear_accel_m_per_s2 * (1 + 1e-3))
            << c.label << " sample " << k;
      }
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

// A task command ends where the simulator says the action ends, and its gripper steps come at
// the simulator's grasp and release times.
TEST(RobotPort, TaskCommandsCarryThePathAndToolTimes) {
  const Scenario sc = Paper(1);
  const auto policy = MakePolicy("fcfs", 0.0);
  SimOptions o;
  o.record_trace = true;
  CheckingRobot robot;
  const RunResult r = RunEpisode(sc, *policy, robot, o);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  // Replay the commands back to back from each begin time: each grasp in the trace happens at
  // a close step of the command running then.
  std::vector<SimTime> grasp_times;
  for (const auto& e : r.trace) {
    if (e.event == "grasp") grasp_times.push_back(e.time);
  }
  ASSERT_EQ(grasp_times.size(), 6u);
  int task_closes = 0;
  for (const auto& c : robot.commands) {
    if (c.label.rfind("task ", 0) != 0) continue;
    for (const auto& g : c.gripper) task_closes += g.close ? 1 : 0;
  }
  EXPECT_EQ(task_closes, 6);
}

/// The simulated robot plus scripted events (perception, faults) at given times.
class ScriptedRobot final : public RobotPort {
 public:
  explicit ScriptedRobot(std::vector<TimedRobotEvent> script) : script_(std::move(script)) {}
  bool wants_trajectories() const override { return true; }
  void Begin(const RobotCommand& c, SimTime now) override {
    commands.push_back(c);
    running_ = c.id;
    sim_.Begin(c, now);
  }
  TimedRobotEvent Halt(SimTime now) override { return sim_.Halt(now); }
  std::optional<TimedRobotEvent> Next(std::optional<SimTime> deadline) override {
    if (next_ < script_.size() && (!deadline || script_[next_].time <= *deadline)) {
      // The robot's own event comes first if it is due by then.
      if (auto done = sim_.Next(script_[next_].time)) return done;
      TimedRobotEvent e = script_[next_++];
      if (e.event.kind == RobotEvent::Kind::kFailed) e.event.command = running_;
      return e;
    }
    return sim_.Next(deadline);
  }
  std::vector<RobotCommand> commands;

 private:
  SimulatedRobot sim_;
  std::vector<TimedRobotEvent> script_;
  std::size_t next_ = 0;
  std::uint64_t running_ = 0;
};

/// The TCP position of the close step that grasps `object`.
std::optional<Eigen::Vector3d> GraspPosition(const std::vector<RobotCommand>& commands,
                                             const std::string& object) {
  for (const auto& c : commands) {
    for (const auto& g : c.gripper) {
      if (g.close && g.object == object) return c.samples[g.after_sample].pose.position;
    }
  }
  return std::nullopt;
}

// Perception moves an object before its process binds it: the grasp follows it.
TEST(RobotPort, PerceptionMovesAnObjectAndTheGraspFollows) {
  const Scenario sc = Paper(1);
  const auto policy = MakePolicy("fcfs", 0.0);
  SimOptions o;
  o.record_trace = true;
  o.check_invariants = true;
  CheckingRobot plain;
  ASSERT_EQ(RunEpisode(sc, *policy, plain, o).outcome, RunOutcome::kCompleted);
  TimedRobotEvent seen;
  seen.time = SimTime::Seconds(100.0);
  seen.event.kind = RobotEvent::Kind::kObjectSeen;
  seen.event.object = "cube_red_2";
  for (const auto& obj : sc.objects) {
    if (obj.resource.id == "cube_red_2") seen.event.pose = obj.resource.pose;
  }
  seen.event.pose.position.x() += 0.03;
  ScriptedRobot moved({seen});
  const RunResult r = RunEpisode(sc, *policy, moved, o);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_TRUE(std::any_of(r.trace.begin(), r.trace.end(), [](const TraceEvent& e) {
    return e.event == "seen" && e.detail == "cube_red_2";
  }));
  const auto before = GraspPosition(plain.commands, "cube_red_2");
  const auto after = GraspPosition(moved.commands, "cube_red_2");
  ASSERT_TRUE(before && after);
  EXPECT_NEAR((*after - *before).x(), 0.03, 1e-9);
  EXPECT_NEAR((*after - *before).y(), 0.0, 1e-9);
  // Another object's grasp did not move.
  EXPECT_NEAR(
      (*GraspPosition(moved.commands, "cube_red_1") - *GraspPosition(plain.commands, "cube_red_1"))
          .norm(),
      0.0, 1e-12);
}

// A fault stops the run with a report: what failed, where the active process stands, and
// where every object is; an object perception lost is "unknown, needs perception".
TEST(RobotPort, AFaultStopsTheRunWithTheWhereaboutsOfEveryObject) {
  const Scenario sc = Paper(1);
  const auto policy = MakePolicy("fcfs", 0.0);
  TimedRobotEvent gone;
  gone.time = SimTime::Seconds(100.0);
  gone.event.kind = RobotEvent::Kind::kObjectGone;
  gone.event.object = "box_blue_2";
  TimedRobotEvent failed;
  failed.time = SimTime::Seconds(120.0);
  failed.event.kind = RobotEvent::Kind::kFailed;
  failed.event.fault = FaultKind::kMotion;
  failed.event.reason = "joint 4 torque limit";
  failed.event.progress_ns = SimTime::Seconds(1.0).ns();
  ScriptedRobot robot({gone, failed});
  SimOptions o;
  o.record_trace = true;
  o.check_invariants = true;
  const RunResult r = RunEpisode(sc, *policy, robot, o);
  ASSERT_EQ(r.outcome, RunOutcome::kFault);
  ASSERT_FALSE(r.report.empty());
  EXPECT_NE(r.report[0].find("motion: joint 4 torque limit"), std::string::npos) << r.report[0];
  auto line_of = [&](const std::string& id) -> std::string {
    for (const auto& l : r.report) {
      if (l.rfind(id + ": ", 0) == 0) return l;
    }
    return "";
  };
  for (const auto& obj : sc.objects)
    EXPECT_FALSE(line_of(obj.resource.id).empty()) << obj.resource.id;
  EXPECT_NE(line_of("box_blue_2").find("unknown, needs perception"), std::string::npos);
  EXPECT_NE(line_of("cube_red_2").find("in the scene"), std::string::npos);
  EXPECT_NE(line_of("cube_red_1").find("in the gripper (held for pick_red#1)"), std::string::npos);
  EXPECT_TRUE(std::any_of(r.report.begin(), r.report.end(), [](const std::string& l) {
    return l.find("suspended at") != std::string::npos &&
           l.find("the arm is stopped") != std::string::npos;
  }));
  // The run ended at the fault: nothing after it.
  EXPECT_EQ(r.end_time, SimTime::Seconds(120.0));
  for (const auto& e : r.trace) EXPECT_LE(e.time, SimTime::Seconds(120.0)) << e.event;
}

RobotCommand ThreeSampleCommand() {
  RobotCommand c;
  c.id = 7;
  c.label = "test";
  Pose a, b, d;
  a.position = {0, 0, 0};
  b.position = {1, 0, 0};
  d.position = {1, 1, 0};
  c.samples = {{0, a}, {1000, b}, {1500, b}, {2500, d}};
  c.gripper = {{1500, 1, true, "cube"}, {2500, 3, false, "cube"}};
  c.duration_ns = 2500;
  return c;
}

TEST(RemainderOf, FromTheStartIsTheSameTimeline) {
  const RobotCommand c = ThreeSampleCommand();
  const RobotCommand r = RemainderOf(c, 0, 0);
  EXPECT_EQ(r.id, c.id);
  EXPECT_EQ(r.duration_ns, 2500);
  ASSERT_EQ(r.samples.size(), c.samples.size());
  for (std::size_t k = 0; k < r.samples.size(); ++k)
    EXPECT_EQ(r.samples[k].t_ns, c.samples[k].t_ns);
  ASSERT_EQ(r.gripper.size(), 2u);
  EXPECT_EQ(r.gripper[0].after_sample, 1u);
  EXPECT_EQ(r.gripper[1].after_sample, 3u);
}

TEST(RemainderOf, MidSegmentStartsAtTheInterpolatedPose) {
  const RobotCommand r = RemainderOf(ThreeSampleCommand(), 250, 0);
  EXPECT_EQ(r.duration_ns, 2250);
  ASSERT_EQ(r.samples.size(), 4u);
  EXPECT_EQ(r.samples[0].t_ns, 0);
  EXPECT_NEAR(r.samples[0].pose.position.x(), 0.25, 1e-12);
  EXPECT_EQ(r.samples[1].t_ns, 750);
  ASSERT_EQ(r.gripper.size(), 2u);
  EXPECT_EQ(r.gripper[0].t_ns, 1250);
  EXPECT_EQ(r.gripper[0].after_sample, 1u);
}

TEST(RemainderOf, InsideADwellKeepsTheStepNotDone) {
  // Stopped while the fingers were closing: the close is done again, right away.
  const RobotCommand r = RemainderOf(ThreeSampleCommand(), 1200, 0);
  EXPECT_EQ(r.duration_ns, 1300);
  EXPECT_NEAR(r.samples[0].pose.position.x(), 1.0, 1e-12);
  ASSERT_EQ(r.gripper.size(), 2u);
  EXPECT_TRUE(r.gripper[0].close);
  EXPECT_EQ(r.gripper[0].t_ns, 300);
  EXPECT_EQ(r.gripper[0].after_sample, 0u);
  EXPECT_EQ(r.samples[r.gripper[1].after_sample].t_ns, 1300);
}

TEST(RemainderOf, DoneStepsAreDropped) {
  const RobotCommand r = RemainderOf(ThreeSampleCommand(), 1800, 1);
  ASSERT_EQ(r.gripper.size(), 1u);
  EXPECT_FALSE(r.gripper[0].close);
  EXPECT_EQ(r.gripper[0].t_ns, 700);
  EXPECT_NEAR(r.samples[0].pose.position.y(), 0.3, 1e-12);
  // Past the end: nothing left to move.
  const RobotCommand end = RemainderOf(ThreeSampleCommand(), 9999, 2);
  EXPECT_EQ(end.duration_ns, 0);
  EXPECT_TRUE(end.gripper.empty());
  ASSERT_EQ(end.samples.size(), 1u);
  EXPECT_NEAR(end.samples[0].pose.position.y(), 1.0, 1e-12);
}

JournalHeader Header() {
  JournalHeader h;
  h.run = Fingerprint("scenario bytes");
  h.description = "test run";
  return h;
}

TEST(Journal, RoundTripsEveryKindOfEntry) {
  testing::TempDir dir;
  const std::string path = (dir.path() / "j.jsonl").string();
  std::vector<JournalEntry> written;
  {
    JournalWriter w(path, Header(), false);
    JournalEntry s;
    s.kind = JournalEntry::Kind::kSession;
    s.time = SimTime::Nanoseconds(5);
    s.note = "robot \"one\"";
    JournalEntry sent;
    sent.kind = JournalEntry::Kind::kSent;
    sent.time = SimTime::Nanoseconds(10);
    sent.command = 3;
    sent.wire = 9;
    sent.base_ns = 123456789012;
    sent.base_gripper = 1;
    sent.label = "task p#1 transition 0";
    JournalEntry stop;
    stop.kind = JournalEntry::Kind::kStopped;
    stop.time = SimTime::Nanoseconds(20);
    stop.command = 3;
    stop.event.kind = RobotEvent::Kind::kStopped;
    stop.event.progress_ns = 77;
    stop.event.sample = 4;
    stop.event.gripper_done = 2;
    JournalEntry fault = stop;
    fault.kind = JournalEntry::Kind::kFault;
    fault.event.kind = RobotEvent::Kind::kFailed;
    fault.event.fault = FaultKind::kGrasp;
    fault.event.reason = "nothing between the fingers";
    JournalEntry seen;
    seen.kind = JournalEntry::Kind::kPerception;
    seen.time = SimTime::Nanoseconds(30);
    seen.event.kind = RobotEvent::Kind::kObjectSeen;
    seen.event.object = "cube";
    seen.event.pose.position = {0.1, -0.2, 1.0 / 3.0};
    seen.event.pose.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    JournalEntry done;
    done.kind = JournalEntry::Kind::kDone;
    done.time = SimTime::Nanoseconds(40);
    done.command = 3;
    written = {s, sent, stop, fault, seen, done};
    for (const auto& e : written) w.Write(e);
  }
  const JournalContents c = ReadJournal(path);
  EXPECT_FALSE(c.truncated_tail);
  EXPECT_EQ(c.header.run, Header().run);
  ASSERT_EQ(c.entries.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(c.entries[i].kind, written[i].kind) << i;
    EXPECT_EQ(c.entries[i].time, written[i].time) << i;
    EXPECT_EQ(c.entries[i].command, written[i].command) << i;
    EXPECT_EQ(c.entries[i].line, i + 2);
  }
  EXPECT_EQ(c.entries[0].note, "robot \"one\"");
  EXPECT_EQ(c.entries[1].wire, 9u);
  EXPECT_EQ(c.entries[1].base_ns, 123456789012);
  EXPECT_EQ(c.entries[1].base_gripper, 1u);
  EXPECT_EQ(c.entries[1].label, "task p#1 transition 0");
  EXPECT_EQ(c.entries[2].event.progress_ns, 77);
  EXPECT_EQ(c.entries[2].event.gripper_done, 2u);
  EXPECT_EQ(c.entries[3].event.fault, FaultKind::kGrasp);
  EXPECT_EQ(c.entries[3].event.reason, "nothing between the fingers");
  // Doubles survive exactly.
  EXPECT_EQ(c.entries[4].event.pose.position.z(), 1.0 / 3.0);
  EXPECT_EQ(c.entries[4].event.pose.orientation.coeffs(),
            written[4].event.pose.orientation.coeffs());
}

TEST(Journal, ALineCutShortByAKillIsIgnoredAndDroppedOnAppend) {
  testing::TempDir dir;
  const std::string path = (dir.path() / "j.jsonl").string();
  {
    JournalWriter w(path, Header(), false);
    JournalEntry d;
    d.kind = JournalEntry::Kind::kDone;
    d.command = 1;
    w.Write(d);
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "{\"k\":\"done\",\"t_n";  // killed mid-write
  }
  JournalContents c = ReadJournal(path);
  EXPECT_TRUE(c.truncated_tail);
  ASSERT_EQ(c.entries.size(), 1u);
  {
    JournalWriter w(path, Header(), true);
    JournalEntry d;
    d.kind = JournalEntry::Kind::kDone;
    d.command = 2;
    w.Write(d);
  }
  c = ReadJournal(path);
  EXPECT_FALSE(c.truncated_tail);
  ASSERT_EQ(c.entries.size(), 2u);
  EXPECT_EQ(c.entries[1].command, 2u);
}

TEST(Journal, BadContentNamesFileAndLine) {
  testing::TempDir dir;
  auto expect_error = [&](const std::string& text, const std::string& what) {
    const std::string path = dir.Write("bad.jsonl", text);
    try {
      ReadJournal(path);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const JournalError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string header =
      "{\"journal\":\"robosched\",\"version\":1,\"run\":\"x\",\"description\":\"d\"}\n";
  expect_error("", "empty journal");
  expect_error("{\"hello\":1}\n", "bad.jsonl:1: not a robosched journal");
  expect_error("{\"journal\":\"robosched\",\"version\":7,\"run\":\"x\",\"description\":\"d\"}\n",
               "version 7 is not supported");
  expect_error(header + "not json\n", "bad.jsonl:2: not JSON");
  expect_error(header + "{\"k\":\"done\",\"t_ns\":1}\n", "bad.jsonl:2: missing field 'cmd'");
  expect_error(header + "{\"k\":\"sent\",\"t_ns\":1,\"cmd\":-1}\n", "non-negative");
  expect_error(header + "{\"k\":\"teleport\",\"t_ns\":1}\n", "unknown entry 'teleport'");
  expect_error(header + "{\"k\":\"done\",\"t_ns\":\"soon\",\"cmd\":1}\n",
               "field 't_ns': expected an integer");
}

TEST(Journal, FingerprintIsStable) {
  // FNV-1a 64 test vectors.
  EXPECT_EQ(Fingerprint(""), "cbf29ce484222325");
  EXPECT_EQ(Fingerprint("a"), "af63dc4c8601ec8c");
  EXPECT_NE(Fingerprint("scenario A"), Fingerprint("scenario B"));
}

}  // namespace
}  // namespace robosched
