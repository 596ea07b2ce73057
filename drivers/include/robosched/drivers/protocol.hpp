#pragma once
/// @file protocol.hpp
/// The robosched line protocol (docs/protocol.md): one JSON object per line, UTF-8, '\n'
/// terminated, at most kMaxLineBytes bytes before the '\n'. Every message carries `"v": 1`
/// (kRobotProtocolVersion) and `"type"`. Times are integer nanoseconds, positions metres,
/// orientations unit quaternions [w, x, y, z].
///
/// Encoders return the line including its '\n'; decoders accept a line with or without it.
/// Both validate strictly and throw ProtocolError naming the field and showing a prefix of the
/// offending line. Encode then decode gives back exactly the same values (doubles are printed
/// with the shortest representation that reads back bit for bit).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "robosched/sim/robot_interface.hpp"

namespace robosched::drivers {

/// Longest accepted line in bytes, not counting the '\n' (1 MiB). Longer lines are a protocol
/// error; no reader buffers more than this (plus one read chunk) for a line.
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
/// How much of a bad line an error message quotes.
inline constexpr std::size_t kErrorPrefixBytes = 120;
/// Largest |norm - 1| accepted for an orientation quaternion.
inline constexpr double kQuaternionTolerance = 1e-6;

/// The peer (or the caller) broke the protocol. A DriverError with fault kProtocol.
struct ProtocolError : DriverError {
  explicit ProtocolError(const std::string& what) : DriverError(FaultKind::kProtocol, what) {}
};

/// client -> robot `hello`: opens a session.
struct ClientHello {
  int protocol = kRobotProtocolVersion;
  std::string client = "robosched";
};

/// Liveness probe, either direction is answered by `pong` with the same `seq` (client -> robot
/// `ping`, robot -> client `pong`). Never surfaced as a RobotEvent.
struct Ping {
  std::uint64_t seq = 0;
};
struct Pong {
  std::uint64_t seq = 0;
};

/// `error`: the peer rejected a message. `command` is the command id concerned (0: none).
struct PeerError {
  std::string reason;
  std::uint64_t command = 0;
};

/// What a client (the coordinator) sends: hello, follow / stop (RobotCommand), ping.
using ClientMessage = std::variant<ClientHello, RobotCommand, Ping>;
/// What a robot sends: hello, an event, pong, error.
using RobotMessage = std::variant<RobotHello, RobotEvent, Pong, PeerError>;

/// The wire name of a fault kind ("motion", ...); FaultFromString throws ProtocolError for
/// anything else.
FaultKind FaultFromString(std::string_view name);

/// Checks a command against the protocol's rules (also done by Encode and Decode): follow: id
/// >= 1, at least one sample, times >= 0 and non-decreasing, finite positions, unit
/// quaternions, duration_ns >= the last sample's time and every gripper step's end, gripper
/// steps in time order with after_sample in range, t_ns >= that sample's time and <= the next
/// sample's time; stop: id >= 1. Throws ProtocolError naming the field.
void ValidateCommand(const RobotCommand& command);

std::string Encode(const ClientHello& hello);
std::string Encode(const RobotCommand& command);
std::string Encode(const Ping& ping);
std::string Encode(const RobotHello& hello);
std::string Encode(const RobotEvent& event);
std::string Encode(const Pong& pong);
std::string Encode(const PeerError& error);

/// Decodes one client line (what a robot reads).
ClientMessage DecodeClientMessage(std::string_view line);
/// Decodes one robot line (what a driver reads).
RobotMessage DecodeRobotMessage(std::string_view line);

/// "...": the first kErrorPrefixBytes of `line`, for error messages.
std::string LinePrefix(std::string_view line);

}  // namespace robosched::drivers
