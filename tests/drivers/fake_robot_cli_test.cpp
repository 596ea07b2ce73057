// `robosched fake-robot` as a subprocess: --help, --listen with port 0 printing the port, a
// driver talking to it, exit after --max-connections, and SIGTERM.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/open_driver.hpp"

extern char** environ;

namespace robosched::drivers {
namespace {

using namespace std::chrono_literals;

/// The CLI running as a child process with stdout on a pipe; killed by the destructor.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    args.insert(args.begin(), ROBOSCHED_CLI);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    EXPECT_EQ(posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(out_);
  }
  /// One line of stdout, waiting at most `timeout` in total; "" on timeout or EOF.
  std::string ReadLine(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left <= 0ms) return "";
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return "";
      char chunk[256];
      const auto n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Waits for the exit (at most `timeout`); the exit code, or -1.
  int Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string buffer_;
};

TEST(DriversFakeRobotCli, HelpNamesTheOptionsAndUnits) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("robosched_fake_robot_help." + std::to_string(::getpid()) + ".txt");
  const std::string cmd = std::string(ROBOSCHED_CLI) + " fake-robot --help > " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(out);
  for (const char* part : {"--listen", "--time-scale", "--fault", "KIND@SECONDS", "--seed", "--log",
                           "--max-connections", "seconds", "random:N"})
    EXPECT_NE(text.str().find(part), std::string::npos) << part;
}

/// The port from "listening on 127.0.0.1:PORT".
std::uint16_t PortOf(const std::string& line) {
  const std::string prefix = "listening on 127.0.0.1:";
  EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
  if (line.rfind(prefix, 0) != 0) return 0;
  return static_cast<std::uint16_t>(std::stoi(line.substr(prefix.size())));
}

TEST(DriversFakeRobotCli, ListenOnPortZeroPrintsThePortAndServes) {
  const auto log = testing::TestLogPath();
  Child child({"fake-robot", "--listen", "127.0.0.1:0", "--time-scale", "100", "--log",
               log.string(), "--max-connections", "1"});
  const std::uint16_t port = PortOf(child.ReadLine(10s));
  ASSERT_GT(port, 0);
  {
    auto d = OpenDriver("tcp://127.0.0.1:" + std::to_string(port));
    const RobotHello h = d->Connect(5000ms);
    EXPECT_EQ(h.robot, "fake-robot");
    d->Send(testing::Follow(1, 1.0));
    ASSERT_TRUE(testing::PollUntil(*d, RobotEvent::Kind::kDone).has_value());
  }  // Closing the one allowed connection ends the server.
  EXPECT_EQ(child.Wait(10s), 0);
  const auto entries = testing::ReadLog(log);
  ASSERT_FALSE(entries.empty());
  EXPECT_EQ(entries.back()["event"], "done");
  std::filesystem::remove(log);
}

TEST(DriversFakeRobotCli, SigtermStopsTheServer) {
  Child child({"fake-robot", "--listen", "127.0.0.1:0", "--fault", "motion@1.5", "--fault",
               "random:2", "--seed", "3"});
  ASSERT_GT(PortOf(child.ReadLine(10s)), 0);
  EXPECT_NE(child.ReadLine(5s).find("fault motion at robot time 1.5"), std::string::npos);
  ASSERT_EQ(::kill(child.pid(), SIGTERM), 0);
  EXPECT_EQ(child.Wait(10s), 0);
}

TEST(DriversFakeRobotCli, BadArgumentsFail) {
  const std::string cli = ROBOSCHED_CLI;
  EXPECT_NE(std::system((cli + " fake-robot --listen nowhere >/dev/null 2>&1").c_str()), 0);
  EXPECT_NE(std::system((cli + " fake-robot --fault smoke@1 >/dev/null 2>&1").c_str()), 0);
  EXPECT_NE(std::system((cli + " fake-robot --time-scale 0 >/dev/null 2>&1").c_str()), 0);
}

}  // namespace
}  // namespace robosched::drivers
