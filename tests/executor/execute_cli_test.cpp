// `robosched execute` and `robosched fake-robot` as processes: refusing unvalidated schedules,
// bad input, and a robosched killed with SIGKILL mid-run that continues from its journal with
// every action done exactly once.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <sstream>
#include <thread>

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
  const std::string args = fmt::format(
      "execute {} --driver {} --time-scale 400 --motion line --quiet --journal {} "
      "--trace {}",
      Paper(), robot.spec(), journal, trace);
  const pid_t first =
      Spawn(args, (dir.path() / "first.out").string(), (dir.path() / "first.err").string());
  // Wait until the robot has done a few grasps, then kill robosched outright.
  for (int i = 0; i < 400; ++i) {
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

}  // namespace
}  // namespace robosched
