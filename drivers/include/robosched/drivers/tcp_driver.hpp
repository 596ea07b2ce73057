#pragma once
/// @file tcp_driver.hpp
/// A RobotDriver that speaks the line protocol (docs/protocol.md) over one TCP connection to
/// the host and port it is given; it listens on nothing. Single-threaded: every method runs the
/// driver's own asio io_context on the caller's thread, bounded by a deadline. No threads.
///
/// Errors (DriverError::fault):
///  - Connect: kDisconnect (refused, closed before hello), kTimeout (no connection or no hello
///    within the timeout), kProtocol (bad hello, wrong version, the robot answered `error`).
///  - Poll: returns queued events first; then kDisconnect when the robot closed the connection,
///    kTimeout when nothing at all (not even a `pong` to the driver's `ping`) came for
///    `read_timeout`, kProtocol for a bad line, an oversized line, an `error` from the robot,
///    or a flood of undroppable events beyond `max_queued_events`.
///  - Send: kDisconnect (not connected / lost), kTimeout (the robot did not take the bytes
///    within `read_timeout`), kProtocol (the command breaks the protocol's rules; nothing sent).
/// After any error the connection is closed; events received before it stay available to Poll,
/// which reports the error once they are drained. Reconnect with Connect (which closes first).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "robosched/sim/robot_interface.hpp"

namespace robosched::drivers {

struct TcpDriverOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  /// Liveness: Poll fails with kTimeout after this long without a byte from the robot; the
  /// driver sends a `ping` whenever a third of it passed in silence. Also bounds each Send.
  std::chrono::milliseconds read_timeout{2000};
  /// Undelivered events held at most. Progress events are coalesced (a newer progress of the
  /// same command replaces the one queued last) and dropped when the queue is full; any other
  /// event beyond the bound is a kProtocol error ("peer floods").
  std::size_t max_queued_events = 4096;
  std::string client_name = "robosched";
};

/// Parses "tcp://HOST:PORT[?timeout_ms=N]" (HOST a name, an IPv4 address or [IPv6]). Throws
/// std::invalid_argument explaining the form.
TcpDriverOptions ParseTcpSpec(const std::string& spec);

class TcpDriver final : public RobotDriver {
 public:
  explicit TcpDriver(TcpDriverOptions options);
  ~TcpDriver() override;
  TcpDriver(const TcpDriver&) = delete;
  TcpDriver& operator=(const TcpDriver&) = delete;

  std::string Describe() const override;
  RobotHello Connect(std::chrono::milliseconds timeout) override;
  void Send(const RobotCommand& command) override;
  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) override;
  void Close() noexcept override;

  /// Bytes of an incomplete line held (never more than kMaxLineBytes + one read chunk).
  std::size_t buffered_bytes() const;
  /// Events received and not yet handed out by Poll.
  std::size_t queued_events() const;
  /// Progress events dropped because the queue was full.
  std::size_t dropped_progress() const;
  /// Events decoded since construction (delivered, coalesced or dropped).
  std::size_t received_events() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robosched::drivers
