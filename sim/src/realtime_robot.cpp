#include "robosched/sim/realtime_robot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace robosched {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

[[noreturn]] void Diverged(const JournalEntry& e, const std::string& what) {
  throw JournalError(
      fmt::format("journal line {}: the run went differently from the journaled "
                  "one: {} (was the scenario or an option changed?)",
                  e.line, what));
}

const char* EntryName(JournalEntry::Kind k) {
  switch (k) {
    case JournalEntry::Kind::kSession:
      return "a session";
    case JournalEntry::Kind::kSent:
      return "a command sent";
    case JournalEntry::Kind::kDone:
      return "a command done";
    case JournalEntry::Kind::kStopped:
      return "a halt";
    case JournalEntry::Kind::kFault:
      return "a fault";
    case JournalEntry::Kind::kPerception:
      return "a perception event";
  }
  return "?";
}

bool IsPerception(RobotEvent::Kind k) {
  return k == RobotEvent::Kind::kObjectSeen || k == RobotEvent::Kind::kObjectGone;
}

}  // namespace

RealTimeRobot::RealTimeRobot(RobotDriver& driver, RealTimeOptions options, JournalWriter* journal,
                             std::vector<JournalEntry> replay)
    : driver_(driver),
      opt_(std::move(options)),
      journal_(journal),
      replay_(replay.begin(), replay.end()) {
  if (!(opt_.time_scale > 0.0) || !std::isfinite(opt_.time_scale))
    throw std::invalid_argument(fmt::format("time scale must be > 0 (got {})", opt_.time_scale));
  if (opt_.reconnect_attempts < 0) throw std::invalid_argument("reconnect attempts must be >= 0");
  for (const auto& e : replay_) {
    if (e.kind == JournalEntry::Kind::kSent) next_wire_ = std::max(next_wire_, e.wire + 1);
  }
  if (replay_.empty()) {
    if (auto fault = GoLive()) throw DriverError(fault->event.fault, fault->event.reason);
  }
}

RealTimeRobot::~RealTimeRobot() { driver_.Close(); }

SimTime RealTimeRobot::Now() const {
  const double wall_ns = static_cast<double>(
      std::chrono::duration_cast<nanoseconds>(Clock::now() - origin_wall_).count());
  return std::max(last_now_,
                  origin_sim_ + SimTime::Nanoseconds(std::llround(wall_ns * opt_.time_scale)));
}

RealTimeRobot::Clock::time_point RealTimeRobot::WallAt(SimTime t) const {
  const double d = static_cast<double>((t - origin_sim_).ns()) / opt_.time_scale;
  return origin_wall_ + nanoseconds(std::llround(d));
}

void RealTimeRobot::Note(const std::string& line) const {
  if (opt_.note) opt_.note(line);
}

void RealTimeRobot::Journal(const JournalEntry& e) {
  if (journal_) journal_->Write(e);
}

std::optional<TimedRobotEvent> RealTimeRobot::GoLive() {
  live_ = true;
  origin_sim_ = last_now_;
  origin_wall_ = Clock::now();
  try {
    Connect();
  } catch (const DriverError& e) {  // The caller reports it (a fault, or an error at start).
    return LostFault(e.fault, e.what());
  }
  return std::nullopt;
}

void RealTimeRobot::Connect() {
  std::string last;
  for (int attempt = 0; attempt <= opt_.reconnect_attempts; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(opt_.reconnect_delay);
    try {
      driver_.Close();
      const RobotHello hello = driver_.Connect(opt_.connect_timeout);
      if (hello.protocol != kRobotProtocolVersion) {
        throw DriverError(FaultKind::kProtocol,
                          fmt::format("{} speaks protocol version {}, this build speaks {}",
                                      driver_.Describe(), hello.protocol, kRobotProtocolVersion));
      }
      connected_ = true;
      JournalEntry e;
      e.kind = JournalEntry::Kind::kSession;
      e.time = Now();
      e.note = hello.robot;
      Journal(e);
      Note(fmt::format("connected to {} ({}), last completed command {}{}", driver_.Describe(),
                       hello.robot, hello.last_done,
                       hello.estopped ? "; its emergency stop is engaged" : ""));
      Reconcile(hello);
      return;
    } catch (const DriverError& e) {
      connected_ = false;
      last = e.what();
      if (e.fault == FaultKind::kProtocol) throw;
      Note(fmt::format("connection attempt {} of {} failed: {}", attempt + 1,
                       opt_.reconnect_attempts + 1, last));
    }
  }
  throw DriverError(FaultKind::kDisconnect,
                    fmt::format("cannot reach the robot at {} after {} attempts: {}",
                                driver_.Describe(), opt_.reconnect_attempts + 1, last));
}

std::optional<TimedRobotEvent> RealTimeRobot::Recover(FaultKind why, const std::string& what) {
  connected_ = false;
  if (why == FaultKind::kProtocol) {
    // The robot (or the coordinator) broke the protocol: the next connection would most likely
    // do the same, so this is not ridden out as a transient fault.
    driver_.Close();
    Note("the robot broke the protocol: the run stops (a protocol violation is not retried)");
    return LostFault(why, fmt::format("protocol violation: {}", what));
  }
  if (++losses_ > opt_.reconnect_attempts) {
    driver_.Close();
    const std::string why_stop =
        fmt::format("{} (lost {} times without progress of command {}; --reconnect {})", what,
                    losses_, flight_ ? flight_->command.id : 0, opt_.reconnect_attempts);
    Note(fmt::format("giving up: {}", why_stop));
    return LostFault(why, why_stop);
  }
  ++reconnections_;
  Note(fmt::format("lost the robot ({}: {}); reconnecting", ToString(why), what));
  driver_.Close();
  try {
    Connect();
    return std::nullopt;
  } catch (const DriverError& e) {
    Note(e.what());
    return LostFault(e.fault == FaultKind::kProtocol ? FaultKind::kProtocol : why, e.what());
  }
}

void RealTimeRobot::Reconcile(const RobotHello& hello) {
  if (!flight_) return;
  Flight& f = *flight_;
  RobotEvent e;
  e.command = f.command.id;
  if (hello.last_done >= f.wire) {
    // It completed while we were away: nothing to send again.
    e.kind = RobotEvent::Kind::kDone;
    e.progress_ns = f.command.duration_ns;
    e.gripper_done = f.command.gripper.size();
    pending_ = TimedRobotEvent{Now(), e};
    Note(fmt::format("command {} ('{}') completed while disconnected", f.command.id,
                     f.command.label));
    if (!halting_) {
      JournalEntry j;
      j.kind = JournalEntry::Kind::kDone;
      j.time = pending_->time;
      j.command = f.command.id;
      Journal(j);
      flight_.reset();
    }
    return;
  }
  std::int64_t progress = f.base_ns;
  std::size_t gripper = f.base_gripper;
  if (hello.active && *hello.active == f.wire) {
    if (hello.moving && !halting_) {
      f.wall_start =
          Clock::now() - nanoseconds(std::llround(static_cast<double>(hello.active_progress_ns) /
                                                  opt_.time_scale));
      return;  // it goes on
    }
    progress = std::min(f.command.duration_ns, f.base_ns + hello.active_progress_ns);
    gripper = std::min(f.command.gripper.size(), f.base_gripper + hello.active_gripper_done);
  }
  if (halting_) {
    e.kind = RobotEvent::Kind::kStopped;
    e.progress_ns = progress;
    e.gripper_done = gripper;
    pending_ = TimedRobotEvent{Now(), e};
    return;
  }
  Note(fmt::format("resuming command {} ('{}') at {} s", f.command.id, f.command.label,
                   FormatSeconds(SimTime::Nanoseconds(progress))));
  SendRest(progress, gripper);
}

void RealTimeRobot::SendRest(std::int64_t progress_ns, std::size_t gripper_done) {
  Flight& f = *flight_;
  RobotCommand wire = RemainderOf(f.command, progress_ns, gripper_done);
  wire.id = next_wire_++;
  f.wire = wire.id;
  f.base_ns = progress_ns;
  f.base_gripper = gripper_done;
  f.wall_start = Clock::now();
  JournalEntry j;
  j.kind = JournalEntry::Kind::kSent;
  j.time = Now();
  j.command = f.command.id;
  j.wire = wire.id;
  j.base_ns = progress_ns;
  j.base_gripper = gripper_done;
  j.label = f.command.label;
  Journal(j);
  driver_.Send(wire);
}

RobotEvent RealTimeRobot::ToCommandEvent(const RobotEvent& wire) const {
  RobotEvent e = wire;
  e.command = flight_->command.id;
  e.progress_ns = std::min(flight_->command.duration_ns, flight_->base_ns + wire.progress_ns);
  e.gripper_done =
      std::min(flight_->command.gripper.size(), flight_->base_gripper + wire.gripper_done);
  return e;
}

TimedRobotEvent RealTimeRobot::LostFault(FaultKind why, const std::string& what) {
  RobotEvent e;
  e.kind = RobotEvent::Kind::kFailed;
  e.fault = why;
  e.reason = what;
  if (flight_) {
    e.command = flight_->command.id;
    e.progress_ns = flight_->base_ns;
    e.gripper_done = flight_->base_gripper;
  }
  return {Now(), e};
}

void RealTimeRobot::JournalFault(const TimedRobotEvent& fault) {
  JournalEntry j;
  j.kind = JournalEntry::Kind::kFault;
  j.time = fault.time;
  j.command = fault.event.command;
  j.event = fault.event;
  Journal(j);
}

void RealTimeRobot::Begin(const RobotCommand& command, SimTime now) {
  last_now_ = std::max(last_now_, now);
  if (!live_) {
    while (!replay_.empty() && (replay_.front().kind == JournalEntry::Kind::kSession ||
                                replay_.front().kind == JournalEntry::Kind::kFault)) {
      last_now_ = std::max(last_now_, replay_.front().time);
      replay_.pop_front();
    }
    if (replay_.empty()) {
      if (auto fault = GoLive()) {
        flight_ = Flight{command, 0, 0, 0, Clock::now()};
        pending_ = fault;
        pending_->event.command = command.id;
        JournalFault(*pending_);
        return;
      }
    } else {
      const JournalEntry& e = replay_.front();
      if (e.kind != JournalEntry::Kind::kSent || e.command != command.id ||
          e.label != command.label) {
        Diverged(e, fmt::format("the coordinator begins command {} ('{}'), the journal has {}{}",
                                command.id, command.label, EntryName(e.kind),
                                e.kind == JournalEntry::Kind::kSent
                                    ? fmt::format(" for command {} ('{}')", e.command, e.label)
                                    : std::string()));
      }
      flight_ = Flight{command, e.wire, e.base_ns, e.base_gripper, Clock::now()};
      losses_ = 0;
      confirmed_ns_ = e.base_ns;
      replay_.pop_front();
      if (replay_.empty()) {  // the robot says where this command stands
        if (auto fault = GoLive()) {
          pending_ = fault;
          JournalFault(*pending_);
        }
      }
      return;
    }
  }
  flight_ = Flight{command, 0, 0, 0, Clock::now()};
  losses_ = 0;
  confirmed_ns_ = 0;
  try {
    SendRest(0, 0);
  } catch (const DriverError& e) {
    if (auto fault = Recover(e.fault, e.what())) {
      pending_ = fault;
      JournalFault(*pending_);
    }
  }
}

std::optional<TimedRobotEvent> RealTimeRobot::NextReplay(std::optional<SimTime> deadline) {
  while (!replay_.empty()) {
    const JournalEntry& e = replay_.front();
    switch (e.kind) {
      case JournalEntry::Kind::kSession:
        replay_.pop_front();
        continue;
      case JournalEntry::Kind::kSent:
        if (flight_ && e.command == flight_->command.id) {  // resent after a loss
          flight_->wire = e.wire;
          flight_->base_ns = e.base_ns;
          flight_->base_gripper = e.base_gripper;
          replay_.pop_front();
          continue;
        }
        if (!deadline)
          Diverged(e,
                   "the coordinator waits for the robot, the journal begins "
                   "another command");
        return std::nullopt;  // the coordinator begins it after its next timer
      case JournalEntry::Kind::kDone: {
        if (!flight_ || e.command != flight_->command.id)
          Diverged(
              e, fmt::format("the journal completes command {}, which is not running", e.command));
        if (deadline && e.time > *deadline) return std::nullopt;
        TimedRobotEvent out;
        out.time = e.time;
        out.event.kind = RobotEvent::Kind::kDone;
        out.event.command = e.command;
        out.event.progress_ns = flight_->command.duration_ns;
        last_now_ = std::max(last_now_, e.time);
        flight_.reset();
        replay_.pop_front();
        return out;
      }
      case JournalEntry::Kind::kStopped:
        if (!deadline) Diverged(e, "the journal halts a command the coordinator waits for");
        return std::nullopt;  // halted after the next timer
      case JournalEntry::Kind::kFault:
        // The run stopped here and was started again: the command goes on where it stood.
        Note(fmt::format("replay: the fault at {} s ({}: {}) was followed by a restart",
                         FormatSeconds(e.time), ToString(e.event.fault), e.event.reason));
        last_now_ = std::max(last_now_, e.time);
        replay_.pop_front();
        continue;
      case JournalEntry::Kind::kPerception: {
        if (deadline && e.time > *deadline) return std::nullopt;
        TimedRobotEvent out{e.time, e.event};
        last_now_ = std::max(last_now_, e.time);
        replay_.pop_front();
        return out;
      }
    }
  }
  Note(fmt::format("journal replayed up to {} s; continuing on the robot",
                   FormatSeconds(last_now_)));
  if (auto fault = GoLive()) {
    pending_ = fault;
    JournalFault(*pending_);
  }
  return std::nullopt;
}

std::optional<TimedRobotEvent> RealTimeRobot::Next(std::optional<SimTime> deadline) {
  if (!live_) {
    auto r = NextReplay(deadline);
    if (r || !live_) return r;
  }
  while (true) {
    if (!pending_ && !seen_.empty()) {
      pending_ = seen_.front();
      seen_.pop_front();
    }
    if (pending_) {
      if (deadline && pending_->time > *deadline) return std::nullopt;
      TimedRobotEvent out = *pending_;
      pending_.reset();
      last_now_ = std::max(last_now_, out.time);
      return out;
    }
    if (!flight_ && !deadline) return std::nullopt;
    const Clock::time_point now = Clock::now();
    Clock::time_point until = Clock::time_point::max();
    if (deadline) until = WallAt(*deadline);
    bool watchdog = false;
    if (flight_) {
      const double rest = static_cast<double>(flight_->command.duration_ns - flight_->base_ns);
      const Clock::time_point due = flight_->wall_start +
                                    nanoseconds(std::llround(rest / opt_.time_scale)) +
                                    opt_.answer_timeout;
      if (due < until) {
        until = due;
        watchdog = true;
      }
    }
    if (now >= until) {
      if (!watchdog) return std::nullopt;  // the coordinator's timer comes first
      const std::string what =
          fmt::format("no answer for command {} within {} ms of its scheduled end",
                      flight_->command.id, opt_.answer_timeout.count());
      // A robot that keeps accepting connections but never gets on with the command is lost.
      if (auto fault = Recover(FaultKind::kTimeout, what)) {
        pending_ = fault;
        JournalFault(*pending_);
      }
      continue;
    }
    const auto wait = std::clamp(std::chrono::ceil<milliseconds>(until - now), milliseconds(1),
                                 milliseconds(200));
    std::optional<RobotEvent> ev;
    try {
      ev = driver_.Poll(wait);
    } catch (const DriverError& e) {
      if (auto fault = Recover(e.fault, e.what())) {
        pending_ = fault;
        JournalFault(*pending_);
      }
      continue;
    }
    if (!ev) continue;
    if (flight_ && ev->command == flight_->wire &&
        flight_->base_ns + ev->progress_ns > confirmed_ns_) {
      // The robot gets on with it: losses count again from zero. A robot that answers but
      // never moves (or reports the same point again) does not reset the count.
      confirmed_ns_ = flight_->base_ns + ev->progress_ns;
      losses_ = 0;
    }
    using K = RobotEvent::Kind;
    switch (ev->kind) {
      case K::kStarted:
      case K::kProgress:
        continue;
      case K::kObjectSeen:
      case K::kObjectGone:
        pending_ = JournalPerception(*ev);
        continue;
      case K::kDone: {
        if (!flight_ || ev->command != flight_->wire) continue;  // an old command's
        JournalEntry j;
        j.kind = JournalEntry::Kind::kDone;
        j.time = Now();
        j.command = flight_->command.id;
        Journal(j);
        RobotEvent e = ToCommandEvent(*ev);
        e.progress_ns = flight_->command.duration_ns;
        flight_.reset();
        pending_ = TimedRobotEvent{j.time, e};
        continue;
      }
      case K::kStopped:
      case K::kFailed: {
        if (!flight_ || ev->command != flight_->wire) continue;
        RobotEvent e = ToCommandEvent(*ev);
        if (e.kind == K::kStopped && e.reason.empty()) e.reason = "the robot stopped on its own";
        JournalEntry j;
        j.kind = JournalEntry::Kind::kFault;
        j.time = Now();
        j.command = e.command;
        j.event = e;
        Journal(j);
        pending_ = TimedRobotEvent{j.time, e};
        continue;
      }
    }
  }
}

TimedRobotEvent RealTimeRobot::JournalPerception(const RobotEvent& e) {
  JournalEntry j;
  j.kind = JournalEntry::Kind::kPerception;
  j.time = Now();
  j.event = e;
  Journal(j);
  return TimedRobotEvent{j.time, e};
}

TimedRobotEvent RealTimeRobot::Halt(SimTime now) {
  last_now_ = std::max(last_now_, now);
  if (!live_) {
    std::vector<JournalEntry> aside;
    while (!replay_.empty()) {
      const JournalEntry& e = replay_.front();
      if (e.kind == JournalEntry::Kind::kSession || e.kind == JournalEntry::Kind::kFault) {
        last_now_ = std::max(last_now_, e.time);
        replay_.pop_front();
        continue;
      }
      if (e.kind == JournalEntry::Kind::kSent && flight_ && e.command == flight_->command.id) {
        flight_->wire = e.wire;
        flight_->base_ns = e.base_ns;
        flight_->base_gripper = e.base_gripper;
        replay_.pop_front();
        continue;
      }
      if (e.kind == JournalEntry::Kind::kPerception) {
        // Seen while the halt waited (or just before): replayed after the halt's answer.
        aside.push_back(e);
        replay_.pop_front();
        continue;
      }
      break;
    }
    // Back to the front, in their order, once the halt's own entry is taken.
    const auto put_back = [&] {
      for (auto it = aside.rbegin(); it != aside.rend(); ++it) replay_.push_front(*it);
    };
    if (!replay_.empty()) {
      const JournalEntry& e = replay_.front();
      if ((e.kind != JournalEntry::Kind::kStopped && e.kind != JournalEntry::Kind::kDone) ||
          !flight_ || e.command != flight_->command.id) {
        Diverged(e, fmt::format("the coordinator halts command {}, the journal has {}",
                                flight_ ? flight_->command.id : 0, EntryName(e.kind)));
      }
      TimedRobotEvent out;
      out.time = std::max(e.time, now);
      if (e.kind == JournalEntry::Kind::kStopped) {
        out.event = e.event;
      } else {
        out.event.kind = RobotEvent::Kind::kDone;
        out.event.progress_ns = flight_->command.duration_ns;
      }
      out.event.command = flight_->command.id;
      last_now_ = std::max(last_now_, e.time);
      flight_.reset();
      replay_.pop_front();
      put_back();
      return out;
    }
    put_back();
  }
  // A perception event that came in after the coordinator's deadline is not the halt's answer.
  if (pending_ && IsPerception(pending_->event.kind)) {
    seen_.push_front(*pending_);
    pending_.reset();
  }
  std::optional<TimedRobotEvent> fault;
  if (!live_) fault = GoLive();
  TimedRobotEvent out{now, {}};
  out.event.kind = RobotEvent::Kind::kStopped;
  if (!flight_) {
    if (pending_ && pending_->event.kind == RobotEvent::Kind::kDone) {
      // The command completed, but its done came in after the coordinator's deadline: that is
      // what the halt found (reporting it stopped would have its gripper steps sent again).
      out = *pending_;
      pending_.reset();
      out.time = std::max(out.time, now);
      last_now_ = std::max(last_now_, out.time);
    }
    if (fault) {
      JournalFault(*fault);
      pending_ = fault;
    }
    return out;
  }
  out.event.command = flight_->command.id;
  halting_ = true;
  if (!pending_ && !fault) {
    try {
      RobotCommand stop;
      stop.kind = RobotCommand::Kind::kStop;
      stop.id = flight_->wire;
      driver_.Send(stop);
    } catch (const DriverError& e) {
      fault = Recover(e.fault, e.what());
    }
  }
  const Clock::time_point give_up = Clock::now() + opt_.answer_timeout;
  while (!pending_ && !fault) {
    const Clock::time_point t = Clock::now();
    if (t >= give_up) {
      const std::string what = fmt::format("no answer to stopping command {} within {} ms",
                                           flight_->command.id, opt_.answer_timeout.count());
      fault = Recover(FaultKind::kTimeout, what);
      continue;
    }
    std::optional<RobotEvent> ev;
    try {
      ev = driver_.Poll(std::clamp(std::chrono::ceil<milliseconds>(give_up - t), milliseconds(1),
                                   milliseconds(200)));
    } catch (const DriverError& e) {
      fault = Recover(e.fault, e.what());
      continue;
    }
    if (ev && IsPerception(ev->kind)) {
      seen_.push_back(JournalPerception(*ev));
      continue;
    }
    if (!ev || ev->command != flight_->wire) continue;
    using K = RobotEvent::Kind;
    if (ev->kind == K::kDone || ev->kind == K::kStopped || ev->kind == K::kFailed) {
      RobotEvent e = ToCommandEvent(*ev);
      if (ev->kind == K::kDone) e.progress_ns = flight_->command.duration_ns;
      if (ev->kind == K::kFailed) {
        fault = TimedRobotEvent{Now(), e};  // stopped, but by a fault: the run stops next
        e.kind = K::kStopped;
      }
      pending_ = TimedRobotEvent{Now(), e};
    }
  }
  halting_ = false;
  if (pending_) {
    out = *pending_;
    pending_.reset();
  } else {
    // The robot is out of reach: assume no progress beyond what it confirmed.
    out.event.progress_ns = flight_->base_ns;
    out.event.gripper_done = flight_->base_gripper;
  }
  out.time = std::max(out.time, now);
  out.event.command = flight_->command.id;
  JournalEntry j;
  j.kind = JournalEntry::Kind::kStopped;
  j.time = out.time;
  j.command = flight_->command.id;
  j.event = out.event;
  Journal(j);
  last_now_ = std::max(last_now_, out.time);
  flight_.reset();
  if (fault) {
    fault->event.command = out.event.command;
    JournalFault(*fault);
    pending_ = fault;
  }
  return out;
}

}  // namespace robosched
