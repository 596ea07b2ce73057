// The line protocol: exact round trips of every message and each rejection, with the field
// named and a prefix of the bad line quoted.
#include "robosched/drivers/protocol.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <fstream>
#include <limits>

#include "drivers/driver_test_support.hpp"

namespace robosched::drivers {
namespace {

using testing::Follow;

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void ExpectSamePose(const Pose& a, const Pose& b) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Bits(a.position[i]), Bits(b.position[i]));
  EXPECT_EQ(Bits(a.orientation.w()), Bits(b.orientation.w()));
  EXPECT_EQ(Bits(a.orientation.x()), Bits(b.orientation.x()));
  EXPECT_EQ(Bits(a.orientation.y()), Bits(b.orientation.y()));
  EXPECT_EQ(Bits(a.orientation.z()), Bits(b.orientation.z()));
}

RobotCommand Awkward() {
  RobotCommand c = Follow(7, 2.5, 4);
  c.label = "task pick#1 t0 \xC3\xA4 \"quoted\"\n";
  c.samples[1].pose.position = Eigen::Vector3d(0.1, 1.0 / 3.0, -1e-300);
  c.samples[2].pose.position = Eigen::Vector3d(-0.0, 123456789.123456789, 5e-324);
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.1, 0.7, 0.2).normalized();
  c.samples[2].pose.orientation = q;
  c.gripper.push_back({c.samples[1].t_ns + 1, 1, true, "cup"});
  c.gripper.push_back({c.samples[2].t_ns, 2, false, ""});
  return c;
}

TEST(DriversProtocol, FollowRoundTripIsExact) {
  const RobotCommand c = Awkward();
  const std::string line = Encode(c);
  ASSERT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);  // One line: the label's '\n' is escaped.
  const auto m = DecodeClientMessage(line);
  const auto& d = std::get<RobotCommand>(m);
  EXPECT_EQ(d.kind, RobotCommand::Kind::kFollow);
  EXPECT_EQ(d.id, c.id);
  EXPECT_EQ(d.label, c.label);
  EXPECT_EQ(d.duration_ns, c.duration_ns);
  ASSERT_EQ(d.samples.size(), c.samples.size());
  for (std::size_t i = 0; i < c.samples.size(); ++i) {
    EXPECT_EQ(d.samples[i].t_ns, c.samples[i].t_ns);
    ExpectSamePose(d.samples[i].pose, c.samples[i].pose);
  }
  ASSERT_EQ(d.gripper.size(), 2u);
  EXPECT_EQ(d.gripper[0].t_ns, c.gripper[0].t_ns);
  EXPECT_EQ(d.gripper[0].after_sample, 1u);
  EXPECT_TRUE(d.gripper[0].close);
  EXPECT_EQ(d.gripper[0].object, "cup");
  EXPECT_FALSE(d.gripper[1].close);
  EXPECT_EQ(Encode(d), line);  // Decoding then encoding gives the same bytes.
  // Without the '\n' as well.
  EXPECT_EQ(Encode(std::get<RobotCommand>(DecodeClientMessage(line.substr(0, line.size() - 1)))),
            line);
}

TEST(DriversProtocol, OtherClientMessagesRoundTrip) {
  RobotCommand stop;
  stop.kind = RobotCommand::Kind::kStop;
  stop.id = std::numeric_limits<std::uint64_t>::max();
  const auto s = std::get<RobotCommand>(DecodeClientMessage(Encode(stop)));
  EXPECT_EQ(s.kind, RobotCommand::Kind::kStop);
  EXPECT_EQ(s.id, stop.id);
  const auto h = std::get<ClientHello>(DecodeClientMessage(Encode(ClientHello{1, "coord"})));
  EXPECT_EQ(h.client, "coord");
  EXPECT_EQ(h.protocol, 1);
  EXPECT_EQ(std::get<Ping>(DecodeClientMessage(Encode(Ping{42}))).seq, 42u);
  EXPECT_EQ(Encode(ClientHello{}), "{\"client\":\"robosched\",\"type\":\"hello\",\"v\":1}\n");
}

TEST(DriversProtocol, RobotMessagesRoundTrip) {
  RobotHello h;
  h.protocol = 1;
  h.robot = "lwr";
  h.last_done = 12;
  h.active = 13;
  h.active_progress_ns = std::numeric_limits<std::int64_t>::max();
  h.active_gripper_done = 2;
  h.moving = true;
  h.estopped = true;
  const auto dh = std::get<RobotHello>(DecodeRobotMessage(Encode(h)));
  EXPECT_EQ(dh.protocol, 1);
  EXPECT_EQ(dh.robot, "lwr");
  EXPECT_EQ(dh.last_done, 12u);
  ASSERT_TRUE(dh.active.has_value());
  EXPECT_EQ(*dh.active, 13u);
  EXPECT_EQ(dh.active_progress_ns, h.active_progress_ns);
  EXPECT_EQ(dh.active_gripper_done, 2u);
  EXPECT_TRUE(dh.moving);
  EXPECT_TRUE(dh.estopped);
  h.active.reset();
  EXPECT_FALSE(std::get<RobotHello>(DecodeRobotMessage(Encode(h))).active.has_value());

  using K = RobotEvent::Kind;
  for (K kind : {K::kStarted, K::kProgress, K::kDone, K::kStopped, K::kFailed, K::kObjectSeen,
                 K::kObjectGone}) {
    RobotEvent e;
    e.kind = kind;
    const bool perception = kind == K::kObjectSeen || kind == K::kObjectGone;
    e.command = perception ? 0 : 99;
    e.progress_ns = perception ? 0 : 1'234'567'891;
    e.sample = perception ? 0 : 5;
    e.gripper_done = (kind == K::kDone || kind == K::kStopped || kind == K::kFailed) ? 1 : 0;
    e.fault = kind == K::kFailed ? FaultKind::kGrasp : FaultKind::kNone;
    e.reason = (kind == K::kStopped || kind == K::kFailed) ? "why" : "";
    e.object = perception ? "cup#2" : "";
    if (kind == K::kObjectSeen) e.pose = testing::PoseAt(0.1, 0.2 / 3.0, 0.7);
    const std::string line = Encode(e);
    const auto d = std::get<RobotEvent>(DecodeRobotMessage(line));
    EXPECT_EQ(d.kind, kind) << line;
    EXPECT_EQ(d.command, e.command) << line;
    EXPECT_EQ(d.progress_ns, e.progress_ns) << line;
    EXPECT_EQ(d.sample, e.sample) << line;
    EXPECT_EQ(d.gripper_done, e.gripper_done) << line;
    EXPECT_EQ(d.fault, e.fault) << line;
    EXPECT_EQ(d.reason, e.reason) << line;
    EXPECT_EQ(d.object, e.object) << line;
    ExpectSamePose(d.pose, e.pose);
    EXPECT_EQ(Encode(d), line);
  }
  EXPECT_EQ(std::get<Pong>(DecodeRobotMessage(Encode(Pong{3}))).seq, 3u);
  const auto err = std::get<PeerError>(DecodeRobotMessage(Encode(PeerError{"no", 4})));
  EXPECT_EQ(err.reason, "no");
  EXPECT_EQ(err.command, 4u);
}

/// Decoding `line` as a client message throws a ProtocolError whose message holds each of
/// `parts`.
void ExpectClientRejects(const std::string& line, const std::vector<std::string>& parts) {
  try {
    DecodeClientMessage(line);
    ADD_FAILURE() << "accepted: " << line;
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.fault, FaultKind::kProtocol);
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' not in: " << e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(DriversProtocol, RejectsBadFollowNamingTheField) {
  RobotCommand c = Follow(3, 1.0, 3);
  c.gripper.push_back({c.samples[1].t_ns + 1, 1, true, "cup"});
  const std::string good = Encode(c);
  const std::string prefix = good.substr(0, 20);  // Every error quotes the line's start.
  ASSERT_NO_THROW(DecodeClientMessage(good));
  ExpectClientRejects(Replace(good, "\"type\":\"follow\"", "\"type\":\"fly\""),
                      {"unknown message type 'fly'", prefix});
  ExpectClientRejects(Replace(good, "\"label\":\"test#3\",", ""), {"'label' is missing", prefix});
  ExpectClientRejects(Replace(good, "\"duration_ns\":1000000000", "\"duration_ns\":\"1s\""),
                      {"'duration_ns' must be an integer"});
  ExpectClientRejects(Replace(good, "\"duration_ns\":1000000000", "\"duration_ns\":1.5e9"),
                      {"'duration_ns' must be an integer"});
  ExpectClientRejects(Replace(good, "\"id\":3", "\"id\":-3"), {"'id' must be >= 0"});
  ExpectClientRejects(Replace(good, "\"id\":3", "\"id\":0"), {"'id' must be >= 1"});
  // JSON has no NaN or infinity; a number that overflows a double is refused while parsing.
  ExpectClientRejects(Replace(good, "[0.4,-0.2,0.3]", "[1e999,-0.2,0.3]"),
                      {"number overflow", "1e999", prefix});
  ExpectClientRejects(Replace(good, "[0.4,-0.2,0.3]", "[0.4,-0.2]"),
                      {"samples[0].position", "3 numbers"});
  ExpectClientRejects(Replace(good, "[0.4,-0.2,0.3]", "[0.4,\"a\",0.3]"),
                      {"samples[0].position", "numbers"});
  // Non-unit quaternion (norm 1.00001).
  const auto q = good.find("\"orientation\":[") + 15;
  const auto q_end = good.find(']', q);
  ExpectClientRejects(good.substr(0, q) + "1.00001,0,0,0" + good.substr(q_end),
                      {"samples[0].orientation", "unit quaternion", prefix});
  // Within 1e-6 is accepted.
  ASSERT_NO_THROW(DecodeClientMessage(good.substr(0, q) + "1.0000005,0,0,0" + good.substr(q_end)));
  ExpectClientRejects(Replace(good, "\"t_ns\":500000000}", "\"t_ns\":-1}"),
                      {"samples[1].t_ns", ">= 0"});
  ExpectClientRejects(Replace(good, "\"t_ns\":1000000000}", "\"t_ns\":400000000}"),
                      {"samples[2].t_ns", "non-decreasing"});
  ExpectClientRejects(Replace(good, "\"after_sample\":1", "\"after_sample\":3"),
                      {"gripper[0].after_sample", "out of range", prefix});
  ExpectClientRejects(Replace(good, "\"close\":true", "\"close\":1"),
                      {"gripper[0].close", "true or false"});
  ExpectClientRejects(Replace(good, "\"samples\":[", "\"samples\":{\"a\":1},\"x\":["),
                      {"'samples' must be an array"});
  ExpectClientRejects(Replace(good, "\"duration_ns\":1000000000", "\"duration_ns\":999"),
                      {"duration_ns", "before the end"});
}

TEST(DriversProtocol, RejectsBadLines) {
  ExpectClientRejects("{\"v\":1,\"type\":\"stop\"", {"malformed JSON", "'{\"v\":1,\"type"});
  ExpectClientRejects("[1,2]", {"not a JSON object", "'[1,2]'"});
  ExpectClientRejects("{\"type\":\"stop\",\"id\":1}", {"'v'", "missing"});
  ExpectClientRejects("{\"v\":2,\"type\":\"hello\",\"client\":\"x\"}",
                      {"version mismatch", "peer speaks v=2", "this build speaks v=1"});
  ExpectClientRejects("{\"v\":\"1\",\"type\":\"stop\",\"id\":1}", {"'v'", "integer"});
  ExpectClientRejects("{\"v\":1,\"id\":1}", {"'type'"});
  ExpectClientRejects("{\"v\":1,\"type\":\"stop\",\"id\":1}\n{}", {"more than one line"});
  ExpectClientRejects("{\"v\":1,\"type\":\"done\",\"command\":1}", {"unknown message type"});
  // A line over the limit is refused, and the error quotes a prefix only.
  const std::string huge =
      "{\"v\":1,\"type\":\"hello\",\"client\":\"" + std::string(kMaxLineBytes, 'a') + "\"}";
  try {
    DecodeClientMessage(huge);
    ADD_FAILURE() << "accepted a huge line";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the limit of 1048576"), std::string::npos);
    EXPECT_LT(std::string(e.what()).size(), 400u);
  }
  // Robot side: a bad fault, a negative progress.
  EXPECT_THROW(DecodeRobotMessage("{\"v\":1,\"type\":\"failed\",\"command\":1,\"progress_ns\":0,"
                                  "\"sample\":0,\"gripper_done\":0,\"fault\":\"fire\","
                                  "\"reason\":\"\"}"),
               ProtocolError);
  try {
    DecodeRobotMessage(
        "{\"v\":1,\"type\":\"progress\",\"command\":1,\"progress_ns\":-5,"
        "\"sample\":0}");
    ADD_FAILURE();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("'progress_ns' must be >= 0"), std::string::npos);
  }
}

// Every way a robot can break the protocol mid-run is refused by the decoder, naming the field
// (or the limit): integers given as floats or overflowing a double, NaN and infinite positions,
// non-unit quaternions (beyond the documented 1e-6), unknown enum strings, wrong types.
TEST(DriversProtocol, RejectsEveryRobotViolationNamingTheField) {
  for (const auto& v : testing::Violations()) {
    const std::string line = v.line(4);
    try {
      DecodeRobotMessage(line);
      ADD_FAILURE() << v.kind << ": accepted";
    } catch (const ProtocolError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.fault, FaultKind::kProtocol) << v.kind;
      // An over-long line is refused before parsing, by its length.
      const std::string names =
          v.kind == "OverlongLine" ? "exceeds the limit of 1048576 bytes" : v.names;
      EXPECT_NE(what.find(names), std::string::npos) << v.kind << ": " << what;
      EXPECT_LT(what.size(), 600u) << v.kind << ": the error quotes a prefix only";
    }
  }
  // The limits themselves: integers up to int64, quaternions within 1e-6 of unit.
  EXPECT_NO_THROW(DecodeRobotMessage(
      "{\"v\":1,\"type\":\"done\",\"command\":18446744073709551615,\"progress_ns\":"
      "9223372036854775807,\"sample\":0,\"gripper_done\":0}"));
  EXPECT_THROW(DecodeRobotMessage("{\"v\":1,\"type\":\"done\",\"command\":1,\"progress_ns\":"
                                  "9223372036854775808,\"sample\":0,\"gripper_done\":0}"),
               ProtocolError);
  const auto seen = [](const std::string& q) {
    return "{\"v\":1,\"type\":\"object_seen\",\"object\":\"c\",\"position\":[0,0,0],"
           "\"orientation\":[" +
           q + "]}";
  };
  EXPECT_NO_THROW(DecodeRobotMessage(seen("1.0000009,0,0,0")));
  EXPECT_NO_THROW(DecodeRobotMessage(seen("0,0.6,0.8,0")));
  try {
    DecodeRobotMessage(seen("1.0000011,0,0,0"));
    ADD_FAILURE() << "a quaternion 1.1e-6 off unit was accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("|norm - 1| = 1.1e-06, tolerance 1e-06"),
              std::string::npos)
        << e.what();
  }
  // A syntax error inside a nested value names the path to it.
  try {
    DecodeClientMessage(
        "{\"v\":1,\"type\":\"follow\",\"samples\":[{\"t_ns\":0},{\"t_ns\":1e999}]}");
    ADD_FAILURE();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'samples[1].t_ns'"), std::string::npos) << e.what();
  }
}

TEST(DriversProtocol, EncodeRefusesInvalidCommands) {
  RobotCommand c = Follow(1, 1.0);
  c.samples[1].pose.position.x() = std::nan("");
  try {
    Encode(c);
    ADD_FAILURE();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("samples[1].position"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos) << e.what();
  }
  c = Follow(1, 1.0);
  c.samples[0].pose.orientation = Eigen::Quaterniond(2, 0, 0, 0);
  EXPECT_THROW(Encode(c), ProtocolError);
  c = Follow(1, 1.0);
  c.samples.clear();
  EXPECT_THROW(Encode(c), ProtocolError);
  c = Follow(1, 1.0);
  c.label = "\xFF\xFE";  // Not UTF-8.
  EXPECT_THROW(Encode(c), ProtocolError);
  // The arm holds still during a gripper step: a step may not end after the next sample.
  c = Follow(1, 1.0, 3);
  c.gripper.push_back({c.samples[2].t_ns, 0, true, "cup"});
  try {
    Encode(c);
    ADD_FAILURE();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("gripper[0].t_ns"), std::string::npos) << e.what();
  }
  EXPECT_EQ(FaultFromString("estop"), FaultKind::kEStop);
  EXPECT_THROW(FaultFromString("smoke"), ProtocolError);
}

TEST(DriversProtocol, EveryExampleLineOfTheDocsDecodes) {
  std::ifstream in(std::string(ROBOSCHED_SOURCE_DIR) + "/docs/protocol.md");
  ASSERT_TRUE(in.good());
  std::string line;
  int examples = 0;
  while (std::getline(in, line)) {
    if (line.rfind("{\"", 0) != 0 || line.find("\"v\":1") == std::string::npos) continue;
    ++examples;
    const auto j = nlohmann::json::parse(line);
    const std::string type = j["type"];
    // The hello exists in both directions; the client's has "client".
    const bool from_client = type == "follow" || type == "stop" || type == "ping" ||
                             (type == "hello" && j.contains("client"));
    if (from_client) {
      EXPECT_NO_THROW(DecodeClientMessage(line)) << line;
      EXPECT_EQ(std::visit([](const auto& m) { return Encode(m); }, DecodeClientMessage(line)),
                line + "\n");
    } else {
      EXPECT_NO_THROW(DecodeRobotMessage(line)) << line;
      EXPECT_EQ(std::visit([](const auto& m) { return Encode(m); }, DecodeRobotMessage(line)),
                line + "\n");
    }
  }
  EXPECT_GE(examples, 14);
}

}  // namespace
}  // namespace robosched::drivers
