// Fuzz target: one line of the robot protocol through the drivers' decoders
// (docs/protocol.md): the same bytes as a robot line (what a driver reads) and as a client
// line (what a robot reads).
#include <string>
#include <variant>

#include "robosched/drivers/protocol.hpp"
#include "targets.hpp"

namespace robosched::fuzz {

namespace {

// protocol.hpp: encode then decode gives back exactly the same values, so encoding a decoded
// message, decoding that and encoding again gives the same line.
template <typename Message, typename Decode>
void CheckReencoding(const Message& message, Decode decode) {
  std::string line, again;
  try {
    line = std::visit([](const auto& m) { return drivers::Encode(m); }, message);
    again = std::visit([](const auto& m) { return drivers::Encode(m); }, decode(line));
  } catch (const drivers::ProtocolError& e) {
    BrokenPromise(
        "protocol",
        (std::string("a decoded message does not encode and decode: ") + e.what()).c_str());
  }
  if (line != again) BrokenPromise("protocol", "decode -> encode is not stable");
}

}  // namespace

Outcome FuzzProtocolLine(std::string_view bytes) {
  int accepted = 0;
  try {
    CheckReencoding(drivers::DecodeRobotMessage(bytes), drivers::DecodeRobotMessage);
    ++accepted;
  } catch (const drivers::ProtocolError&) {
  }
  try {
    CheckReencoding(drivers::DecodeClientMessage(bytes), drivers::DecodeClientMessage);
    ++accepted;
  } catch (const drivers::ProtocolError&) {
  }
  return accepted > 0 ? Outcome::kAccepted : Outcome::kRefused;
}

}  // namespace robosched::fuzz
