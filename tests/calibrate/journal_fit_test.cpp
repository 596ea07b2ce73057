// Fitting the robot's timing from executor journals: `robosched execute` against a fake robot
// with a hidden time model (its own speeds and gripper times per motion kind, plus noise),
// journaled, then fitted: every identified parameter within a few sigma of the hidden value,
// the CLI deterministic, bad and foreign journals refused with file and line.
#include "robosched/calibrate/journal_fit.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <thread>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/fake_robot.hpp"
#include "robosched/drivers/open_driver.hpp"
#include "robosched/scheduler/policy.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

std::string Paper() {
  return (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
}

/// The hidden model: paper_setting1 says 0.01 m/s, 2 s grasp and release. The robot's free
/// moves are faster, its task moves slower (a task move never beats its commanded time, so a
/// faster task speed could not be seen), every kind's gripper times its own.
const std::map<std::string, double>& Hidden() {
  static const std::map<std::string, double> m = {{"task.linear_speed_m_per_s", 0.008},
                                                  {"connect.linear_speed_m_per_s", 0.012},
                                                  {"deploy.linear_speed_m_per_s", 0.013},
                                                  {"regrasp.linear_speed_m_per_s", 0.0125},
                                                  {"restore.linear_speed_m_per_s", 0.014},
                                                  {"task.grasp_s", 2.5},
                                                  {"task.release_s", 1.5},
                                                  {"regrasp.grasp_s", 3.0},
                                                  {"deploy.release_s", 1.2}};
  return m;
}

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Cli(const std::filesystem::path& dir, const std::string& args) {
  const auto out = dir / "cli.out";
  const auto err = dir / "cli.err";
  const std::string cmd =
      fmt::format("{} {} > {} 2> {}", ROBOSCHED_CLI, args, out.string(), err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadText(out),
          testing::ReadText(err)};
}

/// The two journaled runs: first come first served (whole task commands: the task's grasps and
/// releases) and round robin (many context switches: deposits and regrasps). Time scales: the
/// wall clock's latency per command (encoding, sending and decoding its samples: about 1 % of a
/// long task command at 200x, which biases the task speed low) grows with the scale.
struct JournaledRun {
  const char* scheduler;
  double quantum, time_scale;
  std::uint64_t seed;
};
constexpr JournaledRun kRuns[] = {{"fcfs", 1.0, 100.0, 7}, {"rr", 20.0, 400.0, 8}};

/// The runs on a fake robot each (in-process, its port), journaled once for every test.
class JournalFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    for (std::size_t i = 0; i < std::size(kRuns); ++i) {
      const JournaledRun& run = kRuns[i];
      // Slower under the sanitizers: the wall clock's latency per command is what biases the fit.
      const double time_scale = run.time_scale / testing::TimingSlack();
      drivers::FakeRobotOptions fo;
      fo.time_scale = time_scale;
      drivers::ApplyTimeSetting(fo.time_model, "all.angular_speed_rad_per_s=0.5");
      for (const auto& [key, value] : Hidden())
        drivers::ApplyTimeSetting(fo.time_model, fmt::format("{}={}", key, value));
      fo.time_model.noise = 0.02;
      fo.time_model.seed = run.seed;
      drivers::FakeRobot robot(fo);
      robot.Start();
      const CliRun r =
          Cli(dir_->path(), fmt::format("execute {} --driver {} --scheduler {} --quantum {} "
                                        "--time-scale {} --motion line --quiet --journal {}",
                                        Paper(), robot.spec(), run.scheduler, run.quantum,
                                        time_scale, Journal(i)));
      if (r.code != 0) {
        code_ = r.code;
        err_ = r.err;
        return;
      }
    }
    code_ = 0;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(code_, 0) << err_; }
  static std::string Journal(std::size_t i = 0) {
    return (dir_->path() / fmt::format("{}.jsonl", kRuns[i].scheduler)).string();
  }
  static std::string Journals() {
    return fmt::format("--journal {} --journal {}", Journal(0), Journal(1));
  }
  static std::filesystem::path Dir() { return dir_->path(); }

  static inline testing::TempDir* dir_ = nullptr;
  static inline int code_ = -1;
  static inline std::string err_;
};

/// Replays each (run index, journal path) and fits them together.
calibrate::JournalFitResult FitPaperJournals(
    const std::vector<std::pair<std::size_t, std::string>>& journals,
    std::vector<calibrate::JournalCommand>* out = nullptr) {
  std::vector<calibrate::JournalCommand> commands;
  Scenario sc;
  for (const auto& [i, path] : journals) {
    sc = LoadScenario(Paper());
    sc.scheduler = kRuns[i].scheduler;
    sc.quantum_s = kRuns[i].quantum;
    const auto policy = MakePolicy(sc.scheduler, sc.quantum_s);
    for (auto& c : calibrate::ReplayJournal(sc, *policy, nullptr, path)) commands.push_back(c);
  }
  calibrate::JournalFitOptions o;
  o.fit = {"robot.linear_speed_m_per_s", "robot.grasp_s", "robot.release_s", "latency_s"};
  auto r = calibrate::FitJournalTiming(commands, sc.limits, o);
  if (out) *out = std::move(commands);
  return r;
}

// Every identified per-kind parameter within 4 sigma of the hidden value (about 1 in 16000 for
// a normal error; the noise is 2 % per piece and the wall clock adds the link's latency, which
// latency_s absorbs) plus a 1 % floor for the wall clock, and every parameter the hidden model
// sets is identified.
TEST_F(JournalFit, RecoversTheHiddenTimeModelWithinItsUncertainty) {
  std::vector<calibrate::JournalCommand> commands;
  const auto r = FitPaperJournals({{0, Journal(0)}, {1, Journal(1)}}, &commands);
  EXPECT_GT(r.used, 100);
  EXPECT_LT(r.outliers, r.used / 10);
  EXPECT_GT(r.stopped, 0) << "round robin halts task commands; they are left out";
  EXPECT_EQ(r.used + r.stopped + r.faulted + r.resent + r.unfinished + r.outliers,
            static_cast<int>(commands.size()));
  std::map<std::string, calibrate::FittedParameter> fitted;
  for (const auto& p : r.per_kind) fitted[p.name] = p;
  for (const auto& [name, hidden] : Hidden()) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fitted.count(name));
    const auto& p = fitted[name];
    ASSERT_TRUE(p.identified);
    EXPECT_GT(p.sigma, 0.0);
    // Plus 1 % of the value: the fake robot plays on the wall clock at 100x, and decoding a
    // command's samples takes wall time (growing with their number, longer on a loaded
    // machine) that no parameter models; it biases the task speed by up to ~0.5 % (-4.4 sigma
    // seen at load average 14). The scenario's own values are 20-100 % away.
    EXPECT_LE(std::abs(p.value - hidden), 4.0 * p.sigma + 0.01 * hidden)
        << fmt::format("fitted {} +- {}, hidden {}", p.value, p.sigma, hidden);
    // Deposits and regrasps mostly come in the same switch command: only their sum is well
    // determined (the report says how well each is).
    if (name != "deploy.release_s" && name != "regrasp.grasp_s") {
      EXPECT_LT(p.sigma, 0.25 * hidden) << "the fit says something";
    }
    std::printf("%-30s hidden %-8g fitted %-10.6g +- %-10.3g (%+.2f sigma)\n", name.c_str(), hidden,
                p.value, p.sigma, (p.value - hidden) / p.sigma);
  }
  // Kinds of their own explain the durations better than one value for all kinds.
  EXPECT_LT(r.rms_per_kind_s, r.rms_pooled_s);
  std::vector<std::string> kinds;
  for (const auto& k : r.kinds) kinds.push_back(k.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"task", "connect", "deploy", "regrasp", "restore"}));
  std::printf("rms residual %.3f s per kind, %.3f s pooled; %d used, %d stopped\n",
              r.rms_per_kind_s, r.rms_pooled_s, r.used, r.stopped);
}

// Same journal, same bytes: the calibrated scenario and the report, twice; the scenario loads
// and carries the pooled fit.
TEST_F(JournalFit, CliWritesTheSameBytesEveryTime) {
  std::string yaml[2], report[2];
  for (int i = 0; i < 2; ++i) {
    const auto out = Dir() / fmt::format("cal{}.yaml", i);
    const auto rep = Dir() / fmt::format("cal{}.json", i);
    const CliRun r = Cli(Dir(), fmt::format("calibrate-journal {} {} --fit "
                                            "robot.linear_speed_m_per_s,robot.grasp_s,"
                                            "robot.release_s,latency_s -o {} --report {}",
                                            Paper(), Journals(), out.string(), rep.string()));
    ASSERT_EQ(r.code, 0) << r.err;
    yaml[i] = testing::ReadText(out);
    report[i] = testing::ReadText(rep);
  }
  EXPECT_EQ(yaml[0], yaml[1]);
  EXPECT_EQ(report[0], report[1]);
  EXPECT_NE(report[0].find("\"residual_per_command\""), std::string::npos);
  EXPECT_NE(report[0].find("\"regrasp.grasp_s\""), std::string::npos);
  // The calibrated copy's relative paths resolve against its own directory: beside a link to
  // the demonstrations, as beside the input.
  std::filesystem::create_directories(Dir() / "scenarios");
  std::filesystem::create_directory_symlink(testing::SourceDir() / "experiments/demos",
                                            Dir() / "demos");
  const auto copy = Dir() / "scenarios/calibrated.yaml";
  std::ofstream(copy) << yaml[0];
  const Scenario cal = LoadScenario(copy.string());
  const auto r = FitPaperJournals({{0, Journal(0)}, {1, Journal(1)}});
  for (const auto& p : r.pooled) {
    if (p.name == "robot.linear_speed_m_per_s") {
      EXPECT_NEAR(cal.limits.linear_speed_m_per_s, p.value, 1e-5 * p.value);
    }
    if (p.name == "robot.grasp_s") {
      EXPECT_NEAR(cal.limits.grasp_s, p.value, 1e-5 * p.value);
    }
  }
  EXPECT_NE(cal.limits.linear_speed_m_per_s, LoadScenario(Paper()).limits.linear_speed_m_per_s);
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream ss(testing::ReadText(path));
  std::string line;
  while (std::getline(ss, line)) out.push_back(line);
  return out;
}

void WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream f(path);
  for (const auto& l : lines) f << l << '\n';
}

// Garbled, foreign and diverging journals are refused with exit code 2, naming the file and
// the line.
TEST_F(JournalFit, BadJournalsAreRefusedWithFileAndLine) {
  const auto lines = Lines(Journal(1));
  ASSERT_GT(lines.size(), 10u);
  const std::string fit = "--fit robot.grasp_s -o " + (Dir() / "x.yaml").string();
  {  // not JSON on line 5
    auto l = lines;
    l[4] = "{\"k\": \"done\", ";
    const std::string bad = (Dir() / "garbled.jsonl").string();
    WriteLines(bad, l);
    const CliRun r =
        Cli(Dir(), fmt::format("calibrate-journal {} --journal {} {}", Paper(), bad, fit));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find(bad + ":5: not JSON"), std::string::npos) << r.err;
  }
  {  // a journal of another run: other options in the header
    auto l = lines;
    const auto at = l[0].find("\"run\":\"");
    ASSERT_NE(at, std::string::npos) << l[0];
    l[0][at + 7] = l[0][at + 7] == '0' ? '1' : '0';
    const std::string bad = (Dir() / "foreign.jsonl").string();
    WriteLines(bad, l);
    const CliRun r =
        Cli(Dir(), fmt::format("calibrate-journal {} --journal {} {}", Paper(), bad, fit));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find(bad + ":1: the journal belongs to another run"), std::string::npos)
        << r.err;
  }
  {  // the library: a done removed, the replay goes differently
    auto l = lines;
    std::size_t removed = 0;
    for (std::size_t i = 1; i < l.size(); ++i) {
      if (l[i].find("\"k\":\"done\"") != std::string::npos) {
        removed = i;
        break;
      }
    }
    ASSERT_GT(removed, 0u);
    l.erase(l.begin() + static_cast<std::ptrdiff_t>(removed));
    const std::string bad = (Dir() / "diverged.jsonl").string();
    WriteLines(bad, l);
    try {
      FitPaperJournals({{1, bad}});
      ADD_FAILURE() << "a diverging journal was accepted";
    } catch (const JournalError& e) {
      EXPECT_NE(std::string(e.what()).find(bad + ": journal line "), std::string::npos) << e.what();
    }
  }
  {  // an unknown parameter
    const CliRun r =
        Cli(Dir(), fmt::format("calibrate-journal {} --journal {} --fit robot.speed -o {}", Paper(),
                               Journal(), (Dir() / "x.yaml").string()));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("unknown parameter 'robot.speed'"), std::string::npos) << r.err;
  }
}

// The robot's pieces of a switch command: a deploy move and its release, a regrasp move and its
// grasp, the restore; the time model times them per kind, and a disabled model keeps the
// commanded time.
TEST(FakeRobotTimeModel, SplitsASwitchIntoKindsAndTimesThem) {
  RobotCommand c;
  c.id = 1;
  c.label = "switch a -> b";
  Pose p0 = Pose::Identity(), p1 = Pose::Identity(), p2 = Pose::Identity(), p3 = Pose::Identity();
  p1.position = {0.1, 0, 0};
  p2.position = {0.1, 0.2, 0};
  p3.position = {0.1, 0.2, 0.3};
  c.samples = {{0, p0}, {10, p1}, {12, p1}, {32, p2}, {35, p2}, {65, p3}};
  c.gripper = {{12, 1, false, "x"}, {35, 3, true, "y"}};
  c.duration_ns = 65;
  const auto pieces = drivers::CommandPieces(c);
  std::vector<std::pair<drivers::CommandPiece::Type, MotionKind>> kinds;
  double moved = 0.0;
  for (const auto& p : pieces) {
    if (p.type == drivers::CommandPiece::Type::kMove && p.distance_m == 0.0) continue;
    kinds.emplace_back(p.type, p.kind);
    moved += p.distance_m;
  }
  using T = drivers::CommandPiece::Type;
  const std::vector<std::pair<T, MotionKind>> want = {
      {T::kMove, MotionKind::kDeploy},  {T::kOpen, MotionKind::kDeploy},
      {T::kMove, MotionKind::kRegrasp}, {T::kClose, MotionKind::kRegrasp},
      {T::kMove, MotionKind::kRestore}, {T::kHold, MotionKind::kTask}};
  EXPECT_EQ(kinds, want);
  EXPECT_NEAR(moved, 0.6, 1e-12);
  drivers::FakeTimeModel m;
  EXPECT_DOUBLE_EQ(drivers::PieceSeconds(pieces[0], m), 10e-9);
  drivers::ApplyTimeSetting(m, "deploy.linear_speed_m_per_s=0.05");
  drivers::ApplyTimeSetting(m, "regrasp.grasp_s=1.5");
  EXPECT_DOUBLE_EQ(drivers::PieceSeconds(pieces[0], m), 0.1 / 0.05);
  EXPECT_DOUBLE_EQ(drivers::PieceSeconds(pieces[4], m), 1.5);
  EXPECT_THROW(drivers::ApplyTimeSetting(m, "deploy.speed=1"), std::invalid_argument);
  EXPECT_THROW(drivers::ApplyTimeSetting(m, "teleport.grasp_s=1"), std::invalid_argument);
  EXPECT_THROW(drivers::ApplyTimeSetting(m, "task.grasp_s=-1"), std::invalid_argument);
  // Acceleration: a rest-to-rest trapezoid, a triangle when the move is short.
  drivers::KindTiming t;
  t.linear_speed_m_per_s = 0.1;
  t.linear_accel_m_per_s2 = 0.5;
  EXPECT_DOUBLE_EQ(drivers::MoveSeconds(0.1, 0.0, 0.0, t), 0.1 / 0.1 + 0.1 / 0.5);
  EXPECT_DOUBLE_EQ(drivers::MoveSeconds(0.01, 0.0, 0.0, t), 2.0 * std::sqrt(0.01 / 0.5));
  EXPECT_DOUBLE_EQ(drivers::MoveSeconds(0.01, 0.0, 3.0, t), 3.0);
}

// On the wire: a task command 10x slower than commanded (its moves at 0.01 m/s) takes the
// robot's own time, and a stop halfway reports where the arm is on the command's time line.
TEST(FakeRobotTimeModel, PlaysAtItsOwnSpeedAndReportsOnTheCommandsTimeLine) {
  using drivers::testing::Follow;
  using drivers::testing::PollUntil;
  using drivers::testing::Stop;
  drivers::FakeRobotOptions fo;
  fo.time_scale = 10.0;
  drivers::ApplyTimeSetting(fo.time_model, "task.linear_speed_m_per_s=0.01");
  drivers::FakeRobot robot(fo);
  robot.Start();
  auto d = drivers::OpenDriver(robot.spec());
  d->Connect(std::chrono::milliseconds(2000));
  // Three samples 0.1 s apart, ~0.0104 m apart: 1.04 s each at 0.01 m/s, 209 ms of wall time.
  RobotCommand c = Follow(1, 0.2, 3);
  c.label = "task p transition 0";
  const double step = TranslationDistance(c.samples[0].pose, c.samples[1].pose) / 0.01;
  d->Send(c);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(step * 100)));
  d->Send(Stop(1));
  const auto stopped = PollUntil(*d, RobotEvent::Kind::kStopped);
  ASSERT_TRUE(stopped.has_value());
  // Halfway through its own time: about halfway through the command's 0.2 s.
  EXPECT_GT(stopped->progress_ns, 60'000'000);
  EXPECT_LT(stopped->progress_ns, 160'000'000);
  RobotCommand c2 = Follow(2, 0.2, 3);
  c2.label = "task p transition 1";
  const auto t0 = std::chrono::steady_clock::now();
  d->Send(c2);
  const auto done = PollUntil(*d, RobotEvent::Kind::kDone);
  ASSERT_TRUE(done.has_value());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(wall, 2.0 * step / fo.time_scale) << "commanded: 0.02 s of wall time";
  EXPECT_EQ(done->progress_ns, c2.duration_ns);
  d->Close();
}

}  // namespace
}  // namespace robosched
