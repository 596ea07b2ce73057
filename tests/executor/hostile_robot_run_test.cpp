// The real-time executor against robots that break the protocol or keep losing the connection:
// every run ends in bounded time with a fault; a protocol violation at once (never retried), a
// connection that keeps being lost after --reconnect losses without progress of the command.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/open_driver.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/realtime_robot.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

using namespace std::chrono_literals;
using drivers::testing::Follow;
using drivers::testing::HelloLine;
using drivers::testing::ScriptedRobot;
using Clock = std::chrono::steady_clock;
using Socket = asio::ip::tcp::socket;

constexpr int kReconnect = 3;

RealTimeOptions Options(std::vector<std::string>* notes) {
  RealTimeOptions o;
  o.time_scale = 1.0;
  o.connect_timeout = 1000ms;
  o.answer_timeout = 300ms;
  o.reconnect_attempts = kReconnect;
  o.reconnect_delay = 10ms;
  o.note = [notes](const std::string& s) { notes->push_back(s); };
  return o;
}

std::string Started(std::uint64_t id) {
  return "{\"v\":1,\"type\":\"started\",\"command\":" + std::to_string(id) +
         ",\"progress_ns\":0,\"sample\":0}\n";
}

std::string Progress(std::uint64_t id, std::int64_t ns) {
  return "{\"v\":1,\"type\":\"progress\",\"command\":" + std::to_string(id) +
         ",\"progress_ns\":" + std::to_string(ns) + ",\"sample\":0}\n";
}

/// A robot that greets, answers each follow with `started`, then runs `after` (given the follow
/// id and the connection's number) and ends the connection.
ScriptedRobot::Script Greeting(
    std::function<void(ScriptedRobot&, Socket&, std::uint64_t, int)> after) {
  return [after](ScriptedRobot& r, Socket& s, int n) {
    std::string buf;
    if (r.ReadLine(s, buf).empty()) return;  // the client's hello
    r.Write(s, HelloLine());
    for (;;) {
      const std::string line = r.ReadLine(s, buf);
      if (line.empty()) return;
      if (line.find("\"type\":\"follow\"") != std::string::npos) {
        const auto id = nlohmann::json::parse(line)["id"].get<std::uint64_t>();
        r.Write(s, Started(id));
        after(r, s, id, n);
        return;
      }
    }
  };
}

struct Outcome {
  TimedRobotEvent event;
  Clock::duration took;
};

/// Begins a command of `seconds` and asks for events until the one that ends it; fails the
/// test if that takes longer than 20 s.
Outcome RunUntilEnd(RealTimeRobot& robot, double seconds = 2.0) {
  const auto t0 = Clock::now();
  robot.Begin(Follow(1, seconds), SimTime::Zero());
  while (Clock::now() - t0 < 20s) {
    auto e = robot.Next(std::nullopt);
    if (e &&
        (e->event.kind == RobotEvent::Kind::kFailed || e->event.kind == RobotEvent::Kind::kDone))
      return {*e, Clock::now() - t0};
  }
  ADD_FAILURE() << "the run does not end";
  return {};
}

class ProtocolViolation : public ::testing::TestWithParam<drivers::testing::Violation> {};

// A robot that sends the bad line on every connection: the run stops at the first one with a
// protocol fault naming the field (or the limit), after one connection, well within a second.
TEST_P(ProtocolViolation, StopsTheRunAtOnceWithoutReconnecting) {
  const auto v = GetParam();
  ScriptedRobot peer(Greeting([&v](ScriptedRobot& r, Socket& s, std::uint64_t id, int) {
    r.Write(s, v.line(id));
    r.Drain(s);
  }));
  auto driver = drivers::OpenDriver(peer.spec("timeout_ms=2000"));
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const Outcome o = RunUntilEnd(robot);
  EXPECT_EQ(o.event.event.kind, RobotEvent::Kind::kFailed);
  EXPECT_EQ(o.event.event.fault, FaultKind::kProtocol);
  EXPECT_EQ(o.event.event.command, 1u);
  EXPECT_NE(o.event.event.reason.find("protocol violation"), std::string::npos)
      << o.event.event.reason;
  EXPECT_NE(o.event.event.reason.find(v.names), std::string::npos) << o.event.event.reason;
  EXPECT_LT(o.event.event.reason.size(), 800u) << "quotes a prefix of the line only";
  EXPECT_LT(o.took, 1500ms);
  EXPECT_EQ(robot.reconnections(), 0);
  EXPECT_EQ(peer.connections(), 1);
}

INSTANTIATE_TEST_SUITE_P(EveryKind, ProtocolViolation,
                         ::testing::ValuesIn(drivers::testing::Violations()),
                         [](const auto& info) { return info.param.kind; });

// The bad line as the answer to a stop: the halt ends (no progress confirmed) and the fault
// comes next; nothing is retried.
TEST(HostileRobotRun, ViolationAnsweringAStopStopsTheRun) {
  ScriptedRobot peer(Greeting([](ScriptedRobot& r, Socket& s, std::uint64_t, int) {
    std::string buf;
    const std::string stop = r.ReadLine(s, buf);
    if (stop.find("\"type\":\"stop\"") != std::string::npos) r.Write(s, "{\"v\":1,\"type\":7}\n");
    r.Drain(s);
  }));
  auto driver = drivers::OpenDriver(peer.spec());
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const auto t0 = Clock::now();
  robot.Begin(Follow(1, 2.0), SimTime::Zero());
  EXPECT_FALSE(robot.Next(SimTime::Nanoseconds(100'000'000)).has_value());
  const TimedRobotEvent halted = robot.Halt(SimTime::Nanoseconds(100'000'000));
  EXPECT_EQ(halted.event.kind, RobotEvent::Kind::kStopped);
  EXPECT_EQ(halted.event.progress_ns, 0);
  const auto fault = robot.Next(std::nullopt);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->event.kind, RobotEvent::Kind::kFailed);
  EXPECT_EQ(fault->event.fault, FaultKind::kProtocol);
  EXPECT_NE(fault->event.reason.find("field 'type'"), std::string::npos) << fault->event.reason;
  EXPECT_LT(Clock::now() - t0, 2s);
  EXPECT_EQ(peer.connections(), 1);
}

// A robot that starts every command and then drops the connection, on every connection: the
// run stops after the first connection and kReconnect reconnections, not one more.
TEST(HostileRobotRun, ConnectionLostAfterEveryStartGivesUpAfterTheReconnectBound) {
  ScriptedRobot peer(Greeting([](ScriptedRobot&, Socket&, std::uint64_t, int) {}));
  auto driver = drivers::OpenDriver(peer.spec());
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const Outcome o = RunUntilEnd(robot);
  EXPECT_EQ(o.event.event.kind, RobotEvent::Kind::kFailed);
  EXPECT_EQ(o.event.event.fault, FaultKind::kDisconnect);
  EXPECT_NE(o.event.event.reason.find("--reconnect 3"), std::string::npos) << o.event.event.reason;
  EXPECT_EQ(robot.reconnections(), kReconnect);
  EXPECT_EQ(peer.connections(), kReconnect + 1);
  EXPECT_LT(o.took, 5s);
}

// A robot that starts every command and then goes silent (not even pong): each silence is a
// loss, found within the driver's timeout; the same bound applies.
TEST(HostileRobotRun, SilentAfterEveryStartGivesUpAfterTheReconnectBound) {
  ScriptedRobot peer(Greeting([](ScriptedRobot& r, Socket& s, std::uint64_t, int) {
    r.Drain(s);  // reads and ignores pings until the client gives up on this connection
  }));
  auto driver = drivers::OpenDriver(peer.spec("timeout_ms=250"));
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const Outcome o = RunUntilEnd(robot);
  EXPECT_EQ(o.event.event.kind, RobotEvent::Kind::kFailed);
  EXPECT_EQ(o.event.event.fault, FaultKind::kTimeout);
  EXPECT_EQ(robot.reconnections(), kReconnect);
  EXPECT_EQ(peer.connections(), kReconnect + 1);
  EXPECT_LT(o.took, 10s);
}

// Losses with progress in between are ridden out: the robot drops the connection after each
// progress report, moving on each time (its hello says so), more often than the bound; the
// command completes.
TEST(HostileRobotRun, LossesWithProgressInBetweenAreRiddenOut) {
  constexpr int kLosses = kReconnect + 3;
  std::atomic<std::uint64_t> active{0};
  ScriptedRobot peer([&active](ScriptedRobot& r, Socket& s, int n) {
    std::string buf;
    if (r.ReadLine(s, buf).empty()) return;
    const std::uint64_t was = active;
    r.Write(s, "{\"v\":1,\"type\":\"hello\",\"robot\":\"raw\",\"last_done\":0,\"active\":" +
                   (was == 0 ? std::string("null") : std::to_string(was)) +
                   ",\"active_progress_ns\":" + (was == 0 ? "0" : "1000000") +
                   ",\"active_gripper_done\":0,\"moving\":false,\"estopped\":false}\n");
    for (;;) {
      const std::string line = r.ReadLine(s, buf);
      if (line.empty()) return;
      if (line.find("\"type\":\"follow\"") == std::string::npos) continue;
      const auto id = nlohmann::json::parse(line)["id"].get<std::uint64_t>();
      active = id;
      r.Write(s, Started(id));
      if (n <= kLosses) {
        r.Write(s, Progress(id, 1'000'000));  // moves on 1 ms, then drops the connection
        return;
      }
      r.Write(s, "{\"v\":1,\"type\":\"done\",\"command\":" + std::to_string(id) +
                     ",\"progress_ns\":0,\"sample\":0,\"gripper_done\":0}\n");
      r.Drain(s);
      return;
    }
  });
  auto driver = drivers::OpenDriver(peer.spec());
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const Outcome o = RunUntilEnd(robot);
  EXPECT_EQ(o.event.event.kind, RobotEvent::Kind::kDone) << o.event.event.reason;
  EXPECT_EQ(robot.reconnections(), kLosses);
  EXPECT_EQ(peer.connections(), kLosses + 1);
}

/// Answers every ping with its pong until the client closes the connection (or 5 s).
void PongUntilClosed(ScriptedRobot& r, Socket& s) {
  std::string buf;
  for (;;) {
    const std::string line = r.ReadLine(s, buf);
    if (line.empty()) return;
    if (line.find("\"type\":\"ping\"") != std::string::npos) {
      const auto seq = nlohmann::json::parse(line)["seq"].get<std::uint64_t>();
      r.Write(s, "{\"v\":1,\"type\":\"pong\",\"seq\":" + std::to_string(seq) + "}\n");
    }
  }
}

// A robot that is alive (it answers pings) but never finishes a command: the answer watchdog
// (the command's scheduled end + the answer timeout) counts it as not answering, and after
// --reconnect such losses the run stops with a timeout fault.
TEST(HostileRobotRun, AliveButNeverDoneGivesUpAfterTheAnswerWatchdog) {
  ScriptedRobot peer(
      Greeting([](ScriptedRobot& r, Socket& s, std::uint64_t, int) { PongUntilClosed(r, s); }));
  auto driver = drivers::OpenDriver(peer.spec("timeout_ms=150"));  // pings every 50 ms
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  const Outcome o = RunUntilEnd(robot, 0.1);
  EXPECT_EQ(o.event.event.kind, RobotEvent::Kind::kFailed);
  EXPECT_EQ(o.event.event.fault, FaultKind::kTimeout);
  EXPECT_NE(o.event.event.reason.find("within 300 ms of its scheduled end"), std::string::npos)
      << o.event.event.reason;
  EXPECT_EQ(peer.connections(), kReconnect + 1);
  // Each connection waits 0.1 s + 300 ms for the end, a little more for the hello.
  EXPECT_GE(o.took, (kReconnect + 1) * 400ms);
  EXPECT_LT(o.took, 5s);
}

// A robot that never answers a stop (but answers pings): the halt ends after the answer
// timeout and one reconnection, with the progress the robot confirmed (none).
TEST(HostileRobotRun, StopNeverAnsweredEndsTheHaltInTime) {
  ScriptedRobot peer(
      Greeting([](ScriptedRobot& r, Socket& s, std::uint64_t, int) { PongUntilClosed(r, s); }));
  auto driver = drivers::OpenDriver(peer.spec());
  std::vector<std::string> notes;
  RealTimeRobot robot(*driver, Options(&notes));
  robot.Begin(Follow(1, 5.0), SimTime::Zero());
  EXPECT_FALSE(robot.Next(SimTime::Nanoseconds(50'000'000)).has_value());
  const auto t0 = Clock::now();
  const TimedRobotEvent halted = robot.Halt(SimTime::Nanoseconds(50'000'000));
  const auto took = Clock::now() - t0;
  EXPECT_EQ(halted.event.kind, RobotEvent::Kind::kStopped);
  EXPECT_EQ(halted.event.progress_ns, 0);
  EXPECT_GE(took, 300ms);
  EXPECT_LT(took, 2s);
  EXPECT_EQ(robot.reconnections(), 1);
  EXPECT_EQ(peer.connections(), 2);
}

// Nobody listens: the first connection is bounded by --reconnect attempts too.
TEST(HostileRobotRun, UnreachableAtStartIsBoundedByTheAttempts) {
  std::uint16_t port = 0;
  {
    asio::io_context io;
    asio::ip::tcp::acceptor a(io, asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    port = a.local_endpoint().port();
  }  // closed: connections to it are refused
  auto driver = drivers::OpenDriver("tcp://127.0.0.1:" + std::to_string(port));
  std::vector<std::string> notes;
  const auto t0 = Clock::now();
  try {
    RealTimeRobot robot(*driver, Options(&notes));
    ADD_FAILURE() << "connected to nobody";
  } catch (const DriverError& e) {
    EXPECT_EQ(e.fault, FaultKind::kDisconnect);
    EXPECT_NE(std::string(e.what()).find("after 4 attempts"), std::string::npos) << e.what();
  }
  EXPECT_LT(Clock::now() - t0, 3s);
  int attempts = 0;
  for (const auto& n : notes) attempts += n.find("connection attempt") != std::string::npos;
  EXPECT_EQ(attempts, kReconnect + 1);
}

/// A driver in the same process: the robot completes each command at once, but its done is
/// delivered only after `delay` of wall time (a loaded machine, or a reconnect in between).
class LateDoneDriver : public RobotDriver {
 public:
  explicit LateDoneDriver(std::chrono::milliseconds delay) : delay_(delay) {}
  std::string Describe() const override { return "late-done"; }
  RobotHello Connect(std::chrono::milliseconds) override {
    RobotHello h;
    h.protocol = kRobotProtocolVersion;
    h.robot = "late-done";
    h.last_done = last_done_;
    return h;
  }
  void Send(const RobotCommand& c) override {
    if (c.kind == RobotCommand::Kind::kFollow) {
      last_done_ = c.id;  // it completes (gripper steps and all) right away
      done_due_ = true;
    } else {
      ++stops;
    }
  }
  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) override {
    if (!done_due_) {
      std::this_thread::sleep_for(timeout);
      return std::nullopt;
    }
    std::this_thread::sleep_for(delay_);
    done_due_ = false;
    RobotEvent e;
    e.kind = RobotEvent::Kind::kDone;
    e.command = last_done_;
    return e;
  }
  void Close() noexcept override {}
  int stops = 0;

 private:
  std::chrono::milliseconds delay_;
  std::uint64_t last_done_ = 0;
  bool done_due_ = false;
};

// The robot's done for a command comes in just after the coordinator's deadline (its timer for
// the end of a time slice), and the coordinator then halts the command: the halt reports the
// command done, not stopped at its start (which would have its gripper steps done again).
TEST(RealTimeRobot, AHaltAfterALateDoneReportsTheCommandDone) {
  LateDoneDriver driver(30ms);
  std::vector<std::string> notes;
  RealTimeOptions o = Options(&notes);
  o.time_scale = 1000.0;  // the 30 ms delay is 30 s of schedule
  RealTimeRobot robot(driver, o);
  RobotCommand c;
  c.kind = RobotCommand::Kind::kFollow;
  c.id = 7;
  c.duration_ns = 500'000'000;
  c.gripper.push_back({});
  robot.Begin(c, SimTime::Seconds(0));
  // The deadline (1 s) comes before the done is delivered (30 s).
  EXPECT_FALSE(robot.Next(SimTime::Seconds(1)).has_value());
  const TimedRobotEvent halted = robot.Halt(SimTime::Seconds(1));
  EXPECT_EQ(halted.event.kind, RobotEvent::Kind::kDone);
  EXPECT_EQ(halted.event.command, 7u);
  EXPECT_EQ(halted.event.progress_ns, c.duration_ns);
  EXPECT_GE(halted.time, SimTime::Seconds(1));
  // Nothing more to come: the done is not delivered a second time.
  EXPECT_FALSE(robot.Next(SimTime::Seconds(2)).has_value());
}

/// A driver in the same process: while a command moves, the camera reports an object after
/// `delay` of wall time; a stop is answered at once with the command stopped at its start.
class SeenWhileMovingDriver : public RobotDriver {
 public:
  explicit SeenWhileMovingDriver(std::chrono::milliseconds delay) : delay_(delay) {}
  std::string Describe() const override { return "seen-while-moving"; }
  RobotHello Connect(std::chrono::milliseconds) override {
    RobotHello h;
    h.protocol = kRobotProtocolVersion;
    h.robot = "seen-while-moving";
    return h;
  }
  void Send(const RobotCommand& c) override {
    if (c.kind == RobotCommand::Kind::kFollow) {
      moving_ = c.id;
      seen_due_ = true;
    } else {
      ++stops;
      stop_due_ = true;
    }
  }
  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) override {
    RobotEvent e;
    if (stop_due_) {
      stop_due_ = false;
      e.kind = RobotEvent::Kind::kStopped;
      e.command = moving_;
      return e;
    }
    if (!seen_due_) {
      std::this_thread::sleep_for(timeout);
      return std::nullopt;
    }
    std::this_thread::sleep_for(delay_);
    seen_due_ = false;
    e.kind = RobotEvent::Kind::kObjectSeen;
    e.object = "cube_new";
    e.pose.position = Eigen::Vector3d(0.5, 0.1, 0.025);
    return e;
  }
  void Close() noexcept override {}
  int stops = 0;

 private:
  std::chrono::milliseconds delay_;
  std::uint64_t moving_ = 0;
  bool seen_due_ = false, stop_due_ = false;
};

// A perception event that comes in after the coordinator's deadline, with the command still
// moving, is not the answer to the halt that follows: the robot is stopped, the halt reports
// the command stopped, and the perception event is handed out after it, live and on replay.
TEST(RealTimeRobot, APerceptionEventPendingAtAHaltIsKeptForLater) {
  testing::TempDir dir;
  const std::string path = (dir.path() / "run.journal").string();
  RobotCommand c;
  c.kind = RobotCommand::Kind::kFollow;
  c.id = 3;
  c.duration_ns = 500'000'000'000;  // far longer than the test
  const auto drive = [&](RealTimeRobot& robot) {
    robot.Begin(c, SimTime::Seconds(0));
    EXPECT_FALSE(robot.Next(SimTime::Seconds(1)).has_value());
    const TimedRobotEvent halted = robot.Halt(SimTime::Seconds(1));
    EXPECT_EQ(halted.event.kind, RobotEvent::Kind::kStopped);
    EXPECT_EQ(halted.event.command, 3u);
    const auto seen = robot.Next(std::nullopt);
    EXPECT_TRUE(seen.has_value());
    if (seen) {
      EXPECT_EQ(seen->event.kind, RobotEvent::Kind::kObjectSeen);
      EXPECT_EQ(seen->event.object, "cube_new");
    }
  };
  std::vector<std::string> notes;
  RealTimeOptions o = Options(&notes);
  // The 1 s deadline is 10 ms of wall time and the event comes after 30 ms (3 s of schedule),
  // both wider under the sanitizers: the robot must still be waiting for the deadline when
  // the coordinator asks, or it never polls before the halt.
  const double slack = testing::TimingSlack();
  o.time_scale = 100.0 / slack;
  const std::chrono::milliseconds delay(std::llround(30.0 * slack));
  {
    SeenWhileMovingDriver driver(delay);
    JournalWriter journal(path, JournalHeader{1, "run", "test"}, false);
    RealTimeRobot robot(driver, o, &journal);
    drive(robot);
    EXPECT_EQ(driver.stops, 1);
  }
  SeenWhileMovingDriver unused(delay);
  RealTimeRobot replay(unused, o, nullptr, ReadJournal(path).entries);
  drive(replay);
  EXPECT_EQ(replay.replay_left(), 0u);
  EXPECT_EQ(unused.stops, 0);  // all of it came from the journal
}

}  // namespace
}  // namespace robosched
