#pragma once
/// @file fake_robot.hpp
/// A fake robot that speaks the line protocol (docs/protocol.md) on a TCP port: it plays
/// `follow` trajectories back on the wall clock divided by a time scale, honours `stop`, keeps
/// its state across connections (so a restarted coordinator neither repeats nor skips a
/// command) and injects faults at given robot times. The server runs on its own thread; Start
/// binds and returns, port() tells where it listens.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosched/sim/robot_interface.hpp"

namespace robosched::drivers {

/// A fault the fake robot injects once, when its robot time (the sum of trajectory time played,
/// in command time-line nanoseconds, i.e. scaled time) reaches `at_ns`.
struct FaultSpec {
  /// kDisconnect, kTimeout, kMotion, kGrasp or kEStop.
  FaultKind kind = FaultKind::kMotion;
  std::int64_t at_ns = 0;
};

/// Parses "KIND@SECONDS" (e.g. "motion@2.5"; KIND is disconnect, timeout, motion, grasp or
/// estop). Throws std::invalid_argument with the accepted forms.
FaultSpec ParseFault(const std::string& text);
/// `count` faults of random kinds at random robot times in [0, horizon_ns), sorted by time;
/// robosched::Random (std::mt19937_64) seeded with `seed`: kind BelowByModulo(5), then time
/// Uniform01() * horizon_ns, so every platform draws the same.
std::vector<FaultSpec> RandomFaults(std::uint64_t seed, int count, std::int64_t horizon_ns);

struct FakeRobotOptions {
  std::string host = "127.0.0.1";  ///< Numeric address to listen on.
  std::uint16_t port = 0;          ///< 0: any free port (see FakeRobot::port()).
  double time_scale = 1.0;         ///< 50: plays trajectories fifty times faster than real time.
  std::vector<FaultSpec> faults;   ///< Each fires once.
  std::string log_path;            ///< Appends one JSON line per motion piece/gripper step/fault.
  int max_connections = 0;         ///< Accept this many connections, then finish (0: no limit).
  std::string robot_name = "fake-robot";
};

class FakeRobot {
 public:
  explicit FakeRobot(FakeRobotOptions options);
  ~FakeRobot();  ///< Stop().
  FakeRobot(const FakeRobot&) = delete;
  FakeRobot& operator=(const FakeRobot&) = delete;

  /// Binds, listens and starts the server thread. Throws std::runtime_error when it cannot bind.
  void Start();
  /// Closes every connection and joins the server thread (idempotent).
  void Stop();
  /// The port it listens on (after Start).
  std::uint16_t port() const;
  /// "tcp://HOST:PORT" for OpenDriver.
  std::string spec() const;
  /// max_connections were accepted and the last one closed.
  bool finished() const;
  /// Waits until finished() or the timeout; returns finished().
  bool WaitFinished(std::chrono::milliseconds timeout) const;
  /// What a hello would report now (thread-safe).
  RobotHello State() const;
  /// Connections accepted so far.
  int connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robosched::drivers
