// fake-robot: a fake robot speaking the line protocol on a TCP port (docs/protocol.md), for
// trying the real-time executor and drivers without a robot.
#include <fmt/format.h>
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "robosched/drivers/fake_robot.hpp"
#include "robosched/drivers/protocol.hpp"

namespace robosched::cli {
namespace {

struct FakeRobotArgs {
  static constexpr const char* kHelp =
      "A fake robot on a TCP port speaking the robosched line protocol (docs/protocol.md): it "
      "plays `follow` trajectories in real time divided by --time-scale, honours `stop`, keeps "
      "its state across connections (a restarted coordinator sees the last completed and the "
      "active command in the hello; completed command ids are never executed again) and injects "
      "faults. One client at a time: a new connection replaces the old one. Prints "
      "'listening on HOST:PORT' first; stops on SIGINT/SIGTERM or after --max-connections.";
  std::string listen = "127.0.0.1:5050";
  double time_scale = 1.0;
  std::vector<std::string> faults;
  std::uint64_t seed = 1;
  double random_horizon_s = 60.0;
  std::string log;
  int max_connections = 0;
  std::string name = "fake-robot";
  std::vector<std::string> times;
  double time_noise = 0.0;
  std::uint64_t time_seed = 1;
};

void RunFakeRobot(const FakeRobotArgs& args) {
  drivers::FakeRobotOptions o;
  const auto colon = args.listen.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("--listen wants HOST:PORT, e.g. 127.0.0.1:5050, got '" +
                                args.listen + "'");
  o.host = args.listen.substr(0, colon);
  if (o.host.size() > 2 && o.host.front() == '[' && o.host.back() == ']')
    o.host = o.host.substr(1, o.host.size() - 2);
  const std::string port = args.listen.substr(colon + 1);
  std::size_t used = 0;
  unsigned long p = 0;
  try {
    p = std::stoul(port, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != port.size() || p > 65535)
    throw std::invalid_argument("--listen: PORT must be a number in 0..65535, got '" + port + "'");
  o.port = static_cast<std::uint16_t>(p);
  o.time_scale = args.time_scale;
  for (const auto& f : args.faults) {
    if (f.rfind("random:", 0) == 0) {
      const std::string count = f.substr(7);
      if (count.empty() || count.size() > 6 ||
          count.find_first_not_of("0123456789") != std::string::npos) {
        throw std::invalid_argument(fmt::format(
            "--fault random:N wants a count N in 0..999999, got '{}'", count.substr(0, 80)));
      }
      const int n = std::stoi(count);
      for (const auto& r : drivers::RandomFaults(
               args.seed, n, static_cast<std::int64_t>(args.random_horizon_s * 1e9)))
        o.faults.push_back(r);
    } else {
      o.faults.push_back(drivers::ParseFault(f));
    }
  }
  o.log_path = args.log;
  o.max_connections = args.max_connections;
  o.robot_name = args.name;
  for (const auto& t : args.times) drivers::ApplyTimeSetting(o.time_model, t);
  o.time_model.noise = args.time_noise;
  o.time_model.seed = args.time_seed;
  if (args.time_noise > 0.0 && !o.time_model.enabled)
    throw std::invalid_argument("--time-noise needs a time model (--time KIND.KEY=VALUE)");

  // SIGINT/SIGTERM are taken synchronously here (the server thread inherits the mask).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigset_t old;
  pthread_sigmask(SIG_BLOCK, &signals, &old);
  drivers::FakeRobot robot(o);
  robot.Start();
  fmt::print("listening on {}:{}\n", o.host, robot.port());
  for (const auto& f : o.faults)
    fmt::print("fault {} at robot time {:.9f} s\n", ToString(f.kind),
               static_cast<double>(f.at_ns) * 1e-9);
  std::fflush(stdout);
  for (;;) {
    timespec wait{0, 100'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &wait);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (robot.finished()) break;
  }
  robot.Stop();
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  const RobotHello h = robot.State();
  fmt::print("stopped after {} connection(s); last done command {}\n", robot.connections(),
             h.last_done);
}

}  // namespace

void RegisterFakeRobotCommand(CLI::App& app) {
  auto [cmd, args] = AddCommand<FakeRobotArgs>(app, "fake-robot", RunFakeRobot);
  cmd->add_option("--listen", args->listen,
                  "HOST:PORT to listen on (numeric address); port 0 picks a free port, printed "
                  "on the first line of stdout")
      ->capture_default_str();
  AddTimeScale(*cmd, args->time_scale,
               "Playback speed-up: robot time runs X times faster than the wall clock");
  cmd->add_option("--fault", args->faults,
                  "KIND@SECONDS (repeatable): inject a fault once when the robot time (seconds "
                  "of trajectory time played, summed over all commands, i.e. scaled time) "
                  "reaches SECONDS. KIND: disconnect (drop the connection, arm stops), timeout "
                  "(go silent and stop until the client reconnects), motion (report failed "
                  "'motion'), grasp (the next close step fails 'grasp'), estop (stop, failed "
                  "'estop', engaged until a new connection = operator reset). random:N draws N "
                  "faults from --seed over --random-horizon");
  cmd->add_option("--seed", args->seed, "Seed of --fault random:N (std::mt19937_64)")
      ->capture_default_str();
  AddPositive(*cmd, "--random-horizon", args->random_horizon_s,
              "Robot-time horizon of random faults, seconds");
  cmd->add_option("--log", args->log,
                  "Append one JSON line per executed motion piece (command, from_ns, to_ns), "
                  "gripper step, completed command and fault to FILE");
  cmd->add_option("--max-connections", args->max_connections,
                  "Exit after serving this many connections (0: run until SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--time", args->times,
                  "KIND.KEY=VALUE (repeatable): the robot's own timing (docs/executor.md, \"The "
                  "fake robot's time model\"). KIND task, connect, deploy, regrasp, restore or "
                  "all; KEY linear_speed_m_per_s, angular_speed_rad_per_s, linear_accel_m_per_s2, "
                  "angular_accel_rad_per_s2, grasp_s, release_s. Unset keys: 0.1 m/s, 1 rad/s, "
                  "unlimited acceleration, 0 s. Without --time every command takes exactly its "
                  "commanded time");
  cmd->add_option("--time-noise", args->time_noise,
                  "Relative noise of the time model: each piece's duration times "
                  "max(0, 1 + X z), z standard normal")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--time-seed", args->time_seed, "Seed of --time-noise (std::mt19937_64)")
      ->capture_default_str();
  cmd->add_option("--name", args->name, "Robot name reported in hello")->capture_default_str();
}

}  // namespace robosched::cli
