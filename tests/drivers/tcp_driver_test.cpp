// The TCP driver against the in-process fake robot: hello, follow at a time scale, stop,
// faults, reconnects that keep the robot's state, and exactly-once execution.
#include "robosched/drivers/tcp_driver.hpp"

#include <gtest/gtest.h>

#include <numeric>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/fake_robot.hpp"
#include "robosched/drivers/open_driver.hpp"
#include "support/test_support.hpp"

namespace robosched::drivers {
namespace {

using namespace std::chrono_literals;
using testing::Follow;
using testing::PollUntil;
using testing::PollUntilError;
using K = RobotEvent::Kind;

/// A fake robot on a free port with the given options, started.
struct Robot {
  explicit Robot(double time_scale, std::vector<FaultSpec> faults = {}) {
    FakeRobotOptions o;
    o.time_scale = time_scale;
    o.faults = std::move(faults);
    log = testing::TestLogPath();
    o.log_path = log.string();
    o.robot_name = "test-robot";
    robot = std::make_unique<FakeRobot>(o);
    robot->Start();
  }
  std::unique_ptr<RobotDriver> Driver(const std::string& query = "timeout_ms=1000") const {
    return OpenDriver(robot->spec() + "?" + query);
  }
  std::vector<nlohmann::json> Log(const std::string& event) const {
    std::vector<nlohmann::json> out;
    for (auto& j : testing::ReadLog(log))
      if (j["event"] == event) out.push_back(j);
    return out;
  }
  /// Robot time of command `id` played, summed over its motion pieces.
  std::int64_t Played(std::uint64_t id) const {
    std::int64_t sum = 0;
    for (const auto& j : Log("motion"))
      if (j["command"] == id)
        sum += j["to_ns"].get<std::int64_t>() - j["from_ns"].get<std::int64_t>();
    return sum;
  }
  std::filesystem::path log;
  std::unique_ptr<FakeRobot> robot;
};

std::vector<K> Kinds(const std::vector<RobotEvent>& events) {
  std::vector<K> out;
  for (const auto& e : events) out.push_back(e.kind);
  return out;
}

TEST(DriversTcp, HelloReportsAFreshRobot) {
  Robot r(50);
  auto d = r.Driver();
  EXPECT_EQ(d->Describe(), r.robot->spec());
  const RobotHello h = d->Connect(2000ms);
  EXPECT_EQ(h.protocol, kRobotProtocolVersion);
  EXPECT_EQ(h.robot, "test-robot");
  EXPECT_EQ(h.last_done, 0u);
  EXPECT_FALSE(h.active.has_value());
  EXPECT_FALSE(h.moving);
  EXPECT_FALSE(h.estopped);
  EXPECT_EQ(d->Poll(0ms), std::nullopt);
  d->Close();
  d->Close();  // Idempotent.
}

TEST(DriversTcp, FollowReportsStartedProgressDoneAtTimeScale) {
  Robot r(50);
  auto d = r.Driver();
  d->Connect(2000ms);
  // 1 s of robot time at 50x: 20 ms on the wall clock. A close step at sample 1.
  RobotCommand c = Follow(1, 1.0, 5, {{250'000'000, 1, true, "cup"}});
  const auto t0 = std::chrono::steady_clock::now();
  d->Send(c);
  std::vector<RobotEvent> seen;
  const auto done = PollUntil(*d, K::kDone, &seen);
  const auto wall = std::chrono::steady_clock::now() - t0;
  ASSERT_TRUE(done.has_value());
  EXPECT_GE(wall, 19ms);  // Not faster than the time scale allows.
  EXPECT_EQ(done->command, 1u);
  EXPECT_EQ(done->progress_ns, 1'000'000'000);
  EXPECT_EQ(done->sample, 4u);
  EXPECT_EQ(done->gripper_done, 1u);
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front().kind, K::kStarted);
  EXPECT_EQ(seen.front().progress_ns, 0);
  std::size_t last_sample = 0;
  for (std::size_t i = 1; i + 1 < seen.size(); ++i) {
    EXPECT_EQ(seen[i].kind, K::kProgress);
    EXPECT_GT(seen[i].sample, last_sample);  // At most once per sample, increasing.
    EXPECT_GE(seen[i].progress_ns, c.samples[seen[i].sample].t_ns);
    last_sample = seen[i].sample;
  }
  EXPECT_EQ(r.Played(1), 1'000'000'000);
  ASSERT_EQ(r.Log("gripper").size(), 1u);
  EXPECT_EQ(r.Log("gripper")[0]["object"], "cup");
  EXPECT_EQ(r.robot->State().last_done, 1u);
  EXPECT_FALSE(r.robot->State().active.has_value());
}

TEST(DriversTcp, ZeroDurationFollowIsDoneAtOnce) {
  Robot r(1);
  auto d = r.Driver();
  d->Connect(2000ms);
  d->Send(Follow(1, 0.0, 1));
  std::vector<RobotEvent> seen;
  ASSERT_TRUE(PollUntil(*d, K::kDone, &seen, 2000ms).has_value());
  EXPECT_EQ(Kinds(seen), (std::vector<K>{K::kStarted, K::kDone}));
}

TEST(DriversTcp, StopReportsWhereTheArmStoppedAndHelloKeepsIt) {
  Robot r(10);
  auto d = r.Driver();
  d->Connect(2000ms);
  const RobotCommand c = Follow(4, 30.0, 31);  // 3 s of wall time; stopped long before.
  d->Send(c);
  ASSERT_TRUE(PollUntil(*d, K::kStarted).has_value());
  std::this_thread::sleep_for(100ms);
  d->Send(testing::Stop(4));
  const auto stopped = PollUntil(*d, K::kStopped);
  ASSERT_TRUE(stopped.has_value());
  EXPECT_EQ(stopped->command, 4u);
  EXPECT_GT(stopped->progress_ns, 0);
  EXPECT_LT(stopped->progress_ns, c.duration_ns);
  EXPECT_EQ(stopped->gripper_done, 0u);
  EXPECT_GE(stopped->progress_ns, c.samples[stopped->sample].t_ns);
  // A second stop is answered again, idempotently.
  d->Send(testing::Stop(4));
  const auto again = PollUntil(*d, K::kStopped);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->progress_ns, stopped->progress_ns);
  // The coordinator restarts: the hello tells where command 4 stands.
  d->Close();
  const RobotHello h = d->Connect(2000ms);
  ASSERT_TRUE(h.active.has_value());
  EXPECT_EQ(*h.active, 4u);
  EXPECT_EQ(h.active_progress_ns, stopped->progress_ns);
  EXPECT_FALSE(h.moving);
  EXPECT_EQ(h.last_done, 0u);
  EXPECT_EQ(r.Played(4), stopped->progress_ns);
}

TEST(DriversTcp, DisconnectFaultThenReconnectResumesExactlyOnce) {
  Robot r(20, {{FaultKind::kDisconnect, 500'000'000}});
  auto d = r.Driver();
  d->Connect(2000ms);
  const RobotCommand c = Follow(1, 1.0, 5);
  d->Send(c);
  std::vector<RobotEvent> seen;
  const auto err = PollUntilError(*d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kDisconnect) << err->what();
  // Events before the drop were delivered first.
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().kind, K::kStarted);
  // Poll on a closed driver keeps saying so.
  EXPECT_THROW(d->Poll(0ms), DriverError);
  const RobotHello h = d->Connect(2000ms);
  ASSERT_TRUE(h.active.has_value());
  EXPECT_EQ(*h.active, 1u);
  EXPECT_EQ(h.active_progress_ns, 500'000'000);  // Exactly where the fault hit (robot time).
  EXPECT_FALSE(h.moving);
  EXPECT_EQ(h.last_done, 0u);
  // Resume with the remainder under the same id: the arm plays the rest, once.
  d->Send(testing::Remainder(c, h.active_progress_ns, h.active_gripper_done));
  const auto done = PollUntil(*d, K::kDone);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(done->command, 1u);
  EXPECT_EQ(r.Played(1), c.duration_ns);
  EXPECT_EQ(r.Log("fault").size(), 1u);
  EXPECT_EQ(r.robot->connections(), 2);
}

TEST(DriversTcp, CompletedCommandIsNotExecutedAgainAfterARestart) {
  Robot r(50);
  {
    auto d = r.Driver();
    d->Connect(2000ms);
    d->Send(Follow(1, 0.5));
    ASSERT_TRUE(PollUntil(*d, K::kDone).has_value());
  }  // The coordinator dies.
  auto d = r.Driver();
  const RobotHello h = d->Connect(2000ms);
  EXPECT_EQ(h.last_done, 1u);
  EXPECT_FALSE(h.active.has_value());
  // A restarted coordinator that sends command 1 again gets `done` at once; nothing moves.
  d->Send(Follow(1, 0.5));
  std::vector<RobotEvent> seen;
  const auto done = PollUntil(*d, K::kDone, &seen);
  ASSERT_TRUE(done.has_value());
  EXPECT_EQ(Kinds(seen), std::vector<K>{K::kDone});
  EXPECT_EQ(done->progress_ns, 500'000'000);
  EXPECT_EQ(r.Log("motion").size(), 1u);
  EXPECT_EQ(r.Log("done").size(), 1u);
  // The next command runs.
  d->Send(Follow(2, 0.5));
  ASSERT_TRUE(PollUntil(*d, K::kDone).has_value());
  EXPECT_EQ(r.Log("done").size(), 2u);
}

TEST(DriversTcp, MotionFaultFailsAtTheFaultPoint) {
  // Robot time is summed over commands: command 1 plays 0.2 s, the fault hits command 2 at its
  // 0.1 s.
  Robot r(20, {{FaultKind::kMotion, 300'000'000}});
  auto d = r.Driver();
  d->Connect(2000ms);
  d->Send(Follow(1, 0.2));
  ASSERT_TRUE(PollUntil(*d, K::kDone).has_value());
  d->Send(Follow(2, 1.0, 11));
  const auto failed = PollUntil(*d, K::kFailed);
  ASSERT_TRUE(failed.has_value());
  EXPECT_EQ(failed->command, 2u);
  EXPECT_EQ(failed->fault, FaultKind::kMotion);
  EXPECT_EQ(failed->progress_ns, 100'000'000);
  EXPECT_EQ(failed->sample, 1u);
  EXPECT_FALSE(failed->reason.empty());
  const RobotHello h = r.robot->State();
  ASSERT_TRUE(h.active.has_value());
  EXPECT_EQ(*h.active, 2u);
  EXPECT_EQ(h.active_progress_ns, 100'000'000);
  EXPECT_FALSE(h.moving);
}

TEST(DriversTcp, GraspFaultFailsTheNextCloseStep) {
  Robot r(20, {{FaultKind::kGrasp, 100'000'000}});
  auto d = r.Driver();
  d->Connect(2000ms);
  // An open step at 0.2 s (unaffected), a close step at 0.6 s fails.
  RobotCommand c =
      Follow(1, 1.0, 6, {{200'000'000, 1, false, "box"}, {600'000'000, 3, true, "cup"}});
  d->Send(c);
  const auto failed = PollUntil(*d, K::kFailed);
  ASSERT_TRUE(failed.has_value());
  EXPECT_EQ(failed->fault, FaultKind::kGrasp);
  EXPECT_EQ(failed->gripper_done, 1u);  // The open step was done, the close step not.
  EXPECT_EQ(failed->progress_ns, 600'000'000);
  EXPECT_NE(failed->reason.find("cup"), std::string::npos);
  const auto steps = r.Log("gripper");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_TRUE(steps[0]["ok"].get<bool>());
  EXPECT_FALSE(steps[1]["ok"].get<bool>());
}

TEST(DriversTcp, EStopFailsAndHoldsUntilANewConnection) {
  Robot r(20, {{FaultKind::kEStop, 200'000'000}});
  auto d = r.Driver();
  d->Connect(2000ms);
  d->Send(Follow(1, 1.0));
  const auto failed = PollUntil(*d, K::kFailed);
  ASSERT_TRUE(failed.has_value());
  EXPECT_EQ(failed->fault, FaultKind::kEStop);
  EXPECT_EQ(failed->progress_ns, 200'000'000);
  EXPECT_TRUE(r.robot->State().estopped);
  // While engaged, nothing moves: a new command fails at once.
  d->Send(Follow(2, 0.1));
  const auto refused = PollUntil(*d, K::kFailed);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->command, 2u);
  EXPECT_EQ(refused->fault, FaultKind::kEStop);
  EXPECT_EQ(refused->progress_ns, 0);
  // A new connection stands for the operator's reset.
  const RobotHello h = d->Connect(2000ms);
  EXPECT_FALSE(h.estopped);
  ASSERT_TRUE(h.active.has_value());
  EXPECT_EQ(*h.active, 1u);
  EXPECT_EQ(h.active_progress_ns, 200'000'000);
  d->Send(Follow(2, 0.1));
  ASSERT_TRUE(PollUntil(*d, K::kDone).has_value());
}

TEST(DriversTcp, TimeoutFaultMakesPollTimeOutThenReconnectWorks) {
  Robot r(20, {{FaultKind::kTimeout, 200'000'000}});
  auto d = r.Driver("timeout_ms=500");
  d->Connect(2000ms);
  d->Send(Follow(1, 1.0));
  std::vector<RobotEvent> seen;
  const auto t0 = std::chrono::steady_clock::now();
  const auto err = PollUntilError(*d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kTimeout) << err->what();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  for (const auto& e : seen) EXPECT_NE(e.kind, K::kDone);
  const RobotHello h = d->Connect(2000ms);
  ASSERT_TRUE(h.active.has_value());
  EXPECT_EQ(h.active_progress_ns, 200'000'000);
  // Alive again: answers pings, so a quiet Poll just times out without an error.
  EXPECT_EQ(d->Poll(700ms), std::nullopt);
}

TEST(DriversTcp, FollowWhileMovingIsRejected) {
  Robot r(1);
  auto d = r.Driver();
  d->Connect(2000ms);
  d->Send(Follow(1, 10.0));
  ASSERT_TRUE(PollUntil(*d, K::kStarted).has_value());
  d->Send(Follow(2, 1.0));
  std::vector<RobotEvent> seen;
  const auto err = PollUntilError(*d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kProtocol);
  EXPECT_NE(std::string(err->what()).find("busy"), std::string::npos) << err->what();
}

TEST(DriversTcp, ConnectionRefusedIsADisconnect) {
  std::uint16_t port = 0;
  {
    asio::io_context io;
    asio::ip::tcp::acceptor a(io, {asio::ip::make_address("127.0.0.1"), 0});
    port = a.local_endpoint().port();
  }  // Closed: nothing listens there now.
  auto d = OpenDriver("tcp://127.0.0.1:" + std::to_string(port));
  try {
    d->Connect(1000ms);
    ADD_FAILURE() << "connected to a closed port";
  } catch (const DriverError& e) {
    EXPECT_EQ(e.fault, FaultKind::kDisconnect) << e.what();
  }
  EXPECT_THROW(d->Send(Follow(1, 1.0)), DriverError);
}

/// A raw client of the fake robot: connected, hello sent and answered.
asio::ip::tcp::socket RawClient(asio::io_context& io, const FakeRobot& robot) {
  asio::ip::tcp::socket s(io);
  s.connect({asio::ip::make_address("127.0.0.1"), robot.port()});
  asio::write(s, asio::buffer(Encode(ClientHello{kRobotProtocolVersion, "raw"})));
  return s;
}

/// Reads from `s` until the robot closes the connection or `limit`; the bytes read, and
/// whether the connection was closed.
std::pair<std::string, bool> ReadUntilClosed(asio::ip::tcp::socket& s,
                                             std::chrono::milliseconds limit) {
  std::string got;
  s.non_blocking(true);
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    char chunk[65536];
    asio::error_code ec;
    const std::size_t n = s.read_some(asio::buffer(chunk), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(1ms);
      continue;
    }
    if (ec) return {got, true};
    got.append(chunk, n);
  }
  return {got, false};
}

// The fake robot buffers at most one line of 1 MiB from a client: a longer one is answered
// with an error and the connection is closed.
TEST(DriversTcp, FakeRobotClosesAClientSendingAnOverlongLine) {
  Robot r(1.0);
  asio::io_context io;
  auto s = RawClient(io, *r.robot);
  asio::error_code ec;
  asio::write(s, asio::buffer(std::string(kMaxLineBytes + 128 * 1024, 'x')), ec);
  const auto [got, closed] = ReadUntilClosed(s, 5000ms);
  EXPECT_TRUE(closed);
  EXPECT_NE(got.find("\"type\":\"hello\""), std::string::npos) << got.substr(0, 300);
  EXPECT_NE(got.find("line exceeds 1048576 bytes; closing the connection"), std::string::npos)
      << got.substr(0, 600);
}

// A client that sends but never reads: the fake robot queues at most 16 MiB of answers for it,
// then drops the connection (it does not buffer without bound).
TEST(DriversTcp, FakeRobotDropsAClientThatDoesNotRead) {
  Robot r(1.0);
  asio::io_context io;
  auto s = RawClient(io, *r.robot);
  // Each malformed line is answered with an error of some 250 bytes: 160,000 of them ask for
  // ~40 MB of answers, far more than the socket buffers and the 16 MiB queue together.
  std::string bad;
  for (int i = 0; i < 160000; ++i) bad += "x\n";
  s.non_blocking(true);
  std::size_t sent = 0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            10s * robosched::testing::TimingSlack());
  bool dropped = false;
  while (sent < bad.size() && std::chrono::steady_clock::now() < deadline) {
    asio::error_code ec;
    sent += s.write_some(asio::buffer(bad.data() + sent, bad.size() - sent), ec);
    if (ec == asio::error::would_block) {
      std::this_thread::sleep_for(1ms);
    } else if (ec) {
      dropped = true;  // reset by the robot
      break;
    }
  }
  std::this_thread::sleep_for(200ms);
  const auto [got, closed] = ReadUntilClosed(s, 10000ms);
  EXPECT_TRUE(dropped || closed) << "the robot kept the connection";
  // What reached this side is what the kernel buffered, not the ~40 MB asked for.
  EXPECT_LT(got.size(), 16u * 1024 * 1024 + 8u * 1024 * 1024);
}

TEST(DriversTcp, SpecParsing) {
  const auto o = ParseTcpSpec("tcp://localhost:5050?timeout_ms=250");
  EXPECT_EQ(o.host, "localhost");
  EXPECT_EQ(o.port, 5050);
  EXPECT_EQ(o.read_timeout, 250ms);
  EXPECT_EQ(ParseTcpSpec("tcp://[::1]:7").host, "::1");
  EXPECT_THROW(ParseTcpSpec("tcp://host"), std::invalid_argument);
  EXPECT_THROW(ParseTcpSpec("tcp://host:0"), std::invalid_argument);
  EXPECT_THROW(ParseTcpSpec("tcp://host:70000"), std::invalid_argument);
  EXPECT_THROW(ParseTcpSpec("tcp://host:1?timeout_ms=x"), std::invalid_argument);
  EXPECT_THROW(ParseTcpSpec("tcp://host:1?speed=3"), std::invalid_argument);
  try {
    OpenDriver("serial:/dev/ttyUSB0");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tcp://HOST:PORT"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("plugin:PATH.so"), std::string::npos);
  }
}

TEST(DriversTcp, RandomFaultsArePortableAndSeeded) {
  const auto a = RandomFaults(7, 5, 60'000'000'000);
  const auto b = RandomFaults(7, 5, 60'000'000'000);
  ASSERT_EQ(a.size(), 5u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].at_ns, b[i].at_ns);
    EXPECT_GE(a[i].at_ns, 0);
    EXPECT_LT(a[i].at_ns, 60'000'000'000);
    if (i > 0) {
      EXPECT_LE(a[i - 1].at_ns, a[i].at_ns);
    }
  }
  EXPECT_NE(RandomFaults(8, 5, 60'000'000'000)[0].at_ns, a[0].at_ns);
  EXPECT_EQ(ParseFault("grasp@1.5").kind, FaultKind::kGrasp);
  EXPECT_EQ(ParseFault("grasp@1.5").at_ns, 1'500'000'000);
  EXPECT_THROW(ParseFault("fire@1"), std::invalid_argument);
  EXPECT_THROW(ParseFault("motion@-1"), std::invalid_argument);
  EXPECT_THROW(ParseFault("motion"), std::invalid_argument);
}

}  // namespace
}  // namespace robosched::drivers
