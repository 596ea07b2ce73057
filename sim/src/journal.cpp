#include "robosched/sim/journal.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace robosched {
namespace {

using nlohmann::json;

const char* KindName(JournalEntry::Kind k) {
  switch (k) {
    case JournalEntry::Kind::kSession:
      return "session";
    case JournalEntry::Kind::kSent:
      return "sent";
    case JournalEntry::Kind::kDone:
      return "done";
    case JournalEntry::Kind::kStopped:
      return "stopped";
    case JournalEntry::Kind::kFault:
      return "fault";
    case JournalEntry::Kind::kPerception:
      return "perception";
  }
  return "?";
}

const char* EventName(RobotEvent::Kind k) {
  switch (k) {
    case RobotEvent::Kind::kStarted:
      return "started";
    case RobotEvent::Kind::kProgress:
      return "progress";
    case RobotEvent::Kind::kDone:
      return "done";
    case RobotEvent::Kind::kStopped:
      return "stopped";
    case RobotEvent::Kind::kFailed:
      return "failed";
    case RobotEvent::Kind::kObjectSeen:
      return "object_seen";
    case RobotEvent::Kind::kObjectGone:
      return "object_gone";
  }
  return "?";
}

json EntryJson(const JournalEntry& e) {
  json j;
  j["k"] = KindName(e.kind);
  j["t_ns"] = e.time.ns();
  switch (e.kind) {
    case JournalEntry::Kind::kSession:
      j["robot"] = e.note;
      break;
    case JournalEntry::Kind::kSent:
      j["cmd"] = e.command;
      j["wire"] = e.wire;
      j["base_ns"] = e.base_ns;
      j["base_gripper"] = e.base_gripper;
      j["label"] = e.label;
      break;
    case JournalEntry::Kind::kDone:
      j["cmd"] = e.command;
      break;
    case JournalEntry::Kind::kStopped:
    case JournalEntry::Kind::kFault:
      j["cmd"] = e.command;
      j["event"] = EventName(e.event.kind);
      j["progress_ns"] = e.event.progress_ns;
      j["sample"] = e.event.sample;
      j["gripper_done"] = e.event.gripper_done;
      j["fault"] = ToString(e.event.fault);
      j["reason"] = e.event.reason;
      break;
    case JournalEntry::Kind::kPerception: {
      j["event"] = EventName(e.event.kind);
      j["object"] = e.event.object;
      const Pose& p = e.event.pose;
      j["position"] = {p.position.x(), p.position.y(), p.position.z()};
      j["orientation"] = {p.orientation.w(), p.orientation.x(), p.orientation.y(),
                          p.orientation.z()};
      break;
    }
  }
  return j;
}

struct Reader {
  const std::string& path;
  std::size_t line;
  const json& j;

  [[noreturn]] void Fail(const std::string& what) const {
    throw JournalError(fmt::format("{}:{}: {}", path, line, what));
  }
  const json& Field(const char* name) const {
    if (!j.contains(name)) Fail(fmt::format("missing field '{}'", name));
    return j.at(name);
  }
  std::int64_t Int(const char* name) const {
    const json& v = Field(name);
    if (!v.is_number_integer()) Fail(fmt::format("field '{}': expected an integer", name));
    return v.get<std::int64_t>();
  }
  std::uint64_t Unsigned(const char* name) const {
    const std::int64_t v = Int(name);
    if (v < 0) Fail(fmt::format("field '{}': expected a non-negative integer", name));
    return static_cast<std::uint64_t>(v);
  }
  std::string String(const char* name) const {
    const json& v = Field(name);
    if (!v.is_string()) Fail(fmt::format("field '{}': expected a string", name));
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const char* name, std::size_t n) const {
    const json& v = Field(name);
    if (!v.is_array() || v.size() != n)
      Fail(fmt::format("field '{}': expected an array of {} numbers", name, n));
    std::vector<double> out;
    for (const auto& x : v) {
      if (!x.is_number()) Fail(fmt::format("field '{}': expected numbers", name));
      out.push_back(x.get<double>());
    }
    return out;
  }
  RobotEvent::Kind EventKind() const {
    const std::string s = String("event");
    for (auto k : {RobotEvent::Kind::kStarted, RobotEvent::Kind::kProgress, RobotEvent::Kind::kDone,
                   RobotEvent::Kind::kStopped, RobotEvent::Kind::kFailed,
                   RobotEvent::Kind::kObjectSeen, RobotEvent::Kind::kObjectGone}) {
      if (s == EventName(k)) return k;
    }
    Fail(fmt::format("field 'event': unknown event '{}'", s));
  }
  FaultKind Fault() const {
    const std::string s = String("fault");
    for (auto k : {FaultKind::kNone, FaultKind::kMotion, FaultKind::kGrasp, FaultKind::kEStop,
                   FaultKind::kTimeout, FaultKind::kDisconnect, FaultKind::kProtocol}) {
      if (s == ToString(k)) return k;
    }
    Fail(fmt::format("field 'fault': unknown fault '{}'", s));
  }
};

JournalEntry ParseEntry(const std::string& path, std::size_t line, const json& j) {
  const Reader r{path, line, j};
  if (!j.is_object()) r.Fail("expected a JSON object");
  JournalEntry e;
  e.line = line;
  const std::string k = r.String("k");
  e.time = SimTime::Nanoseconds(r.Int("t_ns"));
  if (k == "session") {
    e.kind = JournalEntry::Kind::kSession;
    e.note = r.String("robot");
  } else if (k == "sent") {
    e.kind = JournalEntry::Kind::kSent;
    e.command = r.Unsigned("cmd");
    e.wire = r.Unsigned("wire");
    e.base_ns = r.Int("base_ns");
    e.base_gripper = r.Unsigned("base_gripper");
    e.label = r.String("label");
  } else if (k == "done") {
    e.kind = JournalEntry::Kind::kDone;
    e.command = r.Unsigned("cmd");
  } else if (k == "stopped" || k == "fault") {
    e.kind = k == "stopped" ? JournalEntry::Kind::kStopped : JournalEntry::Kind::kFault;
    e.command = r.Unsigned("cmd");
    e.event.kind = r.EventKind();
    e.event.command = e.command;
    e.event.progress_ns = r.Int("progress_ns");
    e.event.sample = r.Unsigned("sample");
    e.event.gripper_done = r.Unsigned("gripper_done");
    e.event.fault = r.Fault();
    e.event.reason = r.String("reason");
  } else if (k == "perception") {
    e.kind = JournalEntry::Kind::kPerception;
    e.event.kind = r.EventKind();
    e.event.object = r.String("object");
    const auto p = r.Numbers("position", 3);
    const auto q = r.Numbers("orientation", 4);
    e.event.pose.position = {p[0], p[1], p[2]};
    e.event.pose.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  } else {
    r.Fail(
        fmt::format("field 'k': unknown entry '{}' (expected session, sent, done, stopped, "
                    "fault or perception)",
                    k));
  }
  return e;
}

}  // namespace

std::string Fingerprint(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

JournalContents ReadJournal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JournalError(fmt::format("{}: cannot read the journal", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  JournalContents out;
  std::size_t pos = 0, line = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    ++line;
    if (nl == std::string::npos) {
      out.truncated_tail = true;  // cut short by a kill while writing
      break;
    }
    const std::string s = text.substr(pos, nl - pos);
    pos = nl + 1;
    json j;
    try {
      j = json::parse(s);
    } catch (const json::exception& e) {
      throw JournalError(fmt::format("{}:{}: not JSON: {}", path, line, e.what()));
    }
    if (line == 1) {
      const Reader r{path, line, j};
      if (!j.is_object() || !j.contains("journal") || j["journal"] != "robosched")
        r.Fail(
            "not a robosched journal (the first line must be {\"journal\": \"robosched\", ...})");
      out.header.version = static_cast<int>(r.Int("version"));
      if (out.header.version != 1)
        r.Fail(fmt::format("journal version {} is not supported (this build reads version 1)",
                           out.header.version));
      out.header.run = r.String("run");
      out.header.description = r.String("description");
      continue;
    }
    out.entries.push_back(ParseEntry(path, line, j));
  }
  if (line == 0 || (line == 1 && out.truncated_tail))
    throw JournalError(fmt::format("{}: empty journal (no header line)", path));
  return out;
}

JournalWriter::JournalWriter(const std::string& path, const JournalHeader& header, bool append)
    : path_(path) {
  if (append) {
    // Drop a line cut short by a kill, so that new entries start on a line of their own.
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    if (keep < text.size() && ::truncate(path.c_str(), static_cast<off_t>(keep)) != 0) {
      throw JournalError(
          fmt::format("{}: cannot drop its truncated last line: {}", path, std::strerror(errno)));
    }
    file_ = std::fopen(path.c_str(), "ab");
  } else {
    file_ = std::fopen(path.c_str(), "wb");
  }
  if (!file_)
    throw JournalError(fmt::format("{}: cannot open for writing: {}", path, std::strerror(errno)));
  if (!append) {
    json j;
    j["journal"] = "robosched";
    j["version"] = header.version;
    j["run"] = header.run;
    j["description"] = header.description;
    const std::string s = j.dump() + "\n";
    std::fwrite(s.data(), 1, s.size(), file_);
    std::fflush(file_);
  }
}

JournalWriter::~JournalWriter() {
  if (file_) std::fclose(file_);
}

void JournalWriter::Write(const JournalEntry& entry) {
  const std::string s = EntryJson(entry).dump() + "\n";
  if (std::fwrite(s.data(), 1, s.size(), file_) != s.size() || std::fflush(file_) != 0) {
    throw JournalError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
  }
}

}  // namespace robosched
