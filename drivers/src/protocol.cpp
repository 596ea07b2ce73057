#include "robosched/drivers/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace robosched::drivers {
namespace {

using nlohmann::json;

/// Where a JSON parser stopped: the path of the value it was reading ("samples[2].t_ns"), so
/// that a syntax error or a number overflowing a double (`1e999`) names its field.
class FieldTracker final : public json::json_sax_t {
 public:
  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override { return Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    frames_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override { return End(); }
  bool start_array(std::size_t) override {
    frames_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override { return End(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

  /// The path at the point the parser stopped; "" outside any object.
  std::string Path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.array) {
        out += '[';
        out += std::to_string(f.index);
        out += ']';
      } else if (!f.key.empty()) {
        if (!out.empty()) out += '.';
        out += f.key;
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  bool Value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool End() {
    frames_.pop_back();
    return Value();
  }
  std::vector<Frame> frames_;
};

/// A double in three significant digits (for numbers in messages).
std::string Short(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

std::string FieldName(const std::string& path, const char* name) {
  return path.empty() ? std::string(name) : path + "." + name;
}

/// Reads typed fields out of one decoded message; every failure names the field.
class Fields {
 public:
  Fields(const json& object, std::string type) : object_(object), type_(std::move(type)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw ProtocolError(type_ + ": field '" + field + "' " + what);
  }

  const json& Get(const json& obj, const std::string& path, const char* name) const {
    const auto it = obj.find(name);
    if (it == obj.end()) Fail(FieldName(path, name), "is missing");
    return *it;
  }
  std::int64_t Int64(const json& obj, const std::string& path, const char* name) const {
    const json& v = Get(obj, path, name);
    if (v.is_number_unsigned()) {
      if (v.get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        Fail(FieldName(path, name), "does not fit a signed 64-bit integer");
      return static_cast<std::int64_t>(v.get<std::uint64_t>());
    }
    if (!v.is_number_integer()) Fail(FieldName(path, name), "must be an integer");
    return v.get<std::int64_t>();
  }
  std::int64_t NonNegative(const json& obj, const std::string& path, const char* name) const {
    const std::int64_t x = Int64(obj, path, name);
    if (x < 0) Fail(FieldName(path, name), "must be >= 0, got " + std::to_string(x));
    return x;
  }
  std::uint64_t Uint64(const json& obj, const std::string& path, const char* name) const {
    const json& v = Get(obj, path, name);
    if (v.is_number_unsigned()) return v.get<std::uint64_t>();
    if (v.is_number_integer()) Fail(FieldName(path, name), "must be >= 0");
    Fail(FieldName(path, name), "must be a non-negative integer");
  }
  std::size_t Size(const json& obj, const std::string& path, const char* name) const {
    const std::uint64_t x = Uint64(obj, path, name);
    if (x > std::numeric_limits<std::size_t>::max()) Fail(FieldName(path, name), "is too large");
    return static_cast<std::size_t>(x);
  }
  std::string String(const json& obj, const std::string& path, const char* name) const {
    const json& v = Get(obj, path, name);
    if (!v.is_string()) Fail(FieldName(path, name), "must be a string");
    return v.get<std::string>();
  }
  bool Bool(const json& obj, const std::string& path, const char* name) const {
    const json& v = Get(obj, path, name);
    if (!v.is_boolean()) Fail(FieldName(path, name), "must be true or false");
    return v.get<bool>();
  }
  const json& Array(const json& obj, const std::string& path, const char* name) const {
    const json& v = Get(obj, path, name);
    if (!v.is_array()) Fail(FieldName(path, name), "must be an array");
    return v;
  }
  /// A fixed-size array of finite numbers.
  void Numbers(const json& obj, const std::string& path, const char* name, double* out,
               std::size_t n) const {
    const json& v = Array(obj, path, name);
    if (v.size() != n) Fail(FieldName(path, name), "must have " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) {
      if (!v[i].is_number()) Fail(FieldName(path, name), "must hold numbers only");
      out[i] = v[i].get<double>();
      if (!std::isfinite(out[i])) Fail(FieldName(path, name), "must hold finite numbers only");
    }
  }
  Pose ReadPose(const json& obj, const std::string& path) const {
    double p[3];
    double q[4];
    Numbers(obj, path, "position", p, 3);
    Numbers(obj, path, "orientation", q, 4);
    Pose pose;
    pose.position = Eigen::Vector3d(p[0], p[1], p[2]);
    pose.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);  // w, x, y, z; kept exact.
    return pose;
  }
  const json& object() const { return object_; }

 private:
  const json& object_;
  std::string type_;
};

[[noreturn]] void FailCommand(const RobotCommand& c, const std::string& field,
                              const std::string& what) {
  throw ProtocolError(std::string(c.kind == RobotCommand::Kind::kFollow ? "follow" : "stop") + " " +
                      std::to_string(c.id) + ": field '" + field + "' " + what);
}

void ValidatePose(const Pose& pose, const std::string& path,
                  const std::function<void(const std::string&, const std::string&)>& fail) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(pose.position[i]))
      fail(FieldName(path, "position"), "must hold finite numbers");
  }
  const auto& q = pose.orientation;
  if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) ||
      !std::isfinite(q.z()))
    fail(FieldName(path, "orientation"), "must hold finite numbers");
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (std::abs(norm - 1.0) > kQuaternionTolerance)
    fail(FieldName(path, "orientation"),
         "is not a unit quaternion (|norm - 1| = " + Short(std::abs(norm - 1.0)) + ", tolerance " +
             Short(kQuaternionTolerance) + ")");
}

json PoseArray3(const Pose& p) {
  return json::array({p.position.x(), p.position.y(), p.position.z()});
}
json QuatArray(const Pose& p) {
  return json::array({p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()});
}

json Header(const char* type) {
  json j = json::object();
  j["v"] = kRobotProtocolVersion;
  j["type"] = type;
  return j;
}

std::string Dump(const json& j) {
  try {
    return j.dump() + "\n";
  } catch (const json::exception& e) {  // Invalid UTF-8 in a string.
    throw ProtocolError(std::string("cannot encode message: ") + e.what());
  }
}

/// Parses a line and checks `v` and `type`; returns the type.
json ParseLine(std::string_view line, std::string& type) {
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (line.size() > kMaxLineBytes)
    throw ProtocolError("line of " + std::to_string(line.size()) + " bytes exceeds the limit of " +
                        std::to_string(kMaxLineBytes) + " bytes: " + LinePrefix(line));
  if (line.find('\n') != std::string_view::npos)
    throw ProtocolError("more than one line given: " + LinePrefix(line));
  json j;
  try {
    j = json::parse(line.begin(), line.end());
  } catch (const json::exception& e) {  // Syntax, bad UTF-8, a number overflowing a double.
    FieldTracker where;
    json::sax_parse(line.begin(), line.end(), &where);
    const std::string field = where.Path();
    throw ProtocolError(std::string("malformed JSON") +
                        (field.empty() ? "" : " in field '" + field + "'") + " (" + e.what() +
                        "): " + LinePrefix(line));
  }
  if (!j.is_object()) throw ProtocolError("message is not a JSON object: " + LinePrefix(line));
  const auto v = j.find("v");
  if (v == j.end())
    throw ProtocolError("field 'v' (protocol version) is missing: " + LinePrefix(line));
  if (!v->is_number_integer())
    throw ProtocolError("field 'v' (protocol version) must be an integer: " + LinePrefix(line));
  if (v->get<std::int64_t>() != kRobotProtocolVersion)
    throw ProtocolError("protocol version mismatch: peer speaks v=" + v->dump() +
                        ", this build speaks v=" + std::to_string(kRobotProtocolVersion) + ": " +
                        LinePrefix(line));
  const auto t = j.find("type");
  if (t == j.end() || !t->is_string())
    throw ProtocolError("field 'type' is missing or not a string: " + LinePrefix(line));
  type = t->get<std::string>();
  return j;
}

/// Runs `decode`, appending the line prefix to any ProtocolError.
template <class F>
auto WithLine(std::string_view line, F&& decode) {
  try {
    return decode();
  } catch (const ProtocolError& e) {
    throw ProtocolError(std::string(e.what()) + ": " + LinePrefix(line));
  }
}

RobotCommand DecodeFollow(const Fields& f) {
  const json& j = f.object();
  RobotCommand c;
  c.kind = RobotCommand::Kind::kFollow;
  c.id = f.Uint64(j, "", "id");
  c.label = f.String(j, "", "label");
  c.duration_ns = f.Int64(j, "", "duration_ns");
  const json& samples = f.Array(j, "", "samples");
  c.samples.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::string path = "samples[" + std::to_string(i) + "]";
    if (!samples[i].is_object()) f.Fail(path, "must be an object");
    decltype(RobotCommand::samples)::value_type s;
    s.t_ns = f.Int64(samples[i], path, "t_ns");
    s.pose = f.ReadPose(samples[i], path);
    c.samples.push_back(s);
  }
  const json& gripper = f.Array(j, "", "gripper");
  for (std::size_t i = 0; i < gripper.size(); ++i) {
    const std::string path = "gripper[" + std::to_string(i) + "]";
    if (!gripper[i].is_object()) f.Fail(path, "must be an object");
    GripperStep g;
    g.t_ns = f.Int64(gripper[i], path, "t_ns");
    g.after_sample = f.Size(gripper[i], path, "after_sample");
    g.close = f.Bool(gripper[i], path, "close");
    g.object = f.String(gripper[i], path, "object");
    c.gripper.push_back(g);
  }
  ValidateCommand(c);
  return c;
}

void ReadCommandPosition(const Fields& f, RobotEvent& e, bool gripper) {
  const json& j = f.object();
  e.command = f.Uint64(j, "", "command");
  e.progress_ns = f.NonNegative(j, "", "progress_ns");
  e.sample = f.Size(j, "", "sample");
  if (gripper) e.gripper_done = f.Size(j, "", "gripper_done");
}

}  // namespace

std::string LinePrefix(std::string_view line) {
  std::string out;
  out.reserve(kErrorPrefixBytes + 32);
  out += '\'';
  out.append(line.substr(0, kErrorPrefixBytes));
  if (line.size() <= kErrorPrefixBytes) {
    out += '\'';
    return out;
  }
  out += "...' (";
  out += std::to_string(line.size());
  out += " bytes)";
  return out;
}

FaultKind FaultFromString(std::string_view name) {
  for (FaultKind k : {FaultKind::kNone, FaultKind::kMotion, FaultKind::kGrasp, FaultKind::kEStop,
                      FaultKind::kTimeout, FaultKind::kDisconnect, FaultKind::kProtocol}) {
    if (name == ToString(k)) return k;
  }
  throw ProtocolError("unknown fault kind '" + std::string(name) +
                      "' (expected motion, grasp, estop, timeout, disconnect, protocol)");
}

void ValidateCommand(const RobotCommand& c) {
  if (c.id == 0) FailCommand(c, "id", "must be >= 1");
  if (c.kind == RobotCommand::Kind::kStop) return;
  const auto fail = [&](const std::string& field, const std::string& what) {
    FailCommand(c, field, what);
  };
  if (c.samples.empty()) fail("samples", "must hold at least one sample");
  for (std::size_t i = 0; i < c.samples.size(); ++i) {
    const std::string path = "samples[" + std::to_string(i) + "]";
    const auto t = c.samples[i].t_ns;
    if (t < 0) fail(path + ".t_ns", "must be >= 0, got " + std::to_string(t));
    if (i > 0 && t < c.samples[i - 1].t_ns)
      fail(path + ".t_ns", std::to_string(t) + " is before samples[" + std::to_string(i - 1) +
                               "].t_ns " + std::to_string(c.samples[i - 1].t_ns) +
                               " (sample times must be non-decreasing)");
    ValidatePose(c.samples[i].pose, path, fail);
  }
  std::int64_t end = c.samples.back().t_ns;
  for (std::size_t i = 0; i < c.gripper.size(); ++i) {
    const std::string path = "gripper[" + std::to_string(i) + "]";
    const GripperStep& g = c.gripper[i];
    if (g.after_sample >= c.samples.size())
      fail(path + ".after_sample", std::to_string(g.after_sample) + " is out of range (" +
                                       std::to_string(c.samples.size()) + " samples)");
    if (g.t_ns < c.samples[g.after_sample].t_ns)
      fail(path + ".t_ns", std::to_string(g.t_ns) + " is before its sample's time " +
                               std::to_string(c.samples[g.after_sample].t_ns));
    if (g.after_sample + 1 < c.samples.size() && g.t_ns > c.samples[g.after_sample + 1].t_ns)
      fail(path + ".t_ns", std::to_string(g.t_ns) + " is after the next sample's time " +
                               std::to_string(c.samples[g.after_sample + 1].t_ns) +
                               " (the arm holds still during a gripper step)");
    if (i > 0 && (g.t_ns < c.gripper[i - 1].t_ns || g.after_sample < c.gripper[i - 1].after_sample))
      fail(path, "is out of time order");
    end = std::max(end, g.t_ns);
  }
  if (c.duration_ns < end)
    fail("duration_ns", std::to_string(c.duration_ns) +
                            " is before the end of the samples and gripper steps " +
                            std::to_string(end));
}

std::string Encode(const ClientHello& hello) {
  if (hello.protocol != kRobotProtocolVersion)
    throw ProtocolError("cannot encode hello for protocol version " +
                        std::to_string(hello.protocol) +
                        ", this build speaks v=" + std::to_string(kRobotProtocolVersion));
  json j = Header("hello");
  j["client"] = hello.client;
  return Dump(j);
}

std::string Encode(const RobotCommand& c) {
  ValidateCommand(c);
  if (c.kind == RobotCommand::Kind::kStop) {
    json j = Header("stop");
    j["id"] = c.id;
    return Dump(j);
  }
  json j = Header("follow");
  j["id"] = c.id;
  j["label"] = c.label;
  j["duration_ns"] = c.duration_ns;
  json samples = json::array();
  for (const auto& s : c.samples) {
    samples.push_back(
        {{"t_ns", s.t_ns}, {"position", PoseArray3(s.pose)}, {"orientation", QuatArray(s.pose)}});
  }
  j["samples"] = std::move(samples);
  json gripper = json::array();
  for (const auto& g : c.gripper) {
    gripper.push_back({{"t_ns", g.t_ns},
                       {"after_sample", static_cast<std::uint64_t>(g.after_sample)},
                       {"close", g.close},
                       {"object", g.object}});
  }
  j["gripper"] = std::move(gripper);
  return Dump(j);
}

std::string Encode(const Ping& ping) {
  json j = Header("ping");
  j["seq"] = ping.seq;
  return Dump(j);
}

std::string Encode(const Pong& pong) {
  json j = Header("pong");
  j["seq"] = pong.seq;
  return Dump(j);
}

std::string Encode(const PeerError& error) {
  json j = Header("error");
  j["reason"] = error.reason;
  j["command"] = error.command;
  return Dump(j);
}

std::string Encode(const RobotHello& h) {
  json j = Header("hello");
  j["robot"] = h.robot;
  j["last_done"] = h.last_done;
  j["active"] = h.active ? json(*h.active) : json(nullptr);
  j["active_progress_ns"] = h.active_progress_ns;
  j["active_gripper_done"] = static_cast<std::uint64_t>(h.active_gripper_done);
  j["moving"] = h.moving;
  j["estopped"] = h.estopped;
  return Dump(j);
}

std::string Encode(const RobotEvent& e) {
  using K = RobotEvent::Kind;
  const auto position = [&](json& j, bool gripper) {
    j["command"] = e.command;
    j["progress_ns"] = e.progress_ns;
    j["sample"] = static_cast<std::uint64_t>(e.sample);
    if (gripper) j["gripper_done"] = static_cast<std::uint64_t>(e.gripper_done);
  };
  if (e.progress_ns < 0) throw ProtocolError("event: field 'progress_ns' must be >= 0");
  json j;
  switch (e.kind) {
    case K::kStarted:
      j = Header("started");
      position(j, false);
      break;
    case K::kProgress:
      j = Header("progress");
      position(j, false);
      break;
    case K::kDone:
      j = Header("done");
      position(j, true);
      break;
    case K::kStopped:
      j = Header("stopped");
      position(j, true);
      j["reason"] = e.reason;
      break;
    case K::kFailed:
      if (e.fault == FaultKind::kNone)
        throw ProtocolError("failed: field 'fault' must not be \"none\"");
      j = Header("failed");
      position(j, true);
      j["fault"] = ToString(e.fault);
      j["reason"] = e.reason;
      break;
    case K::kObjectSeen:
      ValidatePose(e.pose, "pose", [](const std::string& field, const std::string& what) {
        throw ProtocolError("object_seen: field '" + field + "' " + what);
      });
      j = Header("object_seen");
      j["object"] = e.object;
      j["position"] = PoseArray3(e.pose);
      j["orientation"] = QuatArray(e.pose);
      break;
    case K::kObjectGone:
      j = Header("object_gone");
      j["object"] = e.object;
      break;
  }
  return Dump(j);
}

ClientMessage DecodeClientMessage(std::string_view line) {
  std::string type;
  const json j = ParseLine(line, type);
  return WithLine(line, [&]() -> ClientMessage {
    const Fields f(j, type);
    if (type == "hello") {
      ClientHello h;
      h.client = f.String(j, "", "client");
      return h;
    }
    if (type == "follow") return DecodeFollow(f);
    if (type == "stop") {
      RobotCommand c;
      c.kind = RobotCommand::Kind::kStop;
      c.id = f.Uint64(j, "", "id");
      ValidateCommand(c);
      return c;
    }
    if (type == "ping") return Ping{f.Uint64(j, "", "seq")};
    throw ProtocolError("field 'type': unknown message type '" + type +
                        "' (a robot accepts hello, follow, stop, ping)");
  });
}

RobotMessage DecodeRobotMessage(std::string_view line) {
  std::string type;
  const json j = ParseLine(line, type);
  return WithLine(line, [&]() -> RobotMessage {
    using K = RobotEvent::Kind;
    const Fields f(j, type);
    if (type == "hello") {
      RobotHello h;
      h.protocol = kRobotProtocolVersion;
      h.robot = f.String(j, "", "robot");
      h.last_done = f.Uint64(j, "", "last_done");
      const json& active = f.Get(j, "", "active");
      if (!active.is_null()) h.active = f.Uint64(j, "", "active");
      h.active_progress_ns = f.NonNegative(j, "", "active_progress_ns");
      h.active_gripper_done = f.Size(j, "", "active_gripper_done");
      h.moving = f.Bool(j, "", "moving");
      h.estopped = f.Bool(j, "", "estopped");
      return h;
    }
    if (type == "pong") return Pong{f.Uint64(j, "", "seq")};
    if (type == "error") {
      PeerError e;
      e.reason = f.String(j, "", "reason");
      e.command = f.Uint64(j, "", "command");
      return e;
    }
    RobotEvent e;
    if (type == "started") {
      e.kind = K::kStarted;
      ReadCommandPosition(f, e, false);
    } else if (type == "progress") {
      e.kind = K::kProgress;
      ReadCommandPosition(f, e, false);
    } else if (type == "done") {
      e.kind = K::kDone;
      ReadCommandPosition(f, e, true);
    } else if (type == "stopped") {
      e.kind = K::kStopped;
      ReadCommandPosition(f, e, true);
      e.reason = f.String(j, "", "reason");
    } else if (type == "failed") {
      e.kind = K::kFailed;
      ReadCommandPosition(f, e, true);
      const std::string fault = f.String(j, "", "fault");
      try {
        e.fault = FaultFromString(fault);
      } catch (const ProtocolError& err) {
        f.Fail("fault", err.what());
      }
      if (e.fault == FaultKind::kNone) f.Fail("fault", "must not be \"none\"");
      e.reason = f.String(j, "", "reason");
    } else if (type == "object_seen") {
      e.kind = K::kObjectSeen;
      e.object = f.String(j, "", "object");
      e.pose = f.ReadPose(j, "");
      ValidatePose(e.pose, "",
                   [&](const std::string& field, const std::string& what) { f.Fail(field, what); });
    } else if (type == "object_gone") {
      e.kind = K::kObjectGone;
      e.object = f.String(j, "", "object");
    } else {
      throw ProtocolError("field 'type': unknown message type '" + type +
                          "' (a client accepts hello, started, progress, done, stopped, failed, "
                          "object_seen, object_gone, pong, error)");
    }
    return e;
  });
}

}  // namespace robosched::drivers
