#pragma once
/// @file driver_test_support.hpp
/// Helpers of the driver tests: commands, events collected until a condition, a raw TCP peer
/// scripted by the test (for hostile robots), and the fake robot's log.

#include <gtest/gtest.h>
#include <unistd.h>

#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "robosched/drivers/protocol.hpp"
#include "robosched/sim/robot_interface.hpp"

namespace robosched::drivers::testing {

using namespace std::chrono_literals;

/// One commanded waypoint (named through RobotCommand, whatever the interface calls it).
using Sample = decltype(RobotCommand::samples)::value_type;

inline Pose PoseAt(double x, double y, double z) {
  Pose p;
  p.position = Eigen::Vector3d(x, y, z);
  p.orientation = Eigen::Quaterniond(std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5));
  return p;
}

/// A follow of `seconds` with `n` samples evenly spaced (n >= 1) and the given gripper steps.
inline RobotCommand Follow(std::uint64_t id, double seconds, int n = 3,
                           std::vector<GripperStep> gripper = {}) {
  RobotCommand c;
  c.kind = RobotCommand::Kind::kFollow;
  c.id = id;
  c.label = "test#" + std::to_string(id);
  c.duration_ns = static_cast<std::int64_t>(std::llround(seconds * 1e9));
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.t_ns = n == 1 ? c.duration_ns : c.duration_ns * i / (n - 1);
    s.pose = PoseAt(0.4 + 0.01 * i, -0.2 + 0.003 * i, 0.3 + 1e-3 / 3.0 * i);
    c.samples.push_back(s);
  }
  c.gripper = std::move(gripper);
  return c;
}

inline RobotCommand Stop(std::uint64_t id) {
  RobotCommand c;
  c.kind = RobotCommand::Kind::kStop;
  c.id = id;
  return c;
}

/// What is left of `c` after `progress_ns` with `gripper_done` steps done, times from 0 (what
/// the executor sends to resume; the same id).
inline RobotCommand Remainder(const RobotCommand& c, std::int64_t progress_ns,
                              std::size_t gripper_done) {
  RobotCommand r = c;
  r.samples.clear();
  r.gripper.clear();
  std::size_t first = 0;
  while (first + 1 < c.samples.size() && c.samples[first + 1].t_ns <= progress_ns) ++first;
  Sample start = c.samples[first];
  start.t_ns = 0;
  r.samples.push_back(start);
  std::vector<std::size_t> index(c.samples.size(), 0);
  for (std::size_t i = first + 1; i < c.samples.size(); ++i) {
    Sample s = c.samples[i];
    s.t_ns -= progress_ns;
    index[i] = r.samples.size();
    r.samples.push_back(s);
  }
  for (std::size_t k = gripper_done; k < c.gripper.size(); ++k) {
    GripperStep g = c.gripper[k];
    g.t_ns = std::max<std::int64_t>(0, g.t_ns - progress_ns);
    g.after_sample = g.after_sample <= first ? 0 : index[g.after_sample];
    r.gripper.push_back(g);
  }
  r.duration_ns = c.duration_ns - progress_ns;
  return r;
}

/// Polls until an event of `kind` (returned) or `limit`; every event seen lands in `seen`.
inline std::optional<RobotEvent> PollUntil(RobotDriver& d, RobotEvent::Kind kind,
                                           std::vector<RobotEvent>* seen = nullptr,
                                           std::chrono::milliseconds limit = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    auto e = d.Poll(50ms);
    if (!e) continue;
    if (seen != nullptr) seen->push_back(*e);
    if (e->kind == kind) return e;
  }
  return std::nullopt;
}

/// Polls until the driver throws; returns the error (or fails the test after `limit`).
inline std::optional<DriverError> PollUntilError(RobotDriver& d, std::vector<RobotEvent>* seen,
                                                 std::chrono::milliseconds limit = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  try {
    while (std::chrono::steady_clock::now() < deadline) {
      auto e = d.Poll(50ms);
      if (e && seen != nullptr) seen->push_back(*e);
    }
  } catch (const DriverError& e) {
    return e;
  }
  return std::nullopt;
}

/// A raw TCP peer on 127.0.0.1: accepts one connection and runs `script` on it (blocking asio)
/// on its own thread, joined by the destructor. Errors in the script end it quietly.
class RawPeer {
 public:
  explicit RawPeer(std::function<void(asio::ip::tcp::socket&)> script)
      : acceptor_(io_, asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {
    port_ = acceptor_.local_endpoint().port();
    thread_ = std::thread([this, script = std::move(script)] {
      try {
        asio::ip::tcp::socket s(io_);
        acceptor_.accept(s);
        script(s);
      } catch (const std::exception&) {
      }
    });
  }
  ~RawPeer() {
    asio::error_code ec;
    if (thread_.joinable()) thread_.join();
    acceptor_.close(ec);
  }
  std::string spec(const std::string& query = "") const {
    return "tcp://127.0.0.1:" + std::to_string(port_) + (query.empty() ? "" : "?" + query);
  }
  std::uint16_t port() const { return port_; }

  /// Reads one line (without '\n') from `s`, blocking; "" at EOF.
  static std::string ReadLine(asio::ip::tcp::socket& s, std::string& buffer) {
    for (;;) {
      const auto nl = buffer.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer.substr(0, nl);
        buffer.erase(0, nl + 1);
        return line;
      }
      char chunk[4096];
      asio::error_code ec;
      const std::size_t n = s.read_some(asio::buffer(chunk), ec);
      if (ec) return "";
      buffer.append(chunk, n);
    }
  }
  static void Write(asio::ip::tcp::socket& s, const std::string& text) {
    asio::write(s, asio::buffer(text));
  }
  /// Reads until the other side closes.
  static void Drain(asio::ip::tcp::socket& s, std::string* seen = nullptr) {
    char chunk[4096];
    asio::error_code ec;
    for (;;) {
      const std::size_t n = s.read_some(asio::buffer(chunk), ec);
      if (ec) return;
      if (seen != nullptr) seen->append(chunk, n);
    }
  }

 private:
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

/// A robot on 127.0.0.1 that accepts one connection after another (as a reconnecting client
/// makes them) and runs `script` on each, with the connection's number (from 1), on its own
/// thread (the script gets the robot for its bounded reads and writes). Every read is bounded
/// (ReadLine gives up after `read_limit`), so the thread always ends; the destructor stops
/// accepting and joins it.
class ScriptedRobot {
 public:
  using Script = std::function<void(ScriptedRobot&, asio::ip::tcp::socket&, int connection)>;
  explicit ScriptedRobot(Script script)
      : acceptor_(io_, asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {
    port_ = acceptor_.local_endpoint().port();
    acceptor_.non_blocking(true);
    thread_ = std::thread([this, script = std::move(script)] {
      while (!stop_) {
        asio::ip::tcp::socket s(io_);
        asio::error_code ec;
        acceptor_.accept(s, ec);
        if (ec) {
          std::this_thread::sleep_for(2ms);
          continue;
        }
        const int n = ++connections_;
        try {
          s.non_blocking(true);
          script(*this, s, n);
        } catch (const std::exception&) {
        }
        s.close(ec);
      }
    });
  }
  ~ScriptedRobot() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    asio::error_code ec;
    acceptor_.close(ec);
  }
  ScriptedRobot(const ScriptedRobot&) = delete;
  ScriptedRobot& operator=(const ScriptedRobot&) = delete;

  std::string spec(const std::string& query = "") const {
    return "tcp://127.0.0.1:" + std::to_string(port_) + (query.empty() ? "" : "?" + query);
  }
  /// Connections accepted so far.
  int connections() const { return connections_; }

  /// Reads one line (without '\n'); "" when the client closed, after `limit`, or on stop.
  std::string ReadLine(asio::ip::tcp::socket& s, std::string& buffer,
                       std::chrono::milliseconds limit = 5000ms) const {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (;;) {
      const auto nl = buffer.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer.substr(0, nl);
        buffer.erase(0, nl + 1);
        return line;
      }
      if (stop_ || std::chrono::steady_clock::now() >= deadline) return "";
      char chunk[4096];
      asio::error_code ec;
      const std::size_t n = s.read_some(asio::buffer(chunk), ec);
      if (ec == asio::error::would_block) {
        std::this_thread::sleep_for(1ms);
        continue;
      }
      if (ec) return "";
      buffer.append(chunk, n);
    }
  }
  /// Writes all of `text` (bounded: gives up after 5 s or on an error).
  void Write(asio::ip::tcp::socket& s, const std::string& text) const {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    std::size_t at = 0;
    while (at < text.size() && !stop_ && std::chrono::steady_clock::now() < deadline) {
      asio::error_code ec;
      at += s.write_some(asio::buffer(text.data() + at, text.size() - at), ec);
      if (ec == asio::error::would_block) {
        std::this_thread::sleep_for(1ms);
      } else if (ec) {
        return;
      }
    }
  }
  /// Reads and ignores lines until the client closes (or `limit`).
  void Drain(asio::ip::tcp::socket& s, std::chrono::milliseconds limit = 5000ms) const {
    std::string buffer;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      buffer.clear();
      char chunk[4096];
      asio::error_code ec;
      s.read_some(asio::buffer(chunk), ec);
      if (ec == asio::error::would_block) {
        if (stop_) return;
        std::this_thread::sleep_for(1ms);
        continue;
      }
      if (ec) return;
    }
  }

 private:
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  std::thread thread_;
};

/// One way for a robot to break the protocol in the middle of a run: a line it sends after
/// `started` of command `id`, and what the error must name.
struct Violation {
  std::string kind;                                   ///< For test names and messages.
  std::function<std::string(std::uint64_t id)> line;  ///< The bad line, with its '\n'.
  std::string names;  ///< A part of the error: the field, or the limit.
};

/// Every kind of protocol violation a robot can commit mid-run, each naming what is wrong.
inline std::vector<Violation> Violations() {
  const auto done = [](const std::string& progress, const std::string& command = "") {
    return [progress, command](std::uint64_t id) {
      return "{\"v\":1,\"type\":\"done\",\"command\":" +
             (command.empty() ? std::to_string(id) : command) + ",\"progress_ns\":" + progress +
             ",\"sample\":0,\"gripper_done\":0}\n";
    };
  };
  const auto seen = [](const std::string& position, const std::string& orientation) {
    return [position, orientation](std::uint64_t) {
      return "{\"v\":1,\"type\":\"object_seen\",\"object\":\"cube_red_1\",\"position\":[" +
             position + "],\"orientation\":[" + orientation + "]}\n";
    };
  };
  const auto failed = [](const std::string& fault) {
    return [fault](std::uint64_t id) {
      return "{\"v\":1,\"type\":\"failed\",\"command\":" + std::to_string(id) +
             ",\"progress_ns\":0,\"sample\":0,\"gripper_done\":0,\"fault\":" + fault +
             ",\"reason\":\"x\"}\n";
    };
  };
  return {
      {"FloatForAnInteger", done("1.5"), "'progress_ns' must be an integer"},
      {"OverflowingInteger", done("1e999"), "field 'progress_ns' (" /* number overflow */},
      {"FloatId", done("0", "1.0"), "'command' must be a non-negative integer"},
      {"NegativeProgress", done("-5"), "'progress_ns' must be >= 0"},
      {"NanPosition", seen("NaN,0,0", "1,0,0,0"), "field 'position[0]'"},
      {"InfinitePosition", seen("1e999,0,0", "1,0,0,0"), "field 'position[0]'"},
      {"NonUnitQuaternion", seen("0.5,0,0.1", "1.001,0,0,0"), "'orientation' is not a unit"},
      {"UnknownFaultKind", failed("\"smoke\""), "'fault' unknown fault kind 'smoke'"},
      {"FaultOfTheWrongType", failed("3"), "'fault' must be a string"},
      {"UnknownType",
       [](std::uint64_t) { return std::string("{\"v\":1,\"type\":\"teleport\"}\n"); },
       "field 'type': unknown message type 'teleport'"},
      {"WrongVersion",
       [](std::uint64_t id) {
         return "{\"v\":2,\"type\":\"done\",\"command\":" + std::to_string(id) + "}\n";
       },
       "peer speaks v=2"},
      {"BadJson", [](std::uint64_t) { return std::string("this is not json\n"); },
       "malformed JSON"},
      {"NotAnObject", [](std::uint64_t) { return std::string("[1,2,3]\n"); }, "not a JSON object"},
      {"OverlongLine",
       [](std::uint64_t) { return std::string(kMaxLineBytes + 70 * 1024, 'x') + "\n"; },
       "longer than 1048576 bytes"},
  };
}

/// A robot hello line of protocol version `v`.
inline std::string HelloLine(int v = 1) {
  return "{\"v\":" + std::to_string(v) +
         ",\"type\":\"hello\",\"robot\":\"raw\",\"last_done\":0,\"active\":null,"
         "\"active_progress_ns\":0,\"active_gripper_done\":0,\"moving\":false,"
         "\"estopped\":false}\n";
}

/// The fake robot's log, one JSON object per line.
inline std::vector<nlohmann::json> ReadLog(const std::filesystem::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

/// A log path unique to the running test, removed first.
inline std::filesystem::path TestLogPath() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto p = std::filesystem::temp_directory_path() /
                 (std::string("robosched_drivers_") + info->test_suite_name() + "_" + info->name() +
                  "_" + std::to_string(::getpid()) + ".jsonl");
  std::filesystem::remove(p);
  return p;
}

}  // namespace robosched::drivers::testing
