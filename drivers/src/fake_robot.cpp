#include "robosched/drivers/fake_robot.hpp"

#include <algorithm>
#include <array>
#include <asio.hpp>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>

#include "robosched/common/random.hpp"
#include "robosched/drivers/protocol.hpp"

namespace robosched::drivers {

FaultSpec ParseFault(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("bad fault '" + text + "': " + why +
                                 " (expected KIND@SECONDS, KIND one of disconnect, timeout, "
                                 "motion, grasp, estop; SECONDS robot time >= 0)");
  };
  const auto at = text.find('@');
  if (at == std::string::npos) throw bad("no '@'");
  const std::string kind = text.substr(0, at);
  FaultSpec f;
  if (kind == "disconnect") {
    f.kind = FaultKind::kDisconnect;
  } else if (kind == "timeout") {
    f.kind = FaultKind::kTimeout;
  } else if (kind == "motion") {
    f.kind = FaultKind::kMotion;
  } else if (kind == "grasp") {
    f.kind = FaultKind::kGrasp;
  } else if (kind == "estop") {
    f.kind = FaultKind::kEStop;
  } else {
    throw bad("unknown kind '" + kind + "'");
  }
  const std::string secs = text.substr(at + 1);
  double s = 0.0;
  std::size_t used = 0;
  try {
    s = std::stod(secs, &used);
  } catch (const std::exception&) {
    throw bad("SECONDS is not a number");
  }
  if (used != secs.size() || !std::isfinite(s) || s < 0.0 || s > 9.0e9)
    throw bad("SECONDS must be a finite number >= 0");
  f.at_ns = static_cast<std::int64_t>(std::llround(s * 1e9));
  return f;
}

std::vector<FaultSpec> RandomFaults(std::uint64_t seed, int count, std::int64_t horizon_ns) {
  static constexpr FaultKind kKinds[] = {FaultKind::kDisconnect, FaultKind::kTimeout,
                                         FaultKind::kMotion, FaultKind::kGrasp, FaultKind::kEStop};
  Random rng(seed);
  std::vector<FaultSpec> out;
  for (int i = 0; i < count; ++i) {
    FaultSpec f;
    f.kind = kKinds[rng.BelowByModulo(5)];
    const double u = rng.Uniform01();
    f.at_ns =
        static_cast<std::int64_t>(u * static_cast<double>(std::max<std::int64_t>(horizon_ns, 1)));
    out.push_back(f);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const FaultSpec& a, const FaultSpec& b) { return a.at_ns < b.at_ns; });
  return out;
}

// ---- the fake robot's own timing --------------------------------------------------------------

std::vector<CommandPiece> CommandPieces(const RobotCommand& c) {
  using T = CommandPiece::Type;
  std::vector<CommandPiece> out;
  if (c.samples.empty()) return out;
  const bool task = c.label.rfind("switch ", 0) != 0 && c.label.rfind("connect ", 0) != 0;
  const MotionKind last =
      c.label.rfind("switch ", 0) == 0 ? MotionKind::kRestore : MotionKind::kConnect;
  std::int64_t at = c.samples.front().t_ns;
  std::size_t g = 0;
  for (std::size_t k = 0; k < c.samples.size(); ++k) {
    for (; g < c.gripper.size() && c.gripper[g].after_sample <= k; ++g) {
      CommandPiece p;
      p.type = c.gripper[g].close ? T::kClose : T::kOpen;
      p.kind = task                 ? MotionKind::kTask
               : c.gripper[g].close ? MotionKind::kRegrasp
                                    : MotionKind::kDeploy;
      p.begin_ns = at;
      p.end_ns = std::max(at, c.gripper[g].t_ns);
      p.sample = g;
      at = p.end_ns;
      out.push_back(p);
    }
    if (k + 1 == c.samples.size()) break;
    CommandPiece p;
    p.kind = MotionKind::kTask;
    if (!task) {
      p.kind = g == c.gripper.size() ? last
               : c.gripper[g].close  ? MotionKind::kRegrasp
                                     : MotionKind::kDeploy;
    }
    p.distance_m = TranslationDistance(c.samples[k].pose, c.samples[k + 1].pose);
    p.angle_rad = RotationDistance(c.samples[k].pose, c.samples[k + 1].pose);
    p.begin_ns = at;
    p.end_ns = std::max(at, c.samples[k + 1].t_ns);
    p.sample = k;
    at = p.end_ns;
    out.push_back(p);
  }
  CommandPiece hold;
  hold.type = T::kHold;
  hold.begin_ns = at;
  hold.end_ns = std::max(at, c.duration_ns);
  out.push_back(hold);
  return out;
}

namespace {
/// Rest-to-rest time over `d` at speed `v` and acceleration `a` (0: unlimited), and its
/// derivative by `v`.
double Trapezoid(double d, double v, double a, double* dv) {
  if (dv) *dv = 0.0;
  if (d <= 0.0 || v <= 0.0) return 0.0;
  if (a > 0.0 && d < v * v / a) return 2.0 * std::sqrt(d / a);
  if (dv) *dv = -d / (v * v) + (a > 0.0 ? 1.0 / a : 0.0);
  return d / v + (a > 0.0 ? v / a : 0.0);
}
}  // namespace

double MoveSeconds(double distance_m, double angle_rad, double floor_s, const KindTiming& t,
                   double* d_linear, double* d_angular) {
  double dl = 0.0, da = 0.0;
  const double lin = Trapezoid(distance_m, t.linear_speed_m_per_s, t.linear_accel_m_per_s2, &dl);
  const double ang =
      Trapezoid(angle_rad, t.angular_speed_rad_per_s, t.angular_accel_rad_per_s2, &da);
  double out = floor_s;
  if (d_linear) *d_linear = 0.0;
  if (d_angular) *d_angular = 0.0;
  if (lin > out && lin >= ang) {
    out = lin;
    if (d_linear) *d_linear = dl;
  } else if (ang > out) {
    out = ang;
    if (d_angular) *d_angular = da;
  }
  return out;
}

void ApplyTimeSetting(FakeTimeModel& model, const std::string& setting) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument(
        "bad time setting '" + setting + "': " + why +
        " (expected KIND.KEY=VALUE, KIND one of task, connect, deploy, regrasp, restore, all; "
        "KEY one of linear_speed_m_per_s, angular_speed_rad_per_s, linear_accel_m_per_s2, "
        "angular_accel_rad_per_s2, grasp_s, release_s; VALUE a finite number >= 0)");
  };
  const auto dot = setting.find('.');
  const auto eq = setting.find('=');
  if (dot == std::string::npos || eq == std::string::npos || eq < dot) throw bad("malformed");
  const std::string kind = setting.substr(0, dot);
  const std::string key = setting.substr(dot + 1, eq - dot - 1);
  const std::string text = setting.substr(eq + 1);
  std::vector<MotionKind> kinds;
  if (kind == "all") {
    kinds = {MotionKind::kTask, MotionKind::kConnect, MotionKind::kDeploy, MotionKind::kRegrasp,
             MotionKind::kRestore};
  } else {
    for (MotionKind k : {MotionKind::kTask, MotionKind::kConnect, MotionKind::kDeploy,
                         MotionKind::kRegrasp, MotionKind::kRestore}) {
      if (kind == MotionKindName(k)) kinds.push_back(k);
    }
    if (kinds.empty()) throw bad("unknown kind '" + kind + "'");
  }
  double KindTiming::*field = nullptr;
  if (key == "linear_speed_m_per_s") field = &KindTiming::linear_speed_m_per_s;
  if (key == "angular_speed_rad_per_s") field = &KindTiming::angular_speed_rad_per_s;
  if (key == "linear_accel_m_per_s2") field = &KindTiming::linear_accel_m_per_s2;
  if (key == "angular_accel_rad_per_s2") field = &KindTiming::angular_accel_rad_per_s2;
  if (key == "grasp_s") field = &KindTiming::grasp_s;
  if (key == "release_s") field = &KindTiming::release_s;
  if (!field) throw bad("unknown key '" + key + "'");
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v) || v < 0.0 || v > 1e6)
    throw bad("VALUE '" + text + "' is not a finite number in [0, 1e6]");
  for (MotionKind k : kinds) model.of(k).*field = v;
  model.enabled = true;
}

double PieceSeconds(const CommandPiece& piece, const FakeTimeModel& model) {
  const double commanded = static_cast<double>(piece.commanded_ns()) * 1e-9;
  if (!model.enabled) return commanded;
  const KindTiming& t = model.of(piece.kind);
  switch (piece.type) {
    case CommandPiece::Type::kClose:
      return t.grasp_s;
    case CommandPiece::Type::kOpen:
      return t.release_s;
    case CommandPiece::Type::kHold:
      return commanded;
    case CommandPiece::Type::kMove:
      break;
  }
  return MoveSeconds(piece.distance_m, piece.angle_rad,
                     piece.kind == MotionKind::kTask ? commanded : 0.0, t);
}

namespace {

using asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

/// Most bytes queued for one client before it is dropped as not reading.
constexpr std::size_t kMaxWriteQueueBytes = std::size_t{16} << 20;

struct Session {
  explicit Session(tcp::socket s) : socket(std::move(s)) {}
  tcp::socket socket;
  std::array<char, 64 * 1024> chunk{};
  std::string buffer;  ///< Received bytes not yet split into lines.
  std::deque<std::string> writes;
  std::size_t queued_bytes = 0;
  bool writing = false;
  bool hello = false;
  bool open = true;
  bool close_after_write = false;
};

struct Active {
  RobotCommand cmd;
  /// How far the robot got, on its own time line (the command's own with no time model).
  std::int64_t progress_ns = 0;
  // The robot's time line: when each gripper step ends and each sample is reached, the whole
  // command's length, and (with a time model) the breakpoints mapping it to the command's.
  std::vector<std::int64_t> step_end, sample_at;
  std::int64_t total_ns = 0;
  std::vector<std::int64_t> cmd_at, robot_at;
  std::size_t gripper_done = 0;
  std::size_t sample = 0;  ///< Last sample reached (reported).
  bool moving = false;
  // While moving: the time line maps wall time to progress.
  Clock::time_point wall_start;
  std::int64_t progress_start = 0;
  std::int64_t piece_from = 0;  ///< Start of the motion piece being played (for the log).
};

}  // namespace

struct FakeRobot::Impl {
  explicit Impl(FakeRobotOptions o)
      : options(std::move(o)), timer(io), acceptor(io), noise(options.time_model.seed) {
    std::stable_sort(options.faults.begin(), options.faults.end(),
                     [](const FaultSpec& a, const FaultSpec& b) { return a.at_ns < b.at_ns; });
    if (!(options.time_scale > 0.0) || !std::isfinite(options.time_scale))
      throw std::invalid_argument("time_scale must be a finite number > 0");
    if (!(options.time_model.noise >= 0.0) || !std::isfinite(options.time_model.noise))
      throw std::invalid_argument("time model noise must be a finite number >= 0");
  }

  FakeRobotOptions options;
  asio::io_context io;
  asio::steady_timer timer;
  tcp::acceptor acceptor;
  std::thread thread;
  std::uint16_t bound_port = 0;

  mutable std::mutex mutex;
  mutable std::condition_variable finished_cv;
  bool finished = false;
  bool stopping = false;
  int accepted = 0;
  std::shared_ptr<Session> session;

  // Robot state, kept across connections.
  std::uint64_t last_done = 0;
  std::optional<Active> active;
  std::int64_t robot_time_ns = 0;  ///< Trajectory time played so far (all commands).
  std::size_t next_fault = 0;
  bool grasp_armed = false;
  bool estopped = false;
  bool silent = false;  ///< Timeout fault: neither answer nor move until a new connection.
  std::ofstream log;
  Random noise{1};  ///< The time model's noise.

  // ---- log --------------------------------------------------------------------------------
  void Log(json j) {
    if (!log.is_open()) return;
    log << j.dump() << '\n';
    log.flush();
  }

  // ---- sending ----------------------------------------------------------------------------
  void Send(const std::string& line) {
    if (!session || !session->open || silent) return;
    if (session->queued_bytes + line.size() > kMaxWriteQueueBytes) {
      DropLater(session);  // The client does not read.
      return;
    }
    session->queued_bytes += line.size();
    session->writes.push_back(line);
    PumpWrites(session);
  }

  void PumpWrites(const std::shared_ptr<Session>& s) {
    if (s->writing || !s->open) return;
    if (s->writes.empty()) {
      if (s->close_after_write) DropLater(s);
      return;
    }
    s->writing = true;
    asio::async_write(s->socket, asio::buffer(s->writes.front()),
                      [this, s](const asio::error_code& ec, std::size_t) {
                        std::lock_guard lock(mutex);
                        s->writing = false;
                        if (!s->open) return;
                        if (ec) {
                          OnSessionGone(s);
                          return;
                        }
                        s->queued_bytes -= s->writes.front().size();
                        s->writes.pop_front();
                        PumpWrites(s);
                      });
  }

  /// Ends a session from a fresh handler (never from inside Tick or a send).
  void DropLater(const std::shared_ptr<Session>& s) {
    CloseSocket(s);
    asio::post(io, [this, s] {
      std::lock_guard lock(mutex);
      OnSessionGone(s);
    });
  }

  /// Where robot time `r` of the active command is on the command's time line.
  std::int64_t ToCommand(std::int64_t r) const {
    const auto& ra = active->robot_at;
    if (ra.empty()) return r;
    const auto it = std::upper_bound(ra.begin(), ra.end(), r);
    if (it == ra.begin()) return active->cmd_at.front();
    const std::size_t i = static_cast<std::size_t>(it - ra.begin()) - 1;
    if (i + 1 >= ra.size()) return active->cmd_at.back();
    const double f = static_cast<double>(r - ra[i]) / static_cast<double>(ra[i + 1] - ra[i]);
    return active->cmd_at[i] +
           std::llround(f * static_cast<double>(active->cmd_at[i + 1] - active->cmd_at[i]));
  }

  /// The active command's time line on this robot: as commanded, or the time model's.
  void PlanTimeLine() {
    Active& a = *active;
    const RobotCommand& c = a.cmd;
    a.step_end.clear();
    a.sample_at.clear();
    for (const auto& g : c.gripper) a.step_end.push_back(g.t_ns);
    for (const auto& smp : c.samples) a.sample_at.push_back(smp.t_ns);
    a.total_ns = c.duration_ns;
    const FakeTimeModel& m = options.time_model;
    if (!m.enabled) return;
    std::int64_t robot = c.samples.front().t_ns;
    a.cmd_at = {robot};
    a.robot_at = {robot};
    for (const CommandPiece& piece : CommandPieces(c)) {
      double secs = PieceSeconds(piece, m);
      if (secs > 0.0 && m.noise > 0.0) secs *= std::max(0.0, 1.0 + m.noise * noise.Normal());
      robot += std::llround(secs * 1e9);
      a.cmd_at.push_back(piece.end_ns);
      a.robot_at.push_back(robot);
      if (piece.type == CommandPiece::Type::kClose || piece.type == CommandPiece::Type::kOpen)
        a.step_end[piece.sample] = robot;
      if (piece.type == CommandPiece::Type::kMove) a.sample_at[piece.sample + 1] = robot;
    }
    a.total_ns = robot;
  }

  RobotEvent CommandEvent(RobotEvent::Kind kind) const {
    RobotEvent e;
    e.kind = kind;
    e.command = active->cmd.id;
    e.progress_ns = std::min(active->cmd.duration_ns, ToCommand(active->progress_ns));
    e.sample = active->sample;
    e.gripper_done = active->gripper_done;
    return e;
  }

  // ---- the time line ----------------------------------------------------------------------
  std::int64_t ProgressAt(Clock::time_point now) const {
    const double elapsed = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(now - active->wall_start).count());
    return active->progress_start +
           static_cast<std::int64_t>(std::floor(std::max(0.0, elapsed) * options.time_scale));
  }
  Clock::time_point WallAt(std::int64_t progress) const {
    const double d = static_cast<double>(progress - active->progress_start) / options.time_scale;
    return active->wall_start +
           std::chrono::nanoseconds(static_cast<std::int64_t>(std::ceil(d)) + 1);
  }
  /// The next point where something happens: a fault, a gripper step's end, the end.
  std::int64_t HardLimit() const {
    std::int64_t limit = active->total_ns;
    if (active->gripper_done < active->cmd.gripper.size())
      limit = std::min(limit, active->step_end[active->gripper_done]);
    if (next_fault < options.faults.size()) {
      const std::int64_t at =
          active->progress_ns +
          std::max<std::int64_t>(0, options.faults[next_fault].at_ns - robot_time_ns);
      limit = std::min(limit, at);
    }
    return std::max(limit, active->progress_ns);
  }
  /// Moves the arm to `p` (>= progress), reporting a newly reached sample.
  void AdvanceTo(std::int64_t p) {
    robot_time_ns += p - active->progress_ns;
    active->progress_ns = p;
    const auto& s = active->sample_at;
    std::size_t k = active->sample;
    while (k + 1 < s.size() && s[k + 1] <= p) ++k;
    if (k != active->sample) {
      active->sample = k;
      Send(Encode(CommandEvent(RobotEvent::Kind::kProgress)));
    }
  }
  /// Stops the arm where it is, logging the motion piece played.
  void Halt() {
    if (!active || !active->moving) return;
    active->moving = false;
    timer.cancel();
    if (active->progress_ns > active->piece_from) {
      Log({{"event", "motion"},
           {"command", active->cmd.id},
           {"label", active->cmd.label},
           {"from_ns", ToCommand(active->piece_from)},
           {"to_ns", ToCommand(active->progress_ns)}});
    }
  }
  void StartMoving() {
    active->moving = true;
    active->wall_start = Clock::now();
    active->progress_start = active->progress_ns;
    active->piece_from = active->progress_ns;
  }

  void FireFault(const FaultSpec& f) {
    Log({{"event", "fault"},
         {"kind", ToString(f.kind)},
         {"robot_time_ns", robot_time_ns},
         {"command", active->cmd.id},
         {"progress_ns", ToCommand(active->progress_ns)}});
    const std::string when = " injected at robot time " + std::to_string(robot_time_ns) + " ns";
    switch (f.kind) {
      case FaultKind::kGrasp:
        grasp_armed = true;  // The next close step fails; the arm keeps moving.
        break;
      case FaultKind::kDisconnect:
        Halt();
        CloseSession();
        break;
      case FaultKind::kTimeout:
        Halt();
        silent = true;
        break;
      case FaultKind::kEStop: {
        Halt();
        estopped = true;
        RobotEvent e = CommandEvent(RobotEvent::Kind::kFailed);
        e.fault = FaultKind::kEStop;
        e.reason = "emergency stop" + when;
        Send(Encode(e));
        break;
      }
      default: {
        Halt();
        RobotEvent e = CommandEvent(RobotEvent::Kind::kFailed);
        e.fault = FaultKind::kMotion;
        e.reason = "motion fault" + when;
        Send(Encode(e));
        break;
      }
    }
  }

  /// Plays the active command up to now; schedules the next wake-up.
  void Tick() {
    if (!active || !active->moving) return;
    const auto now = Clock::now();
    while (active && active->moving) {
      const std::int64_t limit = HardLimit();
      const std::int64_t p = std::min(limit, ProgressAt(now));
      AdvanceTo(p);
      if (p < limit) break;
      // Something happens at this point: faults first, then a gripper step, then the end.
      if (next_fault < options.faults.size() && options.faults[next_fault].at_ns <= robot_time_ns) {
        FireFault(options.faults[next_fault++]);
        continue;
      }
      if (active->gripper_done < active->cmd.gripper.size() &&
          active->step_end[active->gripper_done] <= p) {
        const GripperStep& g = active->cmd.gripper[active->gripper_done];
        const bool fail = g.close && grasp_armed;
        Log({{"event", "gripper"},
             {"command", active->cmd.id},
             {"step", active->gripper_done},
             {"close", g.close},
             {"object", g.object},
             {"ok", !fail}});
        if (fail) {
          grasp_armed = false;
          Halt();
          RobotEvent e = CommandEvent(RobotEvent::Kind::kFailed);
          e.fault = FaultKind::kGrasp;
          e.reason = "grasp of '" + g.object + "' failed: object not in the gripper";
          Send(Encode(e));
        } else {
          ++active->gripper_done;
        }
        continue;
      }
      // The end of the command.
      Halt();
      active->sample = active->cmd.samples.size() - 1;
      Log({{"event", "done"}, {"command", active->cmd.id}});
      Send(Encode(CommandEvent(RobotEvent::Kind::kDone)));
      last_done = std::max(last_done, active->cmd.id);
      active.reset();
    }
    if (active && active->moving) {
      const auto& s = active->sample_at;
      std::int64_t target = HardLimit();
      if (active->sample + 1 < s.size()) target = std::min(target, s[active->sample + 1]);
      timer.expires_at(WallAt(target));
      timer.async_wait([this](const asio::error_code& ec) {
        if (ec) return;
        std::lock_guard lock(mutex);
        if (!stopping) Tick();
      });
    }
  }

  // ---- messages ---------------------------------------------------------------------------
  RobotHello Hello() const {
    RobotHello h;
    h.protocol = kRobotProtocolVersion;
    h.robot = options.robot_name;
    h.last_done = last_done;
    if (active) {
      h.active = active->cmd.id;
      h.active_progress_ns = std::min(active->cmd.duration_ns, ToCommand(active->progress_ns));
      h.active_gripper_done = active->gripper_done;
      h.moving = active->moving;
    }
    h.estopped = estopped;
    return h;
  }

  void Reject(const std::string& reason, std::uint64_t command = 0) {
    Send(Encode(PeerError{reason, command}));
  }

  void OnFollow(const RobotCommand& c) {
    if (estopped) {
      RobotEvent e;
      e.kind = RobotEvent::Kind::kFailed;
      e.command = c.id;
      e.fault = FaultKind::kEStop;
      e.reason = "emergency stop engaged; not moving (a new connection resets it)";
      Send(Encode(e));
      return;
    }
    if (c.id <= last_done) {  // Exactly once: a completed command is never played again.
      RobotEvent e;
      e.kind = RobotEvent::Kind::kDone;
      e.command = c.id;
      e.progress_ns = c.duration_ns;
      e.sample = c.samples.size() - 1;
      e.gripper_done = c.gripper.size();
      e.reason = "already completed";
      Send(Encode(e));
      return;
    }
    if (active && active->moving) {
      Reject(active->cmd.id == c.id
                 ? "follow " + std::to_string(c.id) + ": already moving"
                 : "follow " + std::to_string(c.id) + ": busy, command " +
                       std::to_string(active->cmd.id) + " is moving (stop it first)",
             c.id);
      return;
    }
    // A new command. With the id of the stopped active command it is that command's remainder
    // (RemainderOf: the coordinator cut off what was played, times start at 0 again); with
    // another id the stopped command is abandoned. Either way it plays as given.
    active.emplace();
    active->cmd = c;
    PlanTimeLine();
    StartMoving();
    Send(Encode(CommandEvent(RobotEvent::Kind::kStarted)));
    Tick();
  }

  void OnStop(std::uint64_t id) {
    Tick();
    if (active && active->cmd.id == id) {
      const bool was_moving = active->moving;
      Halt();
      RobotEvent e = CommandEvent(RobotEvent::Kind::kStopped);
      e.reason = was_moving ? "stop requested" : "already stopped";
      Send(Encode(e));
      return;
    }
    if (id <= last_done) return;  // It completed; its done was sent.
    Reject("stop " + std::to_string(id) + ": command is not active", id);
  }

  void OnLine(const std::shared_ptr<Session>& s, std::string_view line) {
    if (silent) return;
    ClientMessage m;
    try {
      m = DecodeClientMessage(line);
    } catch (const ProtocolError& e) {
      Reject(e.what());
      if (!s->hello) {  // A session that cannot even say hello (e.g. wrong version) ends.
        s->close_after_write = true;
        PumpWrites(s);
      }
      return;
    }
    if (std::holds_alternative<ClientHello>(m)) {
      if (s->hello) {
        Reject("hello already received on this connection");
        return;
      }
      s->hello = true;
      Send(Encode(Hello()));
      return;
    }
    if (!s->hello) {
      Reject("expected hello first");
      return;
    }
    if (const auto* p = std::get_if<Ping>(&m)) {
      Send(Encode(Pong{p->seq}));
      return;
    }
    const auto& c = std::get<RobotCommand>(m);
    if (c.kind == RobotCommand::Kind::kFollow) {
      OnFollow(c);
    } else {
      OnStop(c.id);
    }
  }

  // ---- connections ------------------------------------------------------------------------
  void CloseSocket(const std::shared_ptr<Session>& s) {
    if (!s->open) return;
    s->open = false;
    asio::error_code ec;
    s->socket.shutdown(tcp::socket::shutdown_both, ec);
    s->socket.close(ec);
  }
  /// The current client is gone (it closed, failed, or was dropped): the arm stops.
  void OnSessionGone(const std::shared_ptr<Session>& s) {
    CloseSocket(s);
    if (session != s) return;
    session.reset();
    Tick();
    Halt();
    if (options.max_connections > 0 && accepted >= options.max_connections) {
      finished = true;
      finished_cv.notify_all();
    }
  }
  void CloseSession() {
    if (session) OnSessionGone(session);
  }

  void Read(const std::shared_ptr<Session>& s) {
    s->socket.async_read_some(asio::buffer(s->chunk),
                              [this, s](const asio::error_code& ec, std::size_t n) {
                                std::lock_guard lock(mutex);
                                if (!s->open) return;
                                if (ec) {
                                  OnSessionGone(s);
                                  return;
                                }
                                s->buffer.append(s->chunk.data(), n);
                                std::size_t start = 0;
                                for (;;) {
                                  const auto nl = s->buffer.find('\n', start);
                                  if (nl == std::string::npos) break;
                                  OnLine(s, std::string_view(s->buffer).substr(start, nl - start));
                                  start = nl + 1;
                                  if (!s->open || s->close_after_write) break;
                                }
                                s->buffer.erase(0, start);
                                if (!s->open) return;
                                if (s->close_after_write) {
                                  PumpWrites(s);
                                  return;
                                }
                                if (s->buffer.size() > kMaxLineBytes) {
                                  if (!silent)
                                    Reject("line exceeds " + std::to_string(kMaxLineBytes) +
                                           " bytes; closing the connection");
                                  s->close_after_write = true;
                                  s->buffer.clear();
                                  if (silent) {
                                    DropLater(s);
                                  } else {
                                    PumpWrites(s);
                                  }
                                  return;
                                }
                                Read(s);
                              });
  }

  void Accept() {
    acceptor.async_accept([this](const asio::error_code& ec, tcp::socket socket) {
      std::lock_guard lock(mutex);
      if (stopping || ec) return;
      ++accepted;
      // A new connection replaces the old one (a restarted coordinator); the arm stops. It also
      // stands for the operator's reset: the emergency stop and the silence end.
      if (session) OnSessionGone(session);
      estopped = false;
      silent = false;
      asio::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      session = std::make_shared<Session>(std::move(socket));
      Read(session);
      if (options.max_connections > 0 && accepted >= options.max_connections) {
        acceptor.close(ignored);
      } else {
        Accept();
      }
    });
  }
};

FakeRobot::FakeRobot(FakeRobotOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

FakeRobot::~FakeRobot() { Stop(); }

void FakeRobot::Start() {
  Impl& m = *impl_;
  if (m.thread.joinable()) return;
  if (!m.options.log_path.empty()) {
    m.log.open(m.options.log_path, std::ios::app);
    if (!m.log) throw std::runtime_error("fake robot: cannot open log " + m.options.log_path);
  }
  asio::error_code ec;
  const auto address = asio::ip::make_address(m.options.host, ec);
  if (ec) throw std::runtime_error("fake robot: '" + m.options.host + "' is not a numeric address");
  const tcp::endpoint endpoint(address, m.options.port);
  m.acceptor.open(endpoint.protocol(), ec);
  if (!ec) m.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(endpoint, ec);
  if (!ec) m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("fake robot: cannot listen on " + m.options.host + ":" +
                             std::to_string(m.options.port) + ": " + ec.message());
  m.bound_port = m.acceptor.local_endpoint().port();
  m.Accept();
  m.thread = std::thread([&m] { m.io.run(); });
}

void FakeRobot::Stop() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  asio::post(m.io, [&m] {
    std::lock_guard lock(m.mutex);
    m.stopping = true;
    asio::error_code ec;
    m.acceptor.close(ec);
    m.timer.cancel();
    if (m.session) m.OnSessionGone(m.session);
  });
  m.thread.join();
  m.io.stop();
}

std::uint16_t FakeRobot::port() const { return impl_->bound_port; }

std::string FakeRobot::spec() const {
  return "tcp://" + impl_->options.host + ":" + std::to_string(impl_->bound_port);
}

bool FakeRobot::finished() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->finished;
}

bool FakeRobot::WaitFinished(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->mutex);
  return impl_->finished_cv.wait_for(lock, timeout, [&] { return impl_->finished; });
}

RobotHello FakeRobot::State() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->Hello();
}

int FakeRobot::connections() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->accepted;
}

}  // namespace robosched::drivers
