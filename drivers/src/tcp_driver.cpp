#include "robosched/drivers/tcp_driver.hpp"

#include <algorithm>
#include <array>
#include <asio.hpp>
#include <charconv>
#include <deque>
#include <stdexcept>

#include "robosched/drivers/protocol.hpp"

namespace robosched::drivers {

TcpDriverOptions ParseTcpSpec(const std::string& spec) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("bad driver spec '" + spec + "': " + why +
                                 " (expected tcp://HOST:PORT[?timeout_ms=N])");
  };
  const std::string prefix = "tcp://";
  if (spec.rfind(prefix, 0) != 0) throw bad("does not start with tcp://");
  std::string rest = spec.substr(prefix.size());
  std::string query;
  if (const auto q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) throw bad("no HOST:PORT");
  TcpDriverOptions o;
  o.host = rest.substr(0, colon);
  if (o.host.front() == '[') {
    if (o.host.back() != ']') throw bad("unbalanced [ ] around an IPv6 address");
    o.host = o.host.substr(1, o.host.size() - 2);
  }
  const std::string port = rest.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || end != port.data() + port.size() || value == 0 || value > 65535)
    throw bad("PORT must be a number in 1..65535");
  o.port = static_cast<std::uint16_t>(value);
  std::size_t pos = 0;
  while (pos < query.size()) {
    auto amp = query.find('&', pos);
    if (amp == std::string::npos) amp = query.size();
    const std::string item = query.substr(pos, amp - pos);
    pos = amp + 1;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string val = eq == std::string::npos ? "" : item.substr(eq + 1);
    if (key == "timeout_ms") {
      long long ms = 0;
      const auto [e2, ec2] = std::from_chars(val.data(), val.data() + val.size(), ms);
      if (ec2 != std::errc() || e2 != val.data() + val.size() || ms <= 0 || ms > 86400000)
        throw bad("timeout_ms must be a number of milliseconds in 1..86400000");
      o.read_timeout = std::chrono::milliseconds(ms);
    } else {
      throw bad("unknown option '" + key + "' (accepted: timeout_ms)");
    }
  }
  return o;
}

namespace {
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;
/// Bytes read per read; also how far a partial line may exceed kMaxLineBytes before it fails.
constexpr std::size_t kChunkBytes = 64 * 1024;
/// Read completions handled per Poll before returning (a flooding peer cannot pin Poll).
constexpr int kMaxReadsPerPoll = 64;
}  // namespace

struct TcpDriver::Impl {
  explicit Impl(TcpDriverOptions o) : options(std::move(o)), socket(io), resolver(io) {}

  TcpDriverOptions options;
  asio::io_context io;
  tcp::socket socket;
  tcp::resolver resolver;
  std::uint64_t generation = 0;  ///< Handlers of an older connection do nothing.
  bool connected = false;
  bool reading = false;
  bool writing = false;
  std::array<char, kChunkBytes> chunk{};
  std::string buffer;  ///< Bytes of an incomplete line.
  std::deque<std::string> out;
  std::deque<RobotEvent> queue;
  std::size_t dropped = 0;
  std::size_t received = 0;
  std::optional<DriverError> failure;  ///< Thrown once the queue is drained.
  std::optional<RobotHello> hello;     ///< Set when the robot's hello arrived.
  bool awaiting_hello = false;
  Clock::time_point last_rx;
  Clock::time_point last_ping;
  std::uint64_t ping_seq = 0;

  std::string Where() const { return "tcp://" + options.host + ":" + std::to_string(options.port); }

  void Fail(FaultKind kind, const std::string& what) {
    if (failure) return;
    failure.emplace(kind, what);
    asio::error_code ec;
    socket.close(ec);
    connected = false;
  }

  void Enqueue(const RobotEvent& e) {
    if (e.kind == RobotEvent::Kind::kProgress) {
      if (!queue.empty() && queue.back().kind == RobotEvent::Kind::kProgress &&
          queue.back().command == e.command) {
        queue.back() = e;
        return;
      }
      if (queue.size() >= options.max_queued_events) {
        ++dropped;
        return;
      }
    } else if (queue.size() >= options.max_queued_events) {
      Fail(FaultKind::kProtocol, "robot at " + Where() + " floods: more than " +
                                     std::to_string(options.max_queued_events) +
                                     " undelivered events");
      return;
    }
    queue.push_back(e);
  }

  void OnLine(std::string_view line) {
    RobotMessage m;
    try {
      m = DecodeRobotMessage(line);
    } catch (const ProtocolError& e) {
      Fail(FaultKind::kProtocol, "robot at " + Where() + " broke the protocol: " + e.what());
      return;
    }
    if (const auto* h = std::get_if<RobotHello>(&m)) {
      if (!awaiting_hello) {
        Fail(FaultKind::kProtocol, "robot at " + Where() + " sent an unexpected hello");
        return;
      }
      awaiting_hello = false;
      hello = *h;
      return;
    }
    if (const auto* err = std::get_if<PeerError>(&m)) {
      Fail(FaultKind::kProtocol, "robot at " + Where() + " rejected a message: " + err->reason);
      return;
    }
    if (awaiting_hello) {
      Fail(FaultKind::kProtocol,
           "robot at " + Where() + " did not start with hello: " + LinePrefix(line));
      return;
    }
    if (const auto* e = std::get_if<RobotEvent>(&m)) {
      ++received;
      Enqueue(*e);
    }
    // Pong: liveness only (last_rx is updated for every byte).
  }

  void OnBytes(std::size_t n) {
    const std::size_t scan = buffer.size();
    buffer.append(chunk.data(), n);
    std::size_t start = 0;
    for (auto nl = buffer.find('\n', scan); nl != std::string::npos;
         nl = buffer.find('\n', start)) {
      OnLine(std::string_view(buffer).substr(start, nl - start));
      start = nl + 1;
      if (failure) break;
    }
    buffer.erase(0, start);
    if (!failure && buffer.size() > kMaxLineBytes)
      Fail(FaultKind::kProtocol, "robot at " + Where() + " sent a line longer than " +
                                     std::to_string(kMaxLineBytes) +
                                     " bytes: " + LinePrefix(buffer));
    if (failure) buffer.clear();
  }

  void StartRead() {
    if (reading || !connected || failure) return;
    reading = true;
    const auto gen = generation;
    socket.async_read_some(
        asio::buffer(chunk), [this, gen](const asio::error_code& ec, std::size_t n) {
          if (gen != generation) return;
          reading = false;
          if (ec) {
            if (ec == asio::error::operation_aborted) return;
            Fail(FaultKind::kDisconnect,
                 ec == asio::error::eof ? "robot at " + Where() + " closed the connection"
                                        : "connection to " + Where() + " lost: " + ec.message());
            return;
          }
          last_rx = Clock::now();
          OnBytes(n);
          StartRead();
        });
  }

  void PumpWrites() {
    if (writing || out.empty() || !connected || failure) return;
    writing = true;
    const auto gen = generation;
    auto line = std::make_shared<std::string>(std::move(out.front()));
    out.pop_front();
    asio::async_write(
        socket, asio::buffer(*line), [this, gen, line](const asio::error_code& ec, std::size_t) {
          if (gen != generation) return;
          writing = false;
          if (ec) {
            if (ec != asio::error::operation_aborted)
              Fail(FaultKind::kDisconnect, "connection to " + Where() + " lost: " + ec.message());
            return;
          }
          PumpWrites();
        });
  }

  /// Runs handlers until `done()` or the deadline; false on the deadline.
  template <class Done>
  bool RunUntil(Done&& done, Clock::time_point deadline) {
    while (!done()) {
      const auto now = Clock::now();
      if (now >= deadline) return false;
      io.restart();
      io.run_one_for(deadline - now);
    }
    return true;
  }

  void Reset() noexcept {
    ++generation;
    asio::error_code ec;
    socket.close(ec);
    try {
      resolver.cancel();
      io.restart();
      io.poll();     // Aborted handlers of the old connection run now and do nothing.
    } catch (...) {  // Handlers of old connections do not throw; nothing to report here.
    }
    connected = reading = writing = awaiting_hello = false;
    buffer.clear();
    buffer.shrink_to_fit();
    out.clear();
    queue.clear();
    failure.reset();
    hello.reset();
  }

  [[noreturn]] void ThrowFailure() {
    const DriverError e = *failure;
    Reset();
    throw e;
  }

  RobotHello Connect(std::chrono::milliseconds timeout) {
    Reset();
    const auto deadline = Clock::now() + timeout;
    const auto ms = std::to_string(timeout.count());
    // Resolve (numeric addresses need no look-up).
    std::vector<tcp::endpoint> endpoints;
    asio::error_code ec;
    const auto address = asio::ip::make_address(options.host, ec);
    if (!ec) {
      endpoints.emplace_back(address, options.port);
    } else {
      bool resolved = false;
      asio::error_code rec;
      resolver.async_resolve(options.host, std::to_string(options.port),
                             [&](const asio::error_code& e, tcp::resolver::results_type r) {
                               resolved = true;
                               rec = e;
                               for (const auto& x : r) endpoints.push_back(x.endpoint());
                             });
      if (!RunUntil([&] { return resolved; }, deadline)) {
        Reset();
        throw DriverError(FaultKind::kTimeout,
                          "resolving " + options.host + " timed out after " + ms + " ms");
      }
      if (rec || endpoints.empty())
        throw DriverError(FaultKind::kDisconnect,
                          "cannot resolve " + options.host + ": " + rec.message());
    }
    // Connect.
    bool done = false;
    asio::error_code cec;
    asio::async_connect(socket, endpoints, [&](const asio::error_code& e, const tcp::endpoint&) {
      done = true;
      cec = e;
    });
    if (!RunUntil([&] { return done; }, deadline)) {
      Reset();
      throw DriverError(FaultKind::kTimeout,
                        "connecting to " + Where() + " timed out after " + ms + " ms");
    }
    if (cec) {
      Reset();
      throw DriverError(FaultKind::kDisconnect,
                        "cannot connect to " + Where() + ": " + cec.message());
    }
    socket.set_option(tcp::no_delay(true), ec);
    connected = true;
    awaiting_hello = true;
    last_rx = last_ping = Clock::now();
    out.push_back(Encode(ClientHello{kRobotProtocolVersion, options.client_name}));
    PumpWrites();
    StartRead();
    if (!RunUntil([&] { return hello.has_value() || failure.has_value(); }, deadline)) {
      Reset();
      throw DriverError(FaultKind::kTimeout,
                        "no hello from the robot at " + Where() + " within " + ms + " ms");
    }
    if (!hello) ThrowFailure();
    return *hello;
  }

  void Send(const RobotCommand& command) {
    const std::string line = Encode(command);  // Validates; throws ProtocolError, nothing sent.
    if (failure) throw DriverError(*failure);  // Events before it stay for Poll.
    if (!connected) throw DriverError(FaultKind::kDisconnect, "not connected to " + Where());
    out.push_back(line);
    PumpWrites();
    const auto deadline = Clock::now() + options.read_timeout;
    if (!RunUntil([&] { return (out.empty() && !writing) || failure.has_value(); }, deadline)) {
      Reset();
      throw DriverError(FaultKind::kTimeout,
                        "the robot at " + Where() + " did not take a " +
                            std::to_string(line.size()) + "-byte line within " +
                            std::to_string(options.read_timeout.count()) + " ms");
    }
    if (failure && out.empty() && !writing) {
      // The line went out; a failure seen while sending is reported by Poll after the events.
      return;
    }
    if (failure) throw DriverError(*failure);  // Events before it stay for Poll.
  }

  std::optional<RobotEvent> Poll(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    if (!connected && queue.empty() && !failure)
      throw DriverError(FaultKind::kDisconnect, "not connected to " + Where());
    for (;;) {
      // Take what has arrived: one completion when events are waiting (so a peer sending
      // faster than the coordinator polls fills the bounded queue), else until an event came.
      io.restart();
      if (!queue.empty()) {
        io.poll_one();
      } else {
        for (int i = 0; i < kMaxReadsPerPoll && queue.empty() && io.poll_one() > 0; ++i) {
        }
      }
      if (!queue.empty()) {
        RobotEvent e = std::move(queue.front());
        queue.pop_front();
        return e;
      }
      if (failure) ThrowFailure();
      const auto now = Clock::now();
      const auto silence = now - last_rx;
      if (silence >= options.read_timeout) {
        const std::string what = "no answer from the robot at " + Where() + " for " +
                                 std::to_string(options.read_timeout.count()) + " ms";
        Reset();
        throw DriverError(FaultKind::kTimeout, what);
      }
      const auto ping_every = options.read_timeout / 3;
      if (silence >= ping_every && now - last_ping >= ping_every) {
        last_ping = now;
        out.push_back(Encode(Ping{++ping_seq}));
        PumpWrites();
        continue;
      }
      if (now >= deadline) return std::nullopt;
      auto wake = std::min(deadline, last_rx + options.read_timeout);
      wake = std::min(wake, std::max(last_rx, last_ping) + ping_every);
      if (wake <= now) wake = now + std::chrono::milliseconds(1);
      io.restart();
      io.run_one_until(wake);
    }
  }
};

TcpDriver::TcpDriver(TcpDriverOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
TcpDriver::~TcpDriver() { Close(); }

std::string TcpDriver::Describe() const { return impl_->Where(); }
RobotHello TcpDriver::Connect(std::chrono::milliseconds timeout) { return impl_->Connect(timeout); }
void TcpDriver::Send(const RobotCommand& command) { impl_->Send(command); }
std::optional<RobotEvent> TcpDriver::Poll(std::chrono::milliseconds timeout) {
  return impl_->Poll(timeout);
}
void TcpDriver::Close() noexcept { impl_->Reset(); }
std::size_t TcpDriver::buffered_bytes() const { return impl_->buffer.size(); }
std::size_t TcpDriver::queued_events() const { return impl_->queue.size(); }
std::size_t TcpDriver::dropped_progress() const { return impl_->dropped; }
std::size_t TcpDriver::received_events() const { return impl_->received; }

}  // namespace robosched::drivers
