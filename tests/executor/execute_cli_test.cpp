// `robosched execute` and `robosched fake-robot` as processes: refusing unvalidated schedules,
// bad input, a robosched killed with SIGKILL mid-run that continues from its journal with
// every action done exactly once and leaves its trace, and hostile robots that end the run
// with exit code 4 in bounded time.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "drivers/driver_test_support.hpp"
#include "executor/gripper_steps.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

std::string Paper() {
  return (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
}

CliRun Cli(const testing::TempDir& dir, const std::string& args) {
  const auto out = dir.path() / "cli.out";
  const auto err = dir.path() / "cli.err";
  const std::string cmd =
      fmt::format("{} {} > {} 2> {}", ROBOSCHED_CLI, args, out.string(), err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, testing::ReadText(out),
          testing::ReadText(err)};
}

/// Starts `robosched ARGS` in the background; returns its pid.
pid_t Spawn(const std::string& args, const std::string& out, const std::string& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = fmt::format("exec {} {} > {} 2> {}", ROBOSCHED_CLI, args, out, err);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int Reap(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

/// A fake robot process; its port from the first line of its output.
class FakeRobotProcess {
 public:
  FakeRobotProcess(const testing::TempDir& dir, const std::string& args) {
    const std::string out = (dir.path() / "robot.out").string();
    pid_ =
        Spawn("fake-robot --listen 127.0.0.1:0 " + args, out, (dir.path() / "robot.err").string());
    for (int i = 0; i < 200 && port_.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
      const std::string text = testing::ReadText(out);
      const auto colon = text.rfind(':', text.find('\n'));
      if (text.find('\n') != std::string::npos && colon != std::string::npos)
        port_ = text.substr(colon + 1, text.find('\n') - colon - 1);
    }
  }
  ~FakeRobotProcess() {
    ::kill(pid_, SIGTERM);
    Reap(pid_);
  }
  std::string spec() const { return "tcp://127.0.0.1:" + port_; }
  bool up() const { return !port_.empty(); }

 private:
  pid_t pid_ = -1;
  std::string port_;
};

/// The events of a trace CSV (time_s,process,behavior,event,detail); only event and detail.
std::vector<TraceEvent> ReadTrace(const std::string& csv) {
  std::vector<TraceEvent> out;
  std::stringstream ss(testing::ReadText(csv));
  std::string line;
  std::getline(ss, line);
  while (std::getline(ss, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string item;
    for (int i = 0; i < 4 && std::getline(ls, item, ','); ++i) f.push_back(item);
    std::getline(ls, item);
    if (f.size() < 4) continue;
    TraceEvent e;
    e.event = f[3];
    e.detail = item;
    out.push_back(std::move(e));
  }
  return out;
}

TEST(ExecuteCli, HelpNamesDriverJournalAndExitCodes) {
  testing::TempDir dir;
  const CliRun r = Cli(dir, "execute --help");
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"--driver", "tcp://HOST:PORT", "plugin:PATH.so", "--journal",
                        "--time-scale", "--force", "--trace", "Exit code"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

// Validation first: a schedule that fails it moves nothing.
TEST(ExecuteCli, RefusesAScheduleThatFailsValidation) {
  testing::TempDir dir;
  FakeRobotProcess robot(dir, "--time-scale 500 --log " + (dir.path() / "robot.log").string());
  ASSERT_TRUE(robot.up());
  const Scenario sc = LoadScenario(Paper());
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
  for (const auto& o : sc.objects) {
    if (o.resource.id == "cube_red_1") at = o.resource.pose.position;
  }
  const std::string cage = fmt::format("{},{},{},0.16,0.16,0.16", at.x(), at.y(), at.z());
  const CliRun r = Cli(dir, fmt::format("execute {} --driver {} --time-scale 500 --add-obstacle {}",
                                        Paper(), robot.spec(), cage));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("refusing to execute"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FAILED"), std::string::npos) << r.err;
  EXPECT_TRUE(testing::RobotSteps((dir.path() / "robot.log").string()).empty());
  EXPECT_EQ(testing::ReadText(dir.path() / "robot.log").find("motion"), std::string::npos);
}

TEST(ExecuteCli, BadInputIsAClearError) {
  testing::TempDir dir;
  CliRun r = Cli(dir, fmt::format("execute {} --driver udp://1.2.3.4:5", Paper()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("tcp://"), std::string::npos) << r.err;
  r = Cli(dir, fmt::format("execute {} --driver plugin:/no/such/driver.so", Paper()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("/no/such/driver.so"), std::string::npos) << r.err;
  // Nobody listens there: bounded attempts, then a clear error.
  r = Cli(dir, fmt::format("execute {} --driver tcp://127.0.0.1:1 --reconnect 1 "
                           "--reconnect-delay 0.01 --connect-timeout 0.5",
                           Paper()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot reach the robot"), std::string::npos) << r.err;
  // A journal of another run is not replayed.
  const std::string journal = dir.Write(
      "other.jsonl",
      "{\"journal\":\"robosched\",\"version\":1,\"run\":\"0000\",\"description\":\"another\"}\n");
  r = Cli(dir, fmt::format("execute {} --driver tcp://127.0.0.1:1 --journal {}", Paper(), journal));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("belongs to another run"), std::string::npos) << r.err;
  const std::string garbage = dir.Write("garbage.jsonl", "this is not a journal\n");
  r = Cli(dir, fmt::format("execute {} --driver tcp://127.0.0.1:1 --journal {}", Paper(), garbage));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("garbage.jsonl:1"), std::string::npos) << r.err;
}

// robosched killed with SIGKILL in the middle of the run; the same command again continues
// from the journal and completes, and the robot did every gripper action exactly once.
TEST(ExecuteCli, KilledMidRunContinuesFromTheJournalExactlyOnce) {
  testing::TempDir dir;
  const std::string log = (dir.path() / "robot.log").string();
  FakeRobotProcess robot(dir, "--time-scale 400 --log " + log);
  ASSERT_TRUE(robot.up());
  const std::string journal = (dir.path() / "run.jsonl").string();
  const std::string trace = (dir.path() / "trace.csv").string();
  const std::string args =
      fmt::format("execute {} --driver {} --time-scale 400 --motion line --journal {} --trace {}",
                  Paper(), robot.spec(), journal, trace);
  const pid_t first =
      Spawn(args, (dir.path() / "first.out").string(), (dir.path() / "first.err").string());
  // Wait until the robot has done a few grasps, then kill robosched outright.
  const int polls = static_cast<int>(400 * testing::TimingSlack());  // 4 s, slower under sanitizers
  for (int i = 0; i < polls; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    int grasps = 0;
    for (const auto& [k, n] : testing::RobotSteps(log)) grasps += k.second ? n : 0;
    if (grasps >= 2) break;
  }
  ::kill(first, SIGKILL);
  Reap(first);
  const auto before = testing::RobotSteps(log);
  int done_before = 0;
  for (const auto& [k, n] : before) done_before += n;
  ASSERT_GT(done_before, 0) << "the run had not started";
  ASSERT_LT(done_before, 12) << "the run ended before it was killed";

  const CliRun r = Cli(dir, args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("continuing from"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("outcome completed"), std::string::npos) << r.out;
  const auto steps = testing::RobotSteps(log);
  EXPECT_EQ(steps, testing::TraceSteps(ReadTrace(trace)));
  for (const auto& [k, n] : steps) EXPECT_EQ(n, 1) << k.first << (k.second ? " close" : " open");
  EXPECT_EQ(steps.size(), 12u);  // six objects, each grasped and released once
}

/// The lines of a file, each with its '\n' (a last line without one is kept as it is).
std::vector<std::string> RawLines(const std::string& path) {
  const std::string text = testing::ReadText(path);
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const auto nl = text.find('\n', at);
    const auto end = nl == std::string::npos ? text.size() : nl + 1;
    out.push_back(text.substr(at, end - at));
    at = end;
  }
  return out;
}

/// A complete trace line: ends with '\n' and has the five columns (the detail may be quoted).
bool CompleteTraceLine(const std::string& line) {
  return !line.empty() && line.back() == '\n' && std::count(line.begin(), line.end(), ',') >= 4 &&
         line.find('\n') == line.size() - 1;
}

struct Key {
  std::string event, detail;
  bool operator==(const Key&) const = default;
};
std::vector<Key> Keys(const std::vector<TraceEvent>& t) {
  std::vector<Key> out;
  for (const auto& e : t) out.push_back({e.event, e.detail});
  return out;
}

// The trace of a run killed with SIGKILL is on disk up to the kill: the header and every event
// so far, each a complete line. The same command again (from the journal) writes the trace
// anew; at the end it holds the killed run's events at their times and is the trace of the
// whole run, in time order, with the events simulation has.
TEST(ExecuteCli, KilledMidRunLeavesItsTraceAndTheRerunWritesTheWholeOne) {
  testing::TempDir dir;
  const std::string log = (dir.path() / "robot.log").string();
  FakeRobotProcess robot(dir, "--time-scale 400 --log " + log);
  ASSERT_TRUE(robot.up());
  const std::string journal = (dir.path() / "run.jsonl").string();
  const std::string trace = (dir.path() / "trace.csv").string();
  const std::string args = fmt::format(
      "execute {} --driver {} --time-scale 400 --motion line --quiet --journal {} --trace {}",
      Paper(), robot.spec(), journal, trace);
  const pid_t first =
      Spawn(args, (dir.path() / "first.out").string(), (dir.path() / "first.err").string());
  // Kill it once the trace shows a grasp done (validation comes first: allow 20 s).
  bool traced = false;
  for (int i = 0; i < 2000 && !traced; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (const auto& [k, n] : testing::TraceSteps(ReadTrace(trace))) traced |= k.second && n > 0;
  }
  ::kill(first, SIGKILL);
  Reap(first);
  ASSERT_TRUE(traced) << "no grasp in the trace while the run went on";
  int done_before = 0;
  for (const auto& [k, n] : testing::RobotSteps(log)) done_before += n;
  ASSERT_LT(done_before, 12) << "the run ended before it was killed";

  const std::vector<std::string> killed = RawLines(trace);
  ASSERT_GE(killed.size(), 3u);
  EXPECT_EQ(killed[0], "time_s,process,behavior,event,detail\n");
  for (std::size_t i = 1; i < killed.size(); ++i)
    EXPECT_TRUE(CompleteTraceLine(killed[i])) << "line " << i + 1 << ": " << killed[i];
  // What the robot did before the kill and the trace shows was done by then agree.
  for (const auto& [k, n] : testing::TraceSteps(ReadTrace(trace)))
    EXPECT_LE(n, testing::RobotSteps(log)[k]) << k.first;

  const CliRun r = Cli(dir, args);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> final_lines = RawLines(trace);
  ASSERT_FALSE(final_lines.empty());
  EXPECT_EQ(final_lines[0], "time_s,process,behavior,event,detail\n");
  EXPECT_EQ(std::count(final_lines.begin(), final_lines.end(), final_lines[0]), 1);
  for (std::size_t i = 1; i < final_lines.size(); ++i)
    EXPECT_TRUE(CompleteTraceLine(final_lines[i])) << final_lines[i];
  // The killed run's events, with their times, are all in the final trace.
  std::multiset<std::string> rest(final_lines.begin(), final_lines.end());
  for (const auto& line : killed) {
    const auto it = rest.find(line);
    EXPECT_NE(it, rest.end()) << "lost from the killed run: " << line;
    if (it != rest.end()) rest.erase(it);
  }
  // In time order, and the events of the whole run: those of a simulation of it.
  const std::vector<TraceEvent> whole = ReadTrace(trace);
  double last = -1.0;
  for (std::size_t i = 1; i < final_lines.size(); ++i) {
    const double t = std::stod(final_lines[i].substr(0, final_lines[i].find(',')));
    EXPECT_GE(t, last) << final_lines[i];
    last = t;
  }
  const std::string sim = (dir.path() / "sim.csv").string();
  ASSERT_EQ(Cli(dir, fmt::format("run {} --trace {}", Paper(), sim)).code, 0);
  EXPECT_EQ(Keys(whole), Keys(ReadTrace(sim)));
  EXPECT_EQ(testing::RobotSteps(log), testing::TraceSteps(whole));
  EXPECT_FALSE(std::filesystem::exists(trace + ".tmp"));
}

/// A robot on 127.0.0.1 that greets and answers every follow with `started` and then `line`
/// (empty: drops the connection), on every connection.
drivers::testing::ScriptedRobot HostileRobot(const std::string& line) {
  return drivers::testing::ScriptedRobot(
      [line](drivers::testing::ScriptedRobot& r, asio::ip::tcp::socket& s, int) {
        std::string buf;
        if (r.ReadLine(s, buf).empty()) return;
        r.Write(s, drivers::testing::HelloLine());
        for (;;) {
          const std::string got = r.ReadLine(s, buf, std::chrono::milliseconds(30000));
          if (got.empty()) return;
          if (got.find("\"type\":\"follow\"") == std::string::npos) continue;
          const std::string id = std::to_string(nlohmann::json::parse(got)["id"].get<int>());
          r.Write(s, "{\"v\":1,\"type\":\"started\",\"command\":" + id +
                         ",\"progress_ns\":0,\"sample\":0}\n");
          if (line.empty()) return;
          std::string bad = line;
          bad.replace(bad.find("ID"), 2, id);
          r.Write(s, bad);
          r.Drain(s);
          return;
        }
      });
}

// A robot that breaks the protocol on every connection: execute stops at once with exit code 4
// and the report of where every object is, after one connection; the trace is complete.
TEST(ExecuteCli, ProtocolViolationStopsTheRunWithTheReport) {
  testing::TempDir dir;
  auto robot = HostileRobot(
      "{\"v\":1,\"type\":\"done\",\"command\":ID,\"progress_ns\":1e999,\"sample\":0,"
      "\"gripper_done\":0}\n");
  const std::string trace = (dir.path() / "trace.csv").string();
  const auto t0 = std::chrono::steady_clock::now();
  const CliRun r =
      Cli(dir, fmt::format("execute {} --driver {} --motion line --quiet --reconnect 2 "
                           "--reconnect-delay 0.01 --journal {} --trace {}",
                           Paper(), robot.spec(), (dir.path() / "run.jsonl").string(), trace));
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("protocol violation"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("field 'progress_ns'"), std::string::npos) << r.err;
  for (const char* object : {"cube_red_1", "cylinder_green_1", "box_blue_1", "cube_red_2",
                             "cylinder_green_2", "box_blue_2"}) {
    EXPECT_NE(r.err.find(fmt::format("robosched: {}: in the scene at", object)), std::string::npos)
        << object << " not placed in: " << r.err;
  }
  EXPECT_EQ(robot.connections(), 1);
  EXPECT_EQ(r.err.find("reconnecting"), std::string::npos) << r.err;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
  const auto lines = RawLines(trace);
  ASSERT_GE(lines.size(), 2u);
  for (std::size_t i = 1; i < lines.size(); ++i) EXPECT_TRUE(CompleteTraceLine(lines[i]));
  EXPECT_NE(testing::ReadText(trace).find(",fault,"), std::string::npos);
}

// A robot that drops the connection after every start: --reconnect 2 means three connections,
// then exit code 4 with the report.
TEST(ExecuteCli, ConnectionLostOnEveryStartEndsAfterTheReconnectBound) {
  testing::TempDir dir;
  auto robot = HostileRobot("");
  const CliRun r = Cli(dir, fmt::format("execute {} --driver {} --motion line --quiet "
                                        "--reconnect 2 --reconnect-delay 0.01",
                                        Paper(), robot.spec()));
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("--reconnect 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("robosched: cube_red_1: in the scene at"), std::string::npos) << r.err;
  EXPECT_EQ(robot.connections(), 3);
}

}  // namespace
}  // namespace robosched
