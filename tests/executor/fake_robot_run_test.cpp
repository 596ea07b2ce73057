// The same coordinator on the fake robot over TCP: the events of simulation at 50x, faults at
// seeded random points with recovery through the journal.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "executor/gripper_steps.hpp"
#include "robosched/common/random.hpp"
#include "robosched/drivers/fake_robot.hpp"
#include "robosched/drivers/open_driver.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/realtime_robot.hpp"
#include "robosched/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using std::chrono::milliseconds;

Scenario Paper() {
  return LoadScenario(
      (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string());
}

struct Key {
  std::string process, event, detail;
  bool operator==(const Key&) const = default;
};

std::vector<Key> Keys(const std::vector<TraceEvent>& trace) {
  std::vector<Key> out;
  for (const auto& e : trace) out.push_back({e.process, e.event, e.detail});
  return out;
}

/// One run on `robot` through `spec`, continuing from `journal` if it has entries.
RunResult Execute(const Scenario& sc, const SchedulingPolicy& policy, const std::string& spec,
                  double time_scale, const std::string& journal_path,
                  std::vector<std::string>* notes = nullptr) {
  JournalHeader header;
  header.run = "test";
  header.description = "test";
  std::vector<JournalEntry> replay;
  const bool resume = !journal_path.empty() && std::filesystem::exists(journal_path);
  if (resume) replay = ReadJournal(journal_path).entries;
  std::unique_ptr<JournalWriter> journal;
  if (!journal_path.empty())
    journal = std::make_unique<JournalWriter>(journal_path, header, resume);
  auto driver = drivers::OpenDriver(spec);
  RealTimeOptions ro;
  ro.time_scale = time_scale;
  ro.answer_timeout = milliseconds(400);
  ro.connect_timeout = milliseconds(2000);
  ro.reconnect_delay = milliseconds(50);
  if (notes) ro.note = [notes](const std::string& s) { notes->push_back(s); };
  RealTimeRobot robot(*driver, ro, journal.get(), std::move(replay));
  SimOptions o;
  o.record_trace = true;
  o.check_invariants = true;  // throws InvariantViolation: fails the test
  RunResult r = RunEpisode(sc, policy, robot, o);
  EXPECT_EQ(robot.replay_left(), 0u);
  return r;
}

// The default scenario in simulation and on the fake robot at 50x: the same events in the same
// order (processes, transitions, grasps, context switches), times within 2 % of the run's
// length (wall-clock latency per command, scaled by 50, accumulates over ~60 commands).
TEST(FakeRobotRun, SameEventsAsSimulationAt50x) {
  const Scenario sc = Paper();
  const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
  SimOptions o;
  o.record_trace = true;
  const RunResult sim = Simulate(sc, *policy, o);
  drivers::FakeRobotOptions fo;
  fo.time_scale = 50.0;
  drivers::FakeRobot fake(fo);
  fake.Start();
  const RunResult real = Execute(sc, *policy, fake.spec(), 50.0, "");
  ASSERT_EQ(real.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(Keys(sim.trace).size(), Keys(real.trace).size());
  EXPECT_TRUE(Keys(sim.trace) == Keys(real.trace));
  const double tolerance = 0.02 * testing::TimingSlack() * sim.total.seconds();
  double worst = 0.0;
  for (std::size_t i = 0; i < sim.trace.size(); ++i) {
    const double d = real.trace[i].time.seconds() - sim.trace[i].time.seconds();
    worst = std::max(worst, std::abs(d));
    EXPECT_LE(std::abs(d), tolerance) << i << " " << sim.trace[i].event;
  }
  EXPECT_EQ(sim.context_switches(), real.context_switches());
  std::printf("largest time difference %.3f s of %.3f s\n", worst, sim.total.seconds());
}

/// Objects bound to two live processes at once (must never happen): from the trace's
/// "created" bindings and "terminated"/"failed" ends.
std::vector<std::string> DoubleHolds(const std::vector<TraceEvent>& trace) {
  std::map<std::string, std::string> holder;  // object -> process
  std::map<std::string, std::vector<std::string>> held_by;
  std::vector<std::string> out;
  for (const auto& e : trace) {
    if (e.event == "created") {
      std::stringstream ss(e.detail);
      std::string item;
      while (ss >> item) {
        const std::string obj = item.substr(item.find('=') + 1);
        if (holder.count(obj)) out.push_back(obj + " held by " + holder[obj] + " and " + e.process);
        holder[obj] = e.process;
        held_by[e.process].push_back(obj);
      }
    } else if (e.event == "terminated" || e.event == "failed") {
      for (const auto& obj : held_by[e.process]) holder.erase(obj);
    }
  }
  return out;
}

// Round robin on a robot far behind the coordinator's clock (5000x: each command's latency is
// seconds of schedule): the coordinator stops the robot before it decides on a context switch,
// so what it believes the gripper did is what the robot did.
TEST(FakeRobotRun, RoundRobinWithALaggingRobotDoesWhatTheTraceSays) {
  const Scenario sc = Paper();
  const auto policy = MakePolicy("rr", 20.0);
  testing::TempDir dir;
  drivers::FakeRobotOptions fo;
  fo.time_scale = 5000.0;
  fo.log_path = (dir.path() / "robot.jsonl").string();
  drivers::FakeRobot fake(fo);
  fake.Start();
  const RunResult r = Execute(sc, *policy, fake.spec(), 5000.0, "");
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
  EXPECT_GT(r.context_switches(), 20);
  EXPECT_EQ(testing::RobotSteps(fo.log_path), testing::TraceSteps(r.trace));
}

struct FaultCase {
  FaultKind kind;
  std::string scheduler;
  double quantum;
};

// Each fault kind at a seeded random robot time, under a non-preemptive and a round-robin
// schedule: every run either completes, or stops with a report that places every object (and
// then continues from the journal), the invariants hold after every event, no object is bound
// to two processes, and every gripper step is done exactly once on the robot.
TEST(FakeRobotRun, FaultsAtRandomPointsAreRecovered) {
  const Scenario sc = Paper();
  Random rng(20261214);
  std::vector<FaultCase> cases;
  for (FaultKind k : {FaultKind::kDisconnect, FaultKind::kTimeout, FaultKind::kMotion,
                      FaultKind::kGrasp, FaultKind::kEStop}) {
    cases.push_back({k, "fcfs", 0.0});
    cases.push_back({k, "rr", 40.0});
  }
  testing::TempDir dir;
  int stopped_runs = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const FaultCase& fc = cases[i];
    const double at_s = rng.Uniform(20.0, 920.0);
    SCOPED_TRACE(
        fmt::format("{} at {:.1f} s, {} {}", ToString(fc.kind), at_s, fc.scheduler, fc.quantum));
    const auto policy = MakePolicy(fc.scheduler, fc.quantum);
    drivers::FakeRobotOptions fo;
    fo.time_scale = 1000.0;
    fo.faults = {{fc.kind, SimTime::Seconds(at_s).ns()}};
    fo.log_path = (dir.path() / fmt::format("robot{}.jsonl", i)).string();
    drivers::FakeRobot fake(fo);
    fake.Start();
    const std::string journal = (dir.path() / fmt::format("journal{}.jsonl", i)).string();
    RunResult r;
    std::vector<TraceEvent> trace;
    int runs = 0;
    for (; runs < 4; ++runs) {
      r = Execute(sc, *policy, fake.spec(), 1000.0, journal);
      if (r.outcome != RunOutcome::kFault) break;
      ++stopped_runs;
      // The report places every object of the world: scene, gripper, deploy slot or unknown.
      for (const auto& o : sc.objects) {
        const bool placed = std::any_of(r.report.begin(), r.report.end(), [&](const auto& l) {
          return l.rfind(o.resource.id + ": ", 0) == 0;
        });
        EXPECT_TRUE(placed) << o.resource.id << " is not accounted for";
      }
      EXPECT_NE(r.report.front().find(ToString(fc.kind)), std::string::npos) << r.report.front();
    }
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted) << fmt::format("{}", fmt::join(r.report, "\n"));
    EXPECT_LE(runs, 1) << "one restart continues the run";
    // The last run replayed the earlier ones: its trace is the whole run's.
    EXPECT_TRUE(DoubleHolds(r.trace).empty())
        << fmt::format("{}", fmt::join(DoubleHolds(r.trace), "; "));
    for (const auto& p : r.processes) EXPECT_TRUE(p.finished) << p.process;

    // Exactly once on the robot: every grasp, release, deposit and regrasp of the run (the
    // final run's trace covers the replayed ones too) is one successful gripper step.
    const auto expected = testing::TraceSteps(r.trace);
    EXPECT_EQ(expected.size(), 12u);
    EXPECT_EQ(testing::RobotSteps(fo.log_path), expected);
  }
  // Motion, grasp and e-stop faults stop the run (disconnects and timeouts are ridden out),
  // unless the random point fell after the last motion or grasp.
  EXPECT_GE(stopped_runs, 3);
}

}  // namespace
}  // namespace robosched
