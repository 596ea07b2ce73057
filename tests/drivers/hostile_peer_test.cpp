// The TCP driver against hostile or broken robots, played by a raw TCP peer in the test:
// malformed lines, wrong versions, oversized lines, floods and silence all end in a DriverError
// of the documented kind, in bounded time and memory.
#include <gtest/gtest.h>

#include <atomic>

#include "drivers/driver_test_support.hpp"
#include "robosched/drivers/protocol.hpp"
#include "robosched/drivers/tcp_driver.hpp"

namespace robosched::drivers {
namespace {

using namespace std::chrono_literals;
using testing::HelloLine;
using testing::RawPeer;
using Clock = std::chrono::steady_clock;

TcpDriver Driver(const RawPeer& peer, std::chrono::milliseconds read_timeout = 1000ms,
                 std::size_t max_events = 1024) {
  TcpDriverOptions o = ParseTcpSpec(peer.spec());
  o.read_timeout = read_timeout;
  o.max_queued_events = max_events;
  return TcpDriver(o);
}

/// Connect fails with `kind` and a message holding each of `parts`.
void ExpectConnectFails(TcpDriver& d, FaultKind kind, const std::vector<std::string>& parts) {
  try {
    d.Connect(1000ms);
    ADD_FAILURE() << "Connect succeeded";
  } catch (const DriverError& e) {
    EXPECT_EQ(e.fault, kind) << e.what();
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << p << " not in " << e.what();
  }
}

TEST(DriversHostilePeer, SendsTheClientHelloFirst) {
  std::string first;
  {
    RawPeer peer([&](asio::ip::tcp::socket& s) {
      std::string buf;
      first = RawPeer::ReadLine(s, buf);
      RawPeer::Write(s, HelloLine());
      RawPeer::Drain(s);
    });
    auto d = Driver(peer);
    d.Connect(1000ms);
    d.Close();
  }
  const auto m = DecodeClientMessage(first);
  EXPECT_EQ(std::get<ClientHello>(m).client, "robosched");
}

TEST(DriversHostilePeer, WrongVersionHelloNamesBothVersions) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    std::string buf;
    RawPeer::ReadLine(s, buf);
    RawPeer::Write(s, HelloLine(2));
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  ExpectConnectFails(d, FaultKind::kProtocol, {"peer speaks v=2", "this build speaks v=1"});
}

TEST(DriversHostilePeer, RobotRejectingTheHelloIsAProtocolError) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    std::string buf;
    RawPeer::ReadLine(s, buf);
    RawPeer::Write(s, Encode(PeerError{"protocol version mismatch: peer speaks v=1, this build "
                                       "speaks v=3",
                                       0}));
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  ExpectConnectFails(d, FaultKind::kProtocol, {"rejected", "v=3"});
}

TEST(DriversHostilePeer, EventBeforeHelloIsAProtocolError) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    RawPeer::Write(s, "{\"v\":1,\"type\":\"object_gone\",\"object\":\"x\"}\n");
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  ExpectConnectFails(d, FaultKind::kProtocol, {"did not start with hello"});
}

TEST(DriversHostilePeer, ClosingBeforeHelloIsADisconnect) {
  RawPeer peer([](asio::ip::tcp::socket& s) { s.close(); });
  auto d = Driver(peer);
  ExpectConnectFails(d, FaultKind::kDisconnect, {"127.0.0.1"});  // "closed" or "reset"
}

TEST(DriversHostilePeer, MalformedLineAfterHelloIsAProtocolError) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    RawPeer::Write(s, HelloLine());
    RawPeer::Write(s,
                   "{\"v\":1,\"type\":\"done\",\"command\":1,\"progress_ns\":0,\"sample\":0,"
                   "\"gripper_done\":0}\n");
    RawPeer::Write(s, "this is not json\n");
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  d.Connect(1000ms);
  std::vector<RobotEvent> seen;
  const auto err = testing::PollUntilError(d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kProtocol);
  EXPECT_NE(std::string(err->what()).find("malformed JSON"), std::string::npos) << err->what();
  EXPECT_NE(std::string(err->what()).find("'this is not json'"), std::string::npos);
  // The good event before it was still delivered.
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].kind, RobotEvent::Kind::kDone);
}

TEST(DriversHostilePeer, OversizedLineFailsWithoutBufferingMoreThanTheLimit) {
  RawPeer peer([&](asio::ip::tcp::socket& s) {
    std::string buf;
    RawPeer::ReadLine(s, buf);  // Unread bytes at close would make it a reset.
    RawPeer::Write(s, HelloLine());
    const std::string chunk(64 * 1024, 'x');
    asio::error_code ec;
    for (int i = 0; i < 64 && !ec; ++i) {  // Up to 4 MiB with no '\n'.
      asio::write(s, asio::buffer(chunk), ec);
    }
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  d.Connect(1000ms);
  std::size_t max_buffered = 0;
  std::optional<DriverError> err;
  const auto deadline = Clock::now() + 5s;
  try {
    while (Clock::now() < deadline) {
      d.Poll(20ms);
      max_buffered = std::max(max_buffered, d.buffered_bytes());
    }
  } catch (const DriverError& e) {
    err = e;
  }
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kProtocol);
  EXPECT_NE(std::string(err->what()).find("longer than 1048576 bytes"), std::string::npos)
      << err->what();
  EXPECT_LE(max_buffered, kMaxLineBytes);
  EXPECT_EQ(d.buffered_bytes(), 0u);
  d.Close();
}

// A robot that greets and then stops reading: once the socket buffers are full, Send gives up
// after timeout_ms with kTimeout (it does not block).
TEST(DriversHostilePeer, PeerNotReadingMakesSendTimeOut) {
  std::atomic<bool> done{false};
  RawPeer peer([&](asio::ip::tcp::socket& s) {
    std::string buf;
    RawPeer::ReadLine(s, buf);
    RawPeer::Write(s, HelloLine());
    const auto until = Clock::now() + 20s;
    while (!done && Clock::now() < until) std::this_thread::sleep_for(5ms);
  });
  auto d = Driver(peer, 300ms);
  d.Connect(1000ms);
  const RobotCommand big = testing::Follow(1, 10.0, 5000);  // some 0.5 MB a line
  std::optional<DriverError> err;
  const auto t0 = Clock::now();
  try {
    for (int i = 0; i < 400 && Clock::now() - t0 < 15s; ++i) {
      const auto t = Clock::now();
      d.Send(big);
      EXPECT_LT(Clock::now() - t, 1000ms) << "a Send waited longer than its bound";
    }
  } catch (const DriverError& e) {
    err = e;
  }
  done = true;
  ASSERT_TRUE(err.has_value()) << "200 MB went into a robot that reads nothing";
  EXPECT_EQ(err->fault, FaultKind::kTimeout) << err->what();
  EXPECT_NE(std::string(err->what()).find("did not take"), std::string::npos) << err->what();
  EXPECT_NE(std::string(err->what()).find("within 300 ms"), std::string::npos) << err->what();
}

TEST(DriversHostilePeer, FloodOfUndroppableEventsIsRefused) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    RawPeer::Write(s, HelloLine());
    std::string flood;
    for (int i = 0; i < 5000; ++i)
      flood += "{\"v\":1,\"type\":\"object_gone\",\"object\":\"o" + std::to_string(i) + "\"}\n";
    asio::error_code ec;
    asio::write(s, asio::buffer(flood), ec);
    RawPeer::Drain(s);
  });
  auto d = Driver(peer, 1000ms, 16);
  d.Connect(1000ms);
  std::vector<RobotEvent> seen;
  const auto err = testing::PollUntilError(d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kProtocol);
  EXPECT_NE(std::string(err->what()).find("floods"), std::string::npos) << err->what();
  EXPECT_LT(seen.size(), 5000u);
  EXPECT_LE(d.queued_events(), 16u);
}

TEST(DriversHostilePeer, FloodOfProgressIsCoalesced) {
  constexpr int kN = 100000;
  RawPeer peer([](asio::ip::tcp::socket& s) {
    RawPeer::Write(s, HelloLine());
    std::string flood;
    for (int i = 0; i < kN; ++i)
      flood += "{\"v\":1,\"type\":\"progress\",\"command\":1,\"progress_ns\":" + std::to_string(i) +
               ",\"sample\":" + std::to_string(i) + "}\n";
    flood += "{\"v\":1,\"type\":\"done\",\"command\":1,\"progress_ns\":" + std::to_string(kN) +
             ",\"sample\":" + std::to_string(kN - 1) + ",\"gripper_done\":0}\n";
    asio::error_code ec;
    asio::write(s, asio::buffer(flood), ec);
    RawPeer::Drain(s);
  });
  auto d = Driver(peer, 1000ms, 16);
  d.Connect(1000ms);
  std::vector<RobotEvent> seen;
  const auto done = testing::PollUntil(d, RobotEvent::Kind::kDone, &seen);
  ASSERT_TRUE(done.has_value());
  ASSERT_GE(seen.size(), 2u);
  EXPECT_LT(seen.size(), static_cast<std::size_t>(kN) / 10);  // Coalesced, not one by one.
  const RobotEvent& last_progress = seen[seen.size() - 2];
  EXPECT_EQ(last_progress.kind, RobotEvent::Kind::kProgress);
  EXPECT_EQ(last_progress.sample, static_cast<std::size_t>(kN - 1));
  for (std::size_t i = 1; i + 1 < seen.size(); ++i) EXPECT_GT(seen[i].sample, seen[i - 1].sample);
  d.Close();
}

TEST(DriversHostilePeer, SilentPeerMakesConnectTimeOut) {
  RawPeer peer([](asio::ip::tcp::socket& s) { RawPeer::Drain(s); });
  auto d = Driver(peer);
  const auto t0 = Clock::now();
  try {
    d.Connect(300ms);
    ADD_FAILURE() << "Connect succeeded";
  } catch (const DriverError& e) {
    EXPECT_EQ(e.fault, FaultKind::kTimeout) << e.what();
    EXPECT_NE(std::string(e.what()).find("no hello"), std::string::npos) << e.what();
  }
  EXPECT_LT(Clock::now() - t0, 5s);  // Returns; does not hang.
}

TEST(DriversHostilePeer, PeerSilentAfterHelloMakesPollTimeOutAfterPinging) {
  std::string received;
  {
    RawPeer peer([&](asio::ip::tcp::socket& s) {
      std::string buf;
      RawPeer::ReadLine(s, buf);
      RawPeer::Write(s, HelloLine());
      RawPeer::Drain(s, &received);
    });
    auto d = Driver(peer, 300ms);
    d.Connect(1000ms);
    const auto t0 = Clock::now();
    std::optional<DriverError> err;
    try {
      while (Clock::now() - t0 < 5s) EXPECT_EQ(d.Poll(100ms), std::nullopt);
    } catch (const DriverError& e) {
      err = e;
    }
    ASSERT_TRUE(err.has_value());
    EXPECT_EQ(err->fault, FaultKind::kTimeout) << err->what();
    EXPECT_GE(Clock::now() - t0, 250ms);  // Not before the read timeout (generous).
  }
  EXPECT_NE(received.find("\"type\":\"ping\""), std::string::npos) << received;
}

TEST(DriversHostilePeer, EventsBeforeTheCloseAreDeliveredThenDisconnect) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    std::string buf;
    RawPeer::ReadLine(s, buf);  // Unread bytes at close would make it a reset.
    RawPeer::Write(s, HelloLine());
    RawPeer::Write(s,
                   "{\"v\":1,\"type\":\"failed\",\"command\":3,\"progress_ns\":10,"
                   "\"sample\":0,\"gripper_done\":0,\"fault\":\"motion\",\"reason\":\"limit\"}\n");
    s.close();
  });
  auto d = Driver(peer);
  d.Connect(1000ms);
  std::this_thread::sleep_for(100ms);
  // Sending into the closed connection may fail or not; it never loses the event.
  try {
    d.Send(testing::Follow(4, 1.0));
  } catch (const DriverError& e) {
    EXPECT_EQ(e.fault, FaultKind::kDisconnect) << e.what();
  }
  std::vector<RobotEvent> seen;
  const auto err = testing::PollUntilError(d, &seen);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kDisconnect);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].fault, FaultKind::kMotion);
  EXPECT_EQ(seen[0].reason, "limit");
}

TEST(DriversHostilePeer, ErrorMessageFromTheRobotIsAProtocolError) {
  RawPeer peer([](asio::ip::tcp::socket& s) {
    RawPeer::Write(s, HelloLine());
    RawPeer::Write(s, Encode(PeerError{"follow 9: busy", 9}));
    RawPeer::Drain(s);
  });
  auto d = Driver(peer);
  d.Connect(1000ms);
  const auto err = testing::PollUntilError(d, nullptr);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->fault, FaultKind::kProtocol);
  EXPECT_NE(std::string(err->what()).find("follow 9: busy"), std::string::npos);
}

}  // namespace
}  // namespace robosched::drivers
